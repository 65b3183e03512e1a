#!/usr/bin/env bash
# --plots DIR on mesh and improve: two SVG histograms (dihedral angle, Joe-Liu) that parse as XML,
# hold bars for before and after whose counts add up to the tets, and are named in the summary;
# a DIR that cannot be a folder exits 2 with one line and leaves no mesh behind.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup plots

"$IVMESH" phantom --size 33 --out "$tmp/ph.nrrd" > /dev/null || { echo "FAIL: ivmesh phantom"; exit 1; }
"$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --out "$tmp/ph.vtu" --report "$tmp/ph.json" --plots "$tmp/figs" > "$tmp/out.txt" ||
  fail "mesh --plots: exit $?"
grep -q "plots .*figs/dihedral.svg, .*figs/joe_liu.svg" "$tmp/out.txt" || fail "summary names no plots: $(cat "$tmp/out.txt")"
"$PY" - "$tmp/figs" "$tmp/ph.json" <<'PYCODE' || fail "the SVG files"
import json, sys, xml.etree.ElementTree as ET
ns = "{http://www.w3.org/2000/svg}"
j = json.load(open(sys.argv[2]))
tets = {"#9a9a9a": j["quality_before"]["joe_liu"]["count"], "#1f6fb4": j["quality_after"]["joe_liu"]["count"]}
for name, per_tet in (("dihedral.svg", 2), ("joe_liu.svg", 1)):
    root = ET.parse(sys.argv[1] + "/" + name).getroot()
    assert root.tag == ns + "svg", root.tag
    bars = {}
    for r in root.iter(ns + "rect"):
        t = r.find(ns + "title")
        if t is not None:
            bars.setdefault(r.get("fill"), []).append(int(t.text))
    assert sorted(bars) == sorted(tets), (name, bars.keys())  # before (grey) and after (blue)
    for fill, counts in bars.items():  # every tet of each mesh counted
        assert sum(counts) == per_tet * tets[fill], (name, fill, sum(counts), tets)
PYCODE

"$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --no-improve --out "$tmp/raw.vtu" --quiet || fail "mesh --no-improve"
"$IVMESH" improve "$tmp/raw.vtu" "$tmp/imp.vtu" --volume "$tmp/ph.nrrd" --iso 0 --plots "$tmp/figs2" > "$tmp/out2.txt" ||
  fail "improve --plots: exit $?"
grep -q "plots .*figs2/dihedral.svg" "$tmp/out2.txt" || fail "improve summary names no plots: $(cat "$tmp/out2.txt")"
[ -s "$tmp/figs2/joe_liu.svg" ] || fail "improve --plots wrote no joe_liu.svg"

: > "$tmp/a_file"
rc=0; "$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --out "$tmp/no.vtu" --plots "$tmp/a_file" > "$tmp/err.txt" 2>&1 || rc=$?
[ "$rc" = 2 ] || fail "--plots onto a file: exit $rc, expected 2"
[ "$(wc -l < "$tmp/err.txt")" = 1 ] || fail "--plots onto a file: not one line: $(cat "$tmp/err.txt")"
[ ! -e "$tmp/no.vtu" ] || fail "--plots onto a file left a mesh"
rc=0; "$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --element hex --out "$tmp/no.vtu" --plots "$tmp/f3" > /dev/null 2>&1 || rc=$?
[ "$rc" = 2 ] || fail "--plots with hexes: exit $rc, expected 2"
cli_finish
