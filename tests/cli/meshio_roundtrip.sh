#!/usr/bin/env bash
# ivmesh convert against meshio (and gmsh when installed): a hand-written MEDIT mesh goes to every
# output format, and meshio (Debian's, under /usr/bin/python3) must read each back with the right
# points, cells and tags. Foreign files written by meshio (zlib VTU, ascii VTU, MSH 4.1, MEDIT)
# must come back through ivmesh unchanged. Exit 77 (skip) when meshio is not importable.
set -euo pipefail
: "${IVMESH:?IVMESH must name the ivmesh binary}"
PY=/usr/bin/python3
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if ! "$PY" -c "import meshio" 2>/dev/null; then
  echo "skip: $PY cannot import meshio"
  exit 77
fi
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT

# 12 vertices: a unit cube of 6 tets (regions 1, 2) and a hex (region 3) beside it, with boundary
# triangles (tags 1, 4) and quads (tags 2, 4). Coordinates need all 17 digits.
cat > "$T/mixed.mesh" <<'MESH'
MeshVersionFormatted 2
Dimension 3
Vertices
12
0 0 0 0
1 0 0 0
1 1 0 0
0 1 0 0
0 0 1 0
1 0 1 0
1 1 1 0
0.1 1 1 0
2 0 0 0
2 1 0 0
2 0.33333333333333331 1 0
2 1 1.0000000000000002 0
Tetrahedra
6
1 2 3 7 1
1 3 4 7 1
1 4 8 7 1
1 8 5 7 2
1 5 6 7 2
1 6 2 7 2
Hexahedra
1
2 9 10 3 6 11 12 7 3
Triangles
12
1 3 2 1
1 4 3 1
5 6 7 1
5 7 8 1
1 2 6 4
1 6 5 4
2 3 7 4
2 7 6 4
3 4 8 4
3 8 7 4
4 1 5 4
4 5 8 4
Quadrilaterals
5
2 3 10 9 2
6 11 12 7 2
2 9 11 6 4
9 10 12 11 4
3 7 12 10 4
End
MESH
# The tets and triangles alone (meshio reads only triangles from OFF).
"$PY" - "$T/mixed.mesh" "$T/tets.mesh" <<'PYEOF'
import sys
text = open(sys.argv[1]).read()
head, rest = text.split("Hexahedra", 1)
tris = rest.split("Triangles", 1)[1].split("Quadrilaterals", 1)[0]
open(sys.argv[2], "w").write(head + "Triangles" + tris + "End\n")
PYEOF

for f in mixed.vtu mixed.msh mixed.mesh mixed.inp mixed.stl mixed.ply mixed.obj tets.off; do
  "$IVMESH" convert "$T/${f%%.*}.mesh" "$T/out_$f"
done
"$IVMESH" convert "$T/tets.mesh" "$T/out_tets.xdmf"  # XDMF holds one volume element type
"$IVMESH" convert "$T/mixed.mesh" "$T/out_b64.vtu" --base64
"$IVMESH" convert "$T/mixed.mesh" "$T/out_raw.vtu" --no-compress
grep -q 'compressor="vtkZLibDataCompressor"' "$T/out_mixed.vtu"
if grep -q 'compressor=' "$T/out_raw.vtu" "$T/out_b64.vtu"; then echo "--no-compress/--base64 wrote a compressed VTU"; exit 1; fi
"$IVMESH" convert "$T/mixed.mesh" "$T/out_ascii.ply" --ply-ascii
grep -q 'format="binary"' "$T/out_b64.vtu"
grep -q 'encoding="raw"' "$T/out_mixed.vtu"

"$PY" "$HERE/meshio_roundtrip.py" "$T" "$IVMESH"

# Errors: a missing input, an unwritable output, a surface format without faces.
set +e
"$IVMESH" convert "$T/none.mesh" "$T/x.vtu" 2>/dev/null; rc1=$?
"$IVMESH" convert "$T/mixed.mesh" "$T/no/such/dir/x.vtu" 2>/dev/null; rc2=$?
"$IVMESH" convert "$T/mixed.mesh" "$T/x.xyz" 2>/dev/null; rc3=$?
set -e
[[ $rc1 == 2 && $rc2 == 2 && $rc3 == 2 ]] || { echo "unexpected exit codes $rc1 $rc2 $rc3"; exit 1; }
[[ ! -e "$T/no" ]]

if command -v gmsh >/dev/null 2>&1; then
  gmsh "$T/out_mixed.msh" -0 -o "$T/gmsh_copy.msh" -format msh41 >"$T/gmsh.log" 2>&1 ||
    { cat "$T/gmsh.log"; echo "gmsh could not open the MSH file"; exit 1; }
  if grep -qi "error" "$T/gmsh.log"; then cat "$T/gmsh.log"; echo "gmsh reported errors"; exit 1; fi
  # What gmsh writes back (several node blocks, its own entities) must read through ivmesh too.
  "$IVMESH" convert "$T/gmsh_copy.msh" "$T/gmsh_back.mesh"
  "$PY" - "$T/gmsh_back.mesh" <<'PYEOF'
import sys, warnings
warnings.filterwarnings("ignore")
import meshio
m = meshio.read(sys.argv[1])
counts, refs = {}, {}
for block, ref in zip(m.cells, m.cell_data["medit:ref"]):
    counts[block.type] = counts.get(block.type, 0) + len(block.data)
    refs.setdefault(block.type, []).extend(int(r) for r in ref)
assert len(m.points) == 12, len(m.points)
assert counts == {"tetra": 6, "hexahedron": 1, "triangle": 12, "quad": 5}, counts
assert refs["tetra"] == [1, 1, 1, 2, 2, 2] and refs["hexahedron"] == [3], refs
assert refs["triangle"] == [1] * 4 + [4] * 8 and refs["quad"] == [2, 2, 4, 4, 4], refs
PYEOF
  echo "gmsh opened the MSH file, and ivmesh read gmsh's rewrite of it"
else
  echo "gmsh not installed: skipping the gmsh check"
fi
echo "meshio round trip: ok"
