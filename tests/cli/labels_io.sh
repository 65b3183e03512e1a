#!/usr/bin/env bash
# Labels-mode meshes through the CLI (issue 19): a hand-written two-label MEDIT mesh (its label
# pairs in "# ivmesh interface" comments) is converted to VTU and MSH; `ivmesh check --json` on each
# sees two closed regions and matching interfaces, and meshio reads the label pairs (VTU label_a /
# label_b, MSH physical names label_N / interface_A_B). A copy with the two labels meshed apart is
# invalid (exit 1) with the problem named.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup labels_io
"$PY" -c 'import meshio' 2> /dev/null || { echo "skip: meshio missing"; exit 77; }

# Two tets sharing the face 2-3-4: label 1 (1 2 3 4), label 2 (2 3 4 5). Interface numbers:
# 1 = (0,1), 2 = (0,2), 3 = (1,2); each triangle points out of the smaller nonzero label.
cat > "$tmp/two.mesh" << 'MESH'
MeshVersionFormatted 2
Dimension 3
Vertices
5
0 0 0 0
1 0 0 0
0 1 0 0
0 0 1 0
1 1 1 0
Tetrahedra
2
1 2 3 4 1
2 3 4 5 2
# ivmesh interface 1 labels 0 1
# ivmesh interface 2 labels 0 2
# ivmesh interface 3 labels 1 2
Triangles
7
1 4 3 1
1 2 4 1
1 3 2 1
3 4 5 2
2 5 4 2
2 3 5 2
2 3 4 3
End
MESH

for f in two.vtu two.msh; do
  "$IVMESH" convert "$tmp/two.mesh" "$tmp/$f" > /dev/null
  "$IVMESH" check "$tmp/$f" --json > "$tmp/$f.json" || fail "$f: check exit $?"
done
"$PY" - "$tmp" << 'PYEOF' || fail "label pairs in the written files"
import json, sys, warnings
warnings.filterwarnings("ignore")
import meshio
T = sys.argv[1]
for f in ("two.vtu", "two.msh"):
    r = json.load(open(f"{T}/{f}.json"))
    assert r["valid"], (f, r["problems"])
    assert [g["label"] for g in r["regions"]] == [1, 2], r["regions"]
    assert all(g["boundary"]["closed"] for g in r["regions"]), f
    assert [i["labels"] for i in r["interfaces"]] == [[0, 1], [0, 2], [1, 2]], r["interfaces"]
    assert r["interface_check"]["stored_faces_match"] is True, f
m = meshio.read(f"{T}/two.vtu")
tri = [i for i, b in enumerate(m.cells) if b.type == "triangle"][0]
assert list(m.cell_data["label_a"][tri]) == [0, 0, 0, 0, 0, 0, 1], m.cell_data["label_a"][tri]
assert list(m.cell_data["label_b"][tri]) == [1, 1, 1, 2, 2, 2, 2], m.cell_data["label_b"][tri]
assert list(m.cell_data["tag"][tri]) == [1, 1, 1, 2, 2, 2, 3]
g = meshio.read(f"{T}/two.msh")
names = {k: list(v) for k, v in g.field_data.items()}
assert names["label_1"] == [1, 3] and names["label_2"] == [2, 3], names
assert names["interface_0_1"] == [1, 2] and names["interface_0_2"] == [2, 2], names
assert names["interface_1_2"] == [3, 2], names
PYEOF

# Label 2 with its own copies of the shared vertices: the two tets no longer share a face.
sed -e 's/^5$/8/' -e 's/^1 1 1 0$/1 1 1 0\n1 0 0 0\n0 1 0 0\n0 0 1 0/' -e 's/^2 3 4 5 2$/6 7 8 5 2/' \
  -e '/^# ivmesh/d' "$tmp/two.mesh" | sed -n '1,/^Triangles/p' | sed '$d' > "$tmp/cracked.mesh"
echo End >> "$tmp/cracked.mesh"
set +e
"$IVMESH" check "$tmp/cracked.mesh" --json > "$tmp/cracked.json"
rc=$?
set -e
[ "$rc" = 1 ] || fail "cracked mesh: check exit $rc, expected 1"
grep -q '"interface_cracks"' "$tmp/cracked.json" || fail "cracked mesh: interface_cracks not named"
cli_finish
