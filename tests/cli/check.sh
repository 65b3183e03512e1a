#!/usr/bin/env bash
# ivmesh check on tiny MEDIT files: exit codes 0 (valid) / 1 (invalid) / 2 (bad input), text and
# --json output, and a cross-check of volume, inverted count, boundary components and genus against
# the independent meshio-based tool shared/tools/meshfacts.py.
set -euo pipefail
: "${IVMESH:?IVMESH must name the ivmesh binary}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# A unit cube as 6 tets (Kuhn split around the 1-8 diagonal), with its 12 boundary triangles, tag 1.
cat > "$tmp/cube.mesh" <<'MESH'
MeshVersionFormatted 2
Dimension 3
Vertices
8
0 0 0 0
1 0 0 0
0 1 0 0
1 1 0 0
0 0 1 0
1 0 1 0
0 1 1 0
1 1 1 0
Tetrahedra
6
1 2 4 8 1
1 2 8 6 1
1 3 8 4 1
1 3 7 8 1
1 5 6 8 1
1 5 8 7 1
Triangles
12
1 3 4 1
1 4 2 1
5 6 8 1
5 8 7 1
1 2 6 1
1 6 5 1
3 7 8 1
3 8 4 1
1 5 7 1
1 7 3 1
2 4 8 1
2 8 6 1
End
MESH
# The same cube with one tet inverted and no stored faces.
cat > "$tmp/bad.mesh" <<'MESH'
MeshVersionFormatted 2
Dimension 3
Vertices
8
0 0 0 0
1 0 0 0
0 1 0 0
1 1 0 0
0 0 1 0
1 0 1 0
0 1 1 0
1 1 1 0
Tetrahedra
6
1 4 2 8 1
1 2 8 6 1
1 3 8 4 1
1 3 7 8 1
1 5 6 8 1
1 5 8 7 1
End
MESH

rc=0; "$IVMESH" check "$tmp/cube.mesh" > "$tmp/out.txt" || rc=$?
[ "$rc" = 0 ] || { cat "$tmp/out.txt"; fail "valid cube: exit $rc, expected 0"; }
grep -q '^valid' "$tmp/out.txt" || fail "text report does not start with 'valid'"
rc=0; "$IVMESH" check "$tmp/cube.mesh" --json > "$tmp/cube.json" || rc=$?
[ "$rc" = 0 ] || fail "valid cube --json: exit $rc"
rc=0; "$IVMESH" check "$tmp/bad.mesh" > "$tmp/bad.txt" || rc=$?
[ "$rc" = 1 ] || fail "inverted cube: exit $rc, expected 1"
grep -q 'INVALID' "$tmp/bad.txt" || fail "text report of the bad mesh does not say INVALID"
rc=0; "$IVMESH" check "$tmp/bad.mesh" --json > "$tmp/bad.json" || rc=$?
[ "$rc" = 1 ] || fail "inverted cube --json: exit $rc, expected 1"
rc=0; "$IVMESH" check "$tmp/missing.mesh" 2> "$tmp/err.txt" || rc=$?
[ "$rc" = 2 ] || fail "missing file: exit $rc, expected 2"
grep -q '^ivmesh: ' "$tmp/err.txt" || fail "missing file: no 'ivmesh: ' message"
rc=0; "$IVMESH" check 2> /dev/null || rc=$?
[ "$rc" = 2 ] || fail "no argument: exit $rc, expected 2"
rc=0; "$IVMESH" check "$tmp/cube.mesh" --iso 0.5 2> /dev/null || rc=$?
[ "$rc" = 2 ] || fail "--iso without --volume: exit $rc, expected 2"

PY=/usr/bin/python3
# Check the JSON fields with the system python (json only).
"$PY" - "$tmp/cube.json" "$tmp/bad.json" <<'PYCODE' || fail "JSON contents"
import json, sys
c = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
assert c["valid"] is True and b["valid"] is False, (c["valid"], b["valid"])
for k in ("counts", "inverted", "zero_volume", "nonconforming_faces", "duplicate_elements", "unused_vertices",
          "hanging_nodes", "boundary", "volume", "quality"):
    assert k in c, k
assert c["counts"] == {"vertices": 8, "tets": 6, "hexes": 0, "triangles": 12, "quads": 0}, c["counts"]
assert abs(c["volume"] - 1) < 1e-12
assert c["boundary"]["stored_faces_match"] is True
comp = c["boundary"]["components"]
assert len(comp) == 1 and comp[0]["tag"] == 1 and comp[0]["genus"] == 0, comp
for m in ("edge_ratio", "joe_liu", "dihedral_deg", "radius_ratio", "scaled_jacobian"):
    assert set(("min", "max", "mean")) <= set(c["quality"][m]), m
assert b["inverted"] == 1, b["inverted"]
PYCODE

# Cross-check with the independent tool.
facts="${SHARED:-}/tools/meshfacts.py"
if [ ! -f "$facts" ] || ! "$PY" -c 'import meshio, numpy' 2> /dev/null; then
  echo "skipping the meshfacts cross-check: meshio or meshfacts.py missing"
  exit 77
fi
for f in cube bad; do
  "$PY" "$facts" "$tmp/$f.mesh" > "$tmp/$f.facts"
  "$PY" - "$tmp/$f.json" "$tmp/$f.facts" <<'PYCODE' || fail "$f: ivmesh check disagrees with meshfacts.py"
import json, sys
j = json.load(open(sys.argv[1])); f = json.load(open(sys.argv[2]))
assert abs(j["volume"] - f["volume"]) <= 1e-9 * max(1, abs(f["volume"])), (j["volume"], f["volume"])
assert j["inverted"] + j["zero_volume"] == f["inverted"], (j["inverted"], f["inverted"])
jc, fc = j["boundary"]["components"], f["boundary_components"]
assert len(jc) == len(fc), (jc, fc)
for a, b in zip(jc, fc):
    assert a["euler"] == b["euler"] and a["genus"] == b["genus"], (a, b)
assert j["boundary"]["closed"] == f["boundary_closed"]
assert j["nonconforming_detail"]["shared_3plus"] == f["faces_shared_3plus"]
PYCODE
done
echo "ok"
