#!/usr/bin/env bash
# ivmesh improve IN OUT --volume V --iso A: the raw mesh (mesh --no-improve) improved from its file
# is valid, keeps its boundary, and matches what mesh does by default; bad usage exits 2 with one
# line and leaves no file. The same for a raw hex mesh (pillow layer and smoothing).
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup improve

"$IVMESH" phantom --size 33 --out "$tmp/ph.nrrd" > /dev/null || { echo "FAIL: ivmesh phantom"; exit 1; }
"$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --no-improve --out "$tmp/raw.vtu" --quiet || fail "mesh --no-improve"
"$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --out "$tmp/default.vtu" --quiet || fail "mesh"
for ext in vtu msh; do
  "$IVMESH" improve "$tmp/raw.vtu" "$tmp/imp.$ext" --volume "$tmp/ph.nrrd" --iso 0 > "$tmp/out.txt" || fail "improve to .$ext: exit $?"
  grep -q "check valid" "$tmp/out.txt" || fail "improve .$ext summary: $(cat "$tmp/out.txt")"
done
for f in raw imp default; do
  "$IVMESH" check "$tmp/$f.vtu" --volume "$tmp/ph.nrrd" --iso 0 --json > "$tmp/$f.json" || fail "check $f"
done
"$PY" - "$tmp/raw.json" "$tmp/imp.json" "$tmp/default.json" <<'PYCODE' || fail "improved against raw and default"
import json, sys
raw, imp, default = (json.load(open(f)) for f in sys.argv[1:4])
assert imp["valid"] and imp["inverted"] == 0, imp.get("problems")
topo = lambda r: [(c["tag"], c["closed"], c["euler"], c["genus"]) for c in r["boundary"]["components"]]
assert topo(imp) == topo(raw), (topo(imp), topo(raw))  # contraction removes faces, not topology
assert imp["quality"]["dihedral_deg"]["min"] > raw["quality"]["dihedral_deg"]["min"] + 3, (imp["quality"], raw["quality"])
assert imp["iso_distance_vox"]["max"] <= 0.5, imp["iso_distance_vox"]
# The same stage on the same mesh: what mesh writes by default (up to the file's float rounding).
assert abs(imp["quality"]["dihedral_deg"]["min"] - default["quality"]["dihedral_deg"]["min"]) < 1e-3
PYCODE

# Hexes: the raw torus hex mesh improved from its file (pillow layer + smoothing) is what
# `mesh --element hex` writes by default: valid, same boundary, min scaled Jacobian >= 0.2.
write_torus "$tmp/torus.raw"
{ printf 'NRRD0004\ntype: float\ndimension: 3\nsizes: 33 33 33\nencoding: raw\nendian: little\n\n'; cat "$tmp/torus.raw"; } > "$tmp/torus.nrrd"
TORUS=("$tmp/torus.nrrd")
"$IVMESH" mesh "${TORUS[@]}" --iso 0 --element hex --no-improve --out "$tmp/hraw.vtu" --quiet || fail "hex mesh --no-improve"
"$IVMESH" mesh "${TORUS[@]}" --iso 0 --element hex --out "$tmp/hdefault.vtu" --quiet || fail "hex mesh"
"$IVMESH" improve "$tmp/hraw.vtu" "$tmp/himp.vtu" --volume "${TORUS[@]}" --iso 0 > "$tmp/hout.txt" || fail "hex improve: exit $?"
grep -q "scaled Jacobian min .* check valid" "$tmp/hout.txt" || fail "hex improve summary: $(cat "$tmp/hout.txt")"
for f in hraw himp hdefault; do
  "$IVMESH" check "$tmp/$f.vtu" --volume "${TORUS[@]}" --iso 0 --json > "$tmp/$f.json" || fail "check $f"
done
"$PY" - "$tmp/hraw.json" "$tmp/himp.json" "$tmp/hdefault.json" <<'PYCODE' || fail "hex improved against raw and default"
import json, sys
raw, imp, default = (json.load(open(f)) for f in sys.argv[1:4])
sj = lambda r: r["quality"]["scaled_jacobian"]["min"]
topo = lambda r: [(c["tag"], c["closed"], c["euler"], c["genus"]) for c in r["boundary"]["components"]]
assert imp["valid"] and topo(imp) == topo(raw), (topo(imp), topo(raw))
assert sj(raw) < 0.1 and sj(imp) >= 0.2, (sj(raw), sj(imp))
assert imp["counts"]["hexes"] == raw["counts"]["hexes"] + raw["counts"]["quads"]
assert abs(sj(imp) - sj(default)) < 1e-3 and imp["counts"] == default["counts"]
PYCODE
"$IVMESH" improve "$tmp/hdefault.vtu" "$tmp/hagain.vtu" --volume "${TORUS[@]}" --iso 0 --no-pillow --quiet || fail "hex improve --no-pillow"

bad() {  # $1 what, then arguments: exit 2, one line, no output file
  local what=$1
  shift
  rm -f "$tmp/bad".*
  rc=0; "$IVMESH" improve "$@" > /dev/null 2> "$tmp/err" || rc=$?
  [ "$rc" = 2 ] || fail "$what: exit $rc, expected 2"
  [ "$(wc -l < "$tmp/err")" = 1 ] && grep -q '^ivmesh: ' "$tmp/err" || fail "$what: $(cat "$tmp/err")"
  ls "$tmp" | grep -q '^bad\.' && fail "$what: a file was left behind"
  return 0
}
bad "no --volume" "$tmp/raw.vtu" "$tmp/bad.vtu" --iso 0
bad "surface output" "$tmp/raw.vtu" "$tmp/bad.stl" --volume "$tmp/ph.nrrd" --iso 0
bad "unreadable input" "$tmp/ph.nrrd" "$tmp/bad.vtu" --volume "$tmp/ph.nrrd" --iso 0
bad "unknown effort" "$tmp/raw.vtu" "$tmp/bad.vtu" --volume "$tmp/ph.nrrd" --iso 0 --improve-effort max
bad "missing input" "$tmp/none.vtu" "$tmp/bad.vtu" --volume "$tmp/ph.nrrd" --iso 0
bad "--no-pillow for tets" "$tmp/raw.vtu" "$tmp/bad.vtu" --volume "$tmp/ph.nrrd" --iso 0 --no-pillow

# bench puts the improvement's time beside the extraction's (the issue's cost bound), wall and CPU.
"$IVMESH" bench --phantom 33 --repeat 1 > "$tmp/bench.txt" 2>&1 || fail "bench: exit $?"
grep -Eq '^  improve vs extract: [0-9.]+ / [0-9.]+ ms \([0-9.]+x\), cpu [0-9.]+ / [0-9.]+ ms \([0-9.]+x\)' "$tmp/bench.txt" ||
  fail "bench: no improve vs extract line: $(grep -i improve "$tmp/bench.txt")"
"$IVMESH" bench --phantom 33 --repeat 1 --json > "$tmp/bench.json" 2> /dev/null || fail "bench --json: exit $?"
"$PY" - "$tmp/bench.json" <<'PYCODE' || fail "bench --json: improve against extract"
import json, sys
b = json.load(open(sys.argv[1]))
s = b["stages"]
assert abs(b["improve_vs_extract"] - s["improve"]["ms"] / s["extract"]["ms"]) < 1e-9, b["improve_vs_extract"]
assert abs(b["improve_vs_extract_cpu"] - s["improve"]["cpu_ms"] / s["extract"]["cpu_ms"]) < 1e-9, b["improve_vs_extract_cpu"]
PYCODE
cli_finish
