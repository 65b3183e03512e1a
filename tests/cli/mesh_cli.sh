#!/usr/bin/env bash
# ivmesh mesh end to end: the report JSON (DESIGN §5 keys: input, parameters, counts, timings_ms,
# quality_before, quality_after, check), byte-identical output on repeated runs and for
# IVMESH_THREADS=1 vs 2, every mode, and one-line usage errors with exit code 2 (and no output file
# left behind) for bad parameters.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup mesh_cli

"$IVMESH" phantom --size 33 --out "$tmp/ph.nrrd" > /dev/null || { echo "FAIL: ivmesh phantom exited $?"; exit 1; }
write_torus "$tmp/torus.raw"
TORUS=("$tmp/torus.raw" "${TORUS_ARGS[@]}")

# --- A plain run: exit 0, summary, report keys and contents. ---
rc=0; "$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --out "$tmp/ph.vtu" --report "$tmp/ph.json" > "$tmp/out.txt" 2>&1 || rc=$?
[ "$rc" = 0 ] || { cat "$tmp/out.txt"; fail "phantom mesh: exit $rc, expected 0"; }
[ -s "$tmp/ph.vtu" ] || fail "phantom mesh: no output file"
grep -q "valid" "$tmp/out.txt" || fail "summary does not report the check: $(cat "$tmp/out.txt")"
"$PY" - "$tmp/ph.json" <<'PYCODE' || fail "phantom report JSON"
import json, sys
j = json.load(open(sys.argv[1]))
for k in ("input", "parameters", "counts", "timings_ms", "quality_before", "quality_after", "check"):
    assert k in j, "report lacks " + k
assert j["input"]["dims"] == [33, 33, 33], j["input"]
p = j["parameters"]
assert p["mode"] == "interior" and p["iso"] == 0 and p["element"] == "tet", p
for k in ("vertices", "tets", "hexes", "triangles", "quads"):
    assert k in j["counts"], k
assert j["counts"]["tets"] > 0 and j["counts"]["hexes"] == 0
assert j["counts"] == j["check"]["counts"], (j["counts"], j["check"]["counts"])
assert all(isinstance(v, (int, float)) and v >= 0 for v in j["timings_ms"].values()), j["timings_ms"]
assert len(j["timings_ms"]) >= 3, j["timings_ms"]
for q in ("quality_before", "quality_after"):
    for m in ("edge_ratio", "joe_liu", "dihedral_deg", "radius_ratio", "scaled_jacobian"):
        assert m in j[q], (q, m)
    b = j[q]["tets_below_deg"]
    assert 0 <= b["5"] <= b["10"] <= b["15"] <= j["counts"]["tets"], b
    w = j[q]["worst"]
    assert 0 < len(w) <= 10 and w[0]["min_dihedral_deg"] == j[q]["dihedral_deg"]["min"], w[:1]
    assert all(a["min_dihedral_deg"] <= b["min_dihedral_deg"] for a, b in zip(w, w[1:])), w
    assert all(-0.5 <= x <= 32.5 for e in w for x in e["centroid"]), w
# quality_after is the written mesh's, as the checker measures it
for m in ("joe_liu", "dihedral_deg", "edge_ratio"):
    for s in ("min", "max"):
        assert abs(j["quality_after"][m][s] - j["check"]["quality"][m][s]) < 1e-9, (m, s)
c = j["check"]
for k in ("valid", "counts", "inverted", "zero_volume", "nonconforming_faces", "duplicate_elements",
          "unused_vertices", "hanging_nodes", "boundary", "volume", "quality", "iso_distance_vox"):
    assert k in c, "check lacks " + k
assert c["valid"] is True, c.get("problems")
comps = c["boundary"]["components"]
assert len(comps) == 2 and sorted(x["genus"] for x in comps) == [0, 1], comps
# The phantom has sharp edges and a sub-voxel fin at 33^3: iso distance is reported, not bounded.
print("phantom 33: iso_distance_vox max %.3f mean %.3f" % (c["iso_distance_vox"]["max"], c["iso_distance_vox"]["mean"]))
PYCODE

# --- Determinism: the same run twice, and 1 vs 2 threads, give byte-identical files. ---
for ext in vtu msh; do
  "$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --out "$tmp/a.$ext" --quiet || fail "determinism run a.$ext"
  "$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --out "$tmp/b.$ext" --quiet || fail "determinism run b.$ext"
  cmp -s "$tmp/a.$ext" "$tmp/b.$ext" || fail "two runs give different .$ext files"
