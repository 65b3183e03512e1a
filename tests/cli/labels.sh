#!/usr/bin/env bash
# ivmesh mesh --mode labels end to end: a labelled image (two touching balls in a slab, a one-voxel
# label) meshed to MSH and VTU, improved (and with --no-improve raw); the checker (ivmesh check) finds the mesh valid; meshfacts counts
# no inverted tet and no face shared three times; every region of the VTU's `region` array is one
# of the image's labels; the improvement raised the worst tet's quality; a second run, on 1
# thread instead of 2, gives the same bytes; --element tri writes the interfaces
# alone; a float volume, an unknown --labels value and options of other modes exit 2 with one
# line and no output file; --min-voxels names what it dropped; --max-size refines the regions;
# --tol 0.5 (smoothed) gives a valid mesh with fewer tets.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup labels meshfacts

"$PY" - "$tmp/lab.raw" "$tmp/f.raw" <<'PYCODE'
import math, struct, sys
n, c, r = 28, 13.5, 5.0
vals = []
for k in range(n):
    for j in range(n):
        for i in range(n):
            l = 3 if 2 < i < n - 3 and 2 < j < n - 3 and 4 < k < n - 5 else 0
            if math.dist((i, j, k), (c - r, c, c)) < r: l = 1
            if math.dist((i, j, k), (c + r, c, c)) < r: l = 2
            if (i, j, k) == (4, 4, 6): l = 9
            vals.append(l)
open(sys.argv[1], "wb").write(bytes(vals))
open(sys.argv[2], "wb").write(struct.pack("<%df" % len(vals), *[float(v) for v in vals]))
PYCODE
LAB=("$tmp/lab.raw" --raw --dims 28,28,28 --type uint8)

IVMESH_THREADS=2 "$IVMESH" mesh "${LAB[@]}" --mode labels -o "$tmp/m.vtu" --report "$tmp/r.json" --quiet || fail "labels mesh exited $?"
IVMESH_THREADS=1 "$IVMESH" mesh "${LAB[@]}" --mode labels -o "$tmp/m2.vtu" --quiet || fail "second labels mesh exited $?"
cmp -s "$tmp/m.vtu" "$tmp/m2.vtu" || fail "a second run, on 1 thread instead of 2, wrote different bytes"
"$IVMESH" mesh "${LAB[@]}" --mode labels --no-improve -o "$tmp/raw.vtu" --report "$tmp/raw.json" --quiet || fail "--no-improve exited $?"
"$IVMESH" check "$tmp/m.vtu" --json > "$tmp/c.json"; rc=$?
[ $rc = 0 ] || fail "ivmesh check exited $rc on the labels mesh"
"$PY" - "$tmp/m.vtu" "$tmp/r.json" "$tmp/c.json" "$facts" <<'PYCODE' || fail "labels mesh facts"
import json, subprocess, sys
import meshio, numpy as np
m = meshio.read(sys.argv[1])
report, check = json.load(open(sys.argv[2])), json.load(open(sys.argv[3]))
assert check["valid"], check["problems"]
assert report["labels"]["meshed"] == [1, 2, 3, 9], report["labels"]
regions = set(int(x) for x in m.cell_data_dict["region"]["tetra"])
assert regions == {1, 2, 3, 9}, regions
facts = json.loads(subprocess.run([sys.executable, sys.argv[4], sys.argv[1]], capture_output=True,
                                  text=True, check=True).stdout)
assert facts["inverted"] == 0, facts
assert facts["faces_shared_3plus"] == 0, facts
# The improvement ran (measured before and after, timed), raised the worst tet's objective (the
# smaller of dihedral sine and Joe-Liu: here Joe-Liu, so the worst angle may dip, 14.04° -> 13.88°)
# and took most tets below 15 degrees above it (48 -> 17).
c, below = report["counters"], lambda q: q["tets_below_deg"]["15"]
assert "improve" in report["timings_ms"] and c["improve_worst_after"] > c["improve_worst_before"], c
assert below(report["quality_after"]) * 2 < below(report["quality_before"]), report["quality_after"]
PYCODE
"$PY" - "$tmp/raw.json" "$tmp/r.json" <<'PYCODE' || fail "--no-improve report"
import json, sys
raw, imp = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert "improve" not in raw["timings_ms"], raw["timings_ms"]
assert raw["quality_after"] == raw["quality_before"] == imp["quality_before"]
PYCODE