done
IVMESH_THREADS=1 "$IVMESH" mesh "${TORUS[@]}" --mode interval --iso -1 --iso2 2 --out "$tmp/t1.vtu" --quiet || fail "threads=1 run"
IVMESH_THREADS=2 "$IVMESH" mesh "${TORUS[@]}" --mode interval --iso -1 --iso2 2 --out "$tmp/t2.vtu" --quiet || fail "threads=2 run"
cmp -s "$tmp/t1.vtu" "$tmp/t2.vtu" || fail "IVMESH_THREADS=1 and 2 give different files"
IVMESH_THREADS=1 "$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --out "$tmp/p1.vtu" --quiet || fail "threads=1 phantom"
IVMESH_THREADS=2 "$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --out "$tmp/p2.vtu" --quiet || fail "threads=2 phantom"
cmp -s "$tmp/p1.vtu" "$tmp/p2.vtu" || fail "phantom: IVMESH_THREADS=1 and 2 give different files"
# The report records timings, so it may differ; the mesh written with --report must not.
"$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --out "$tmp/c.vtu" --report "$tmp/c.json" --quiet || fail "run with report"
cmp -s "$tmp/a.vtu" "$tmp/c.vtu" || fail "--report changes the mesh file"

# --- Every mode on the torus: exit 0, valid, the expected tags. ---
check_report() {  # $1 report, $2 expected sorted genus list, $3 expected tag set (python literals)
  "$PY" - "$1" "$2" "$3" <<'PYCODE'
import ast, json, sys
j = json.load(open(sys.argv[1])); c = j["check"]
assert c["valid"] is True, c.get("problems")
g = sorted(x["genus"] for x in c["boundary"]["components"])
assert g == ast.literal_eval(sys.argv[2]), (g, sys.argv[2])
tags = set()
for x in c["boundary"]["components"]:
    tags.update(x.get("tags") or [x["tag"]])
assert tags == ast.literal_eval(sys.argv[3]), (tags, sys.argv[3])
PYCODE
}
run_mode() {  # name, expected genus, expected tags, then ivmesh mesh arguments
  local name=$1 genus=$2 tags=$3
  shift 3
  rc=0; "$IVMESH" mesh "$@" --report "$tmp/$name.json" --quiet 2> "$tmp/$name.err" || rc=$?
  [ "$rc" = 0 ] || { fail "$name: exit $rc ($(cat "$tmp/$name.err"))"; return; }
  check_report "$tmp/$name.json" "$genus" "$tags" || fail "$name: report check"
}
run_mode interior "[1]" "{1}" "${TORUS[@]}" --iso 0 --out "$tmp/interior.vtu"
run_mode below "[0, 1]" "{1, 4}" "${TORUS[@]}" --iso 0 --below --out "$tmp/below.vtu"
run_mode interval "[1, 1]" "{1, 2}" "${TORUS[@]}" --mode interval --iso 0 --iso2 2 --out "$tmp/interval.vtu"
run_mode ext_sphere "[0, 1]" "{1, 3}" "${TORUS[@]}" --mode exterior --iso 0 --outer sphere --radius 15 --out "$tmp/ext_sphere.vtu"
run_mode ext_box "[0, 1]" "{1, 3}" "${TORUS[@]}" --mode exterior --iso 0 --outer box --out "$tmp/ext_box.msh"
run_mode surface_tri "[1]" "{1}" "${TORUS[@]}" --mode surface --iso 0 --element tri --out "$tmp/surface.off"
run_mode surface_quad "[1]" "{1}" "${TORUS[@]}" --mode surface --iso 0 --element quad --out "$tmp/surfq.vtu"
[ -s "$tmp/surface.off" ] && head -1 "$tmp/surface.off" | grep -q OFF || fail "surface .off output"
# Hexahedra: the run must finish and write the mesh; uniform DC hexes may fail the checker (exit 1).
rc=0; "$IVMESH" mesh "${TORUS[@]}" --iso 0 --element hex --out "$tmp/hex.vtu" --report "$tmp/hex.json" --quiet 2> "$tmp/hex.err" || rc=$?
if [ "$rc" != 0 ] && [ "$rc" != 1 ]; then fail "hex: exit $rc"; fi
[ -s "$tmp/hex.vtu" ] || fail "hex: no output"
"$PY" - "$tmp/hex.json" "$rc" <<'PYCODE' || fail "hex report"
import json, sys
c = json.load(open(sys.argv[1]))["check"]
print("hex torus: hexes %d inverted %d valid %s (exit %s)" % (c["counts"]["hexes"], c["inverted"], c["valid"], sys.argv[2]))
assert c["counts"]["hexes"] > 0 and c["counts"]["tets"] == 0
assert (sys.argv[2] == "0") == c["valid"], "exit code does not follow check.valid"
PYCODE

# --- Improvement: on by default for tets; --no-improve writes the raw mesh, measured the same
# before and after, with a worse worst dihedral than the default's. ---
"$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --no-improve --out "$tmp/raw.vtu" --report "$tmp/raw.json" --quiet || fail "--no-improve run"
cmp -s "$tmp/raw.vtu" "$tmp/ph.vtu" && fail "--no-improve wrote the same file as the default"
"$PY" - "$tmp/raw.json" "$tmp/ph.json" <<'PYCODE' || fail "--no-improve against the default"
import json, sys
raw, imp = (json.load(open(f)) for f in sys.argv[1:3])
assert "improve" not in raw["timings_ms"] and "improve" in imp["timings_ms"], (raw["timings_ms"], imp["timings_ms"])
assert raw["quality_before"] == raw["quality_after"], "no improvement, yet before and after differ"
assert imp["quality_before"]["dihedral_deg"] == raw["quality_after"]["dihedral_deg"], "before is not the raw mesh"
assert imp["quality_after"]["dihedral_deg"]["min"] > raw["quality_after"]["dihedral_deg"]["min"] + 1, (imp["quality_after"], raw["quality_after"])
topo = lambda r: [(c["tag"], c["closed"], c["euler"], c["genus"]) for c in r["check"]["boundary"]["components"]]
assert topo(imp) == topo(raw), (topo(imp), topo(raw))  # contraction removes faces, not topology
PYCODE