"$IVMESH" mesh "${LAB[@]}" --mode labels --element tri -o "$tmp/s.vtu" --quiet || fail "labels --element tri exited $?"
"$PY" - "$tmp/s.vtu" <<'PYCODE' || fail "interfaces surface"
import meshio
m = meshio.read(__import__("sys").argv[1])
assert [c.type for c in m.cells] == ["triangle"], [c.type for c in m.cells]
PYCODE

"$IVMESH" mesh "${LAB[@]}" --mode labels --min-voxels 2 -o "$tmp/d.vtu" --quiet 2> "$tmp/err" || fail "--min-voxels exited $?"
grep -q "dropped labels \[9\]" "$tmp/err" || fail "--min-voxels did not name label 9: $(cat "$tmp/err")"

expect_refusal() {  # expect_refusal WHAT ARGS...: exit 2, one line on stderr, no output file
  local what=$1; shift
  "$IVMESH" mesh "$@" -o "$tmp/no.vtu" > /dev/null 2> "$tmp/err"; local rc=$?
  [ $rc = 2 ] || fail "$what: exit $rc, want 2"
  [ "$(messages "$tmp/err" | wc -l)" = 1 ] || fail "$what: stderr is not one line: $(cat "$tmp/err")"
  [ ! -e "$tmp/no.vtu" ] || fail "$what left an output file"
}
expect_refusal "a float volume" "$tmp/f.raw" --raw --dims 28,28,28 --type float32 --mode labels
expect_refusal "an unknown label" "${LAB[@]}" --mode labels --labels 1,5
expect_refusal "--iso in labels mode" "${LAB[@]}" --mode labels --iso 1
expect_refusal "a --tol list in labels mode" "${LAB[@]}" --mode labels --tol 0.25,0.5
# --tol keeps flat two-label cells coarse: a valid mesh with fewer tets than at voxel cells.
for t in 0 0.5; do
  "$IVMESH" mesh "${LAB[@]}" --mode labels --smooth-labels 1 --no-improve --tol $t -o "$tmp/t$t.vtu" --report "$tmp/t$t.json" --quiet \
    || fail "labels --tol $t exited $?"
done
"$PY" - "$tmp/t0.json" "$tmp/t0.5.json" <<'PYCODE' || fail "--tol 0.5 did not coarsen the labels mesh"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert a["check"]["valid"] and b["check"]["valid"], (a["check"], b["check"])
assert b["counts"]["tets"] < a["counts"]["tets"], (a["counts"], b["counts"])
PYCODE
"$IVMESH" mesh "${LAB[@]}" --mode labels --smooth-labels 1 --no-improve --min-size 4 -o "$tmp/ms.vtu" --report "$tmp/ms.json" --quiet \
  || fail "labels --min-size 4 exited $?"
"$PY" - "$tmp/ms.json" <<'PYCODE' || fail "labels --min-size 4 is not valid"
import json, sys
a = json.load(open(sys.argv[1]))
assert a["check"]["valid"] and a["parameters"]["min_size_voxels"] == 4, (a["check"]["valid"], a["parameters"])
PYCODE
# The size options bound the uniform regions' cells: more tets, the same regions.
"$IVMESH" mesh "${LAB[@]}" --mode labels --max-size 1 --refine 0,0,0,9,9,9 -o "$tmp/s.vtu" --report "$tmp/s.json" --quiet \
  || fail "labels --max-size exited $?"
"$PY" - "$tmp/r.json" "$tmp/s.json" <<'PYCODE' || fail "--max-size 1 did not refine the labels mesh"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert b["check"]["valid"] and b["counts"]["tets"] > a["counts"]["tets"], (a["counts"], b["counts"])
assert b["parameters"]["max_size_voxels"] == 1, b["parameters"]
PYCODE
expect_refusal "--element hex in labels mode" "${LAB[@]}" --mode labels --element hex
expect_refusal "--labels without labels mode" "${LAB[@]}" --iso 0.5 --labels 1
expect_refusal "--no-improve with --element tri" "${LAB[@]}" --mode labels --element tri --no-improve
cli_finish