# --- Bad parameters: exit 2, one line "ivmesh: ..." naming the fault (after the progress lines of
# the stages that finished), no output file. ---
expect_usage() {  # $1 what, $2 text the message must hold (or ""), then ivmesh arguments
  local what=$1 needle=$2
  shift 2
  rm -f "$tmp/bad.vtu"
  rc=0; "$IVMESH" "$@" > "$tmp/bad.out" 2> "$tmp/bad.err" || rc=$?
  [ "$rc" = 2 ] || { fail "$what: exit $rc, expected 2 ($(cat "$tmp/bad.err"))"; return; }
  [ "$(messages "$tmp/bad.err" | wc -l)" = 1 ] || fail "$what: stderr is not one line: $(cat "$tmp/bad.err")"
  messages "$tmp/bad.err" | grep -q '^ivmesh: ' || fail "$what: message does not start with 'ivmesh: ': $(cat "$tmp/bad.err")"
  [ -z "$needle" ] || grep -qi -- "$needle" "$tmp/bad.err" || fail "$what: message lacks '$needle': $(cat "$tmp/bad.err")"
  [ ! -e "$tmp/bad.vtu" ] || fail "$what: an output file was left behind"
  ls "$tmp" | grep -q '^bad\.vtu\.' && fail "$what: a temporary output file was left behind"
  return 0
}
# --- Several tolerances from one octree: one file each, equal to separate runs. ---
rc=0; "$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --tol 0.5,2 --out "$tmp/tol_{tol}.vtu" --report "$tmp/tol_{tol}.json" --quiet || rc=$?
[ "$rc" = 0 ] || fail "--tol 0.5,2: exit $rc"
"$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --tol 2 --out "$tmp/tol_single.vtu" --quiet || fail "--tol 2 alone"
cmp -s "$tmp/tol_2.vtu" "$tmp/tol_single.vtu" || fail "--tol 0.5,2: the tol-2 mesh differs from a separate --tol 2 run"
[ -f "$tmp/tol_0.5.vtu" ] && [ -f "$tmp/tol_0.5.json" ] && [ -f "$tmp/tol_2.json" ] || fail "--tol 0.5,2: a file is missing"
"$PY" -c "import json,sys; a,b=(json.load(open(f)) for f in sys.argv[1:]); assert a['parameters']['tol']==0.5 and b['parameters']['tol']==2 and 'octree' in a['timings_ms'] and 'octree' not in b['timings_ms'], (a['parameters'], b['timings_ms'])" "$tmp/tol_0.5.json" "$tmp/tol_2.json" || fail "--tol list reports"
expect_usage "--tol list without {tol}" "{tol}" mesh "$tmp/ph.nrrd" --iso 0 --tol 0.5,2 --out "$tmp/bad.vtu"
expect_usage "negative --tol" "tol" mesh "$tmp/ph.nrrd" --iso 0 --tol -1 --out "$tmp/bad.vtu"
expect_usage "NaN --tol" "tol" mesh "$tmp/ph.nrrd" --iso 0 --tol nan --out "$tmp/bad.vtu"
expect_usage "non-numeric --tol" "tol" mesh "$tmp/ph.nrrd" --iso 0 --tol fine --out "$tmp/bad.vtu"
expect_usage "--tol with hexes" "adaptive hexahedral" mesh "$tmp/ph.nrrd" --iso 0 --element hex --tol 0.5 --out "$tmp/bad.vtu"
expect_usage "--max-size with hexes" "adaptive hexahedral" mesh "$tmp/ph.nrrd" --iso 0 --element hex --max-size 4 --out "$tmp/bad.vtu"
expect_usage "bad --refine box" "refine" mesh "$tmp/ph.nrrd" --iso 0 --refine 1,2,3 --out "$tmp/bad.vtu"
expect_usage "--error unknown" "error" mesh "$tmp/ph.nrrd" --iso 0 --error rms --out "$tmp/bad.vtu"
expect_usage "iso above the data range" "no surface" mesh "$tmp/ph.nrrd" --iso 1000 --out "$tmp/bad.vtu"
expect_usage "iso below the data range" "no surface" mesh "$tmp/ph.nrrd" --iso -1000 --out "$tmp/bad.vtu"
expect_usage "surface iso outside the range" "no surface" mesh "$tmp/ph.nrrd" --mode surface --iso 1000 --out "$tmp/bad.vtu"
expect_usage "--iso2 equal to --iso" "iso2" mesh "$tmp/ph.nrrd" --mode interval --iso 1 --iso2 1 --out "$tmp/bad.vtu"
expect_usage "--iso2 below --iso" "iso2" mesh "$tmp/ph.nrrd" --mode interval --iso 1 --iso2 0 --out "$tmp/bad.vtu"
expect_usage "interval outside the range" "no surface" mesh "$tmp/ph.nrrd" --mode interval --iso 500 --iso2 600 --out "$tmp/bad.vtu"
expect_usage "surface + tet" "surface" mesh "$tmp/ph.nrrd" --mode surface --iso 0 --element tet --out "$tmp/bad.vtu"
expect_usage "surface + hex" "surface" mesh "$tmp/ph.nrrd" --mode surface --iso 0 --element hex --out "$tmp/bad.vtu"
expect_usage "interval without --iso2" "iso2" mesh "$tmp/ph.nrrd" --mode interval --iso 0 --out "$tmp/bad.vtu"
expect_usage "--iso2 outside interval mode" "iso2" mesh "$tmp/ph.nrrd" --iso 0 --iso2 1 --out "$tmp/bad.vtu"
expect_usage "no --iso" "iso" mesh "$tmp/ph.nrrd" --out "$tmp/bad.vtu"
expect_usage "non-numeric --iso" "iso" mesh "$tmp/ph.nrrd" --iso abc --out "$tmp/bad.vtu"
expect_usage "--no-improve for surfaces" "no-improve" mesh "$tmp/ph.nrrd" --iso 0 --element tri --no-improve --out "$tmp/bad.vtu"
expect_usage "--no-pillow for tets" "no-pillow" mesh "$tmp/ph.nrrd" --iso 0 --no-pillow --out "$tmp/bad.vtu"
expect_usage "--no-pillow without improvement" "no-pillow" mesh "$tmp/ph.nrrd" --iso 0 --element hex --no-improve --no-pillow --out "$tmp/bad.vtu"
expect_usage "unknown mode" "mode" mesh "$tmp/ph.nrrd" --mode sideways --iso 0 --out "$tmp/bad.vtu"
expect_usage "unknown element" "element" mesh "$tmp/ph.nrrd" --iso 0 --element prism --out "$tmp/bad.vtu"
expect_usage "no --out" "out" mesh "$tmp/ph.nrrd" --iso 0
expect_usage "unknown output extension" "" mesh "$tmp/ph.nrrd" --iso 0 --out "$tmp/bad.xyz"
expect_usage "tets into a surface format" "" mesh "$tmp/ph.nrrd" --iso 0 --out "$tmp/bad.stl"
expect_usage "--outer outside exterior mode" "outer" mesh "$tmp/ph.nrrd" --iso 0 --outer box --out "$tmp/bad.vtu"
expect_usage "missing input" "" mesh "$tmp/nope.nrrd" --iso 0 --out "$tmp/bad.vtu"
[ ! -e "$tmp/bad.xyz" ] && [ ! -e "$tmp/bad.stl" ] || fail "a refused run left an output file"

cli_finish
