"""Checks ivmesh convert's outputs with meshio; see meshio_roundtrip.sh. argv: TMPDIR IVMESH."""
import os
import struct
import subprocess
import sys
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import meshio  # noqa: E402

T, IVMESH = sys.argv[1], sys.argv[2]
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def per_type(mesh, key=None):
    """{cell type: count} or, with key, {cell type: concatenated cell data}."""
    out = {}
    for i, block in enumerate(mesh.cells):
        if key is None:
            out[block.type] = out.get(block.type, 0) + len(block.data)
        else:
            vals = list(np.asarray(mesh.cell_data[key][i]).ravel())
            out.setdefault(block.type, []).extend(int(v) for v in vals)
    return out


def conn(mesh, ctype):
    rows = [b.data for b in mesh.cells if b.type == ctype]
    return np.concatenate(rows) if rows else np.zeros((0, 0), dtype=int)


ref = meshio.read(os.path.join(T, "mixed.mesh"))
REF_COUNTS = {"tetra": 6, "hexahedron": 1, "triangle": 12, "quad": 5}
REGION = {"tetra": [1, 1, 1, 2, 2, 2], "hexahedron": [3]}
TAG = {"triangle": [1, 1, 1, 1] + [4] * 8, "quad": [2, 2, 4, 4, 4]}
check(per_type(ref) == REF_COUNTS, "meshio reads the hand-written MEDIT file")
check(ref.points[10][1] == 0.33333333333333331 and ref.points[11][2] == 1.0000000000000002, "reference coordinates")


def same_volume_mesh(m, name, region_key=None, tag_key=None, exact=True):
    check(len(m.points) == 12, f"{name}: 12 points (got {len(m.points)})")
    check(per_type(m) == REF_COUNTS, f"{name}: cell counts {per_type(m)}")
    if exact:
        check(np.array_equal(m.points, ref.points), f"{name}: coordinates are bit-exact")
    else:
        check(np.allclose(m.points, ref.points, rtol=1e-9, atol=1e-12), f"{name}: coordinates")
    for t in REF_COUNTS:
        check(np.array_equal(conn(m, t), conn(ref, t)), f"{name}: {t} connectivity")
    if region_key:
        reg = per_type(m, region_key)
        for t, want in REGION.items():
            check(reg.get(t) == want, f"{name}: {region_key} of {t}: {reg.get(t)}")
    if tag_key:
        tag = per_type(m, tag_key)
        for t, want in TAG.items():
            check(tag.get(t) == want, f"{name}: {tag_key} of {t}: {tag.get(t)}")


for f in ("out_mixed.vtu", "out_b64.vtu"):
    m = meshio.read(os.path.join(T, f))
    same_volume_mesh(m, f, "region", "tag")
    dim = per_type(m, "dim")
    check(set(dim["tetra"] + dim["hexahedron"]) == {3} and set(dim["triangle"] + dim["quad"]) == {2}, f"{f}: dim")
    reg, tag = per_type(m, "region"), per_type(m, "tag")
    check(set(reg["triangle"] + reg["quad"]) == {0} and set(tag["tetra"] + tag["hexahedron"]) == {0},
          f"{f}: region 0 on faces, tag 0 on volume elements")

m = meshio.read(os.path.join(T, "out_mixed.msh"))
same_volume_mesh(m, "out_mixed.msh", "gmsh:physical", "gmsh:physical")
names = {k: int(v[0]) for k, v in m.field_data.items()}
check(names.get("region_1") == 1 and names.get("region_3") == 3 and names.get("iso1") == 1
      and names.get("iso2") == 2 and names.get("volume_edge") == 4, f"out_mixed.msh: physical names {names}")

m = meshio.read(os.path.join(T, "out_mixed.mesh"))
same_volume_mesh(m, "out_mixed.mesh", "medit:ref", "medit:ref")

m = meshio.read(os.path.join(T, "out_mixed.inp"))
same_volume_mesh(m, "out_mixed.inp")
check({"REGION1", "REGION2", "REGION3", "ISO1", "ISO2", "VOLUME_EDGE"} <= set(m.cell_sets),
      f"out_mixed.inp: element sets {sorted(m.cell_sets)}")

# Surfaces: every vertex of this mesh is on its boundary, so the point order is kept.
m = meshio.read(os.path.join(T, "out_tets.off"))
check(len(m.points) == 8 and per_type(m) == {"triangle": 12}, f"out_tets.off: {len(m.points)} points, {per_type(m)}")
check(np.array_equal(m.points, ref.points[:8]), "out_tets.off: coordinates")

m = meshio.read(os.path.join(T, "out_mixed.stl"))
check(per_type(m) == {"triangle": 12 + 2 * 5}, f"out_mixed.stl: {per_type(m)}")
check(np.allclose(np.unique(m.points, axis=0), np.unique(ref.points.astype(np.float32), axis=0)),
      "out_mixed.stl: vertex positions")

m = meshio.read(os.path.join(T, "out_ascii.ply"))
check(per_type(m) == {"triangle": 12, "quad": 5}, f"out_ascii.ply: {per_type(m)}")
check(np.array_equal(m.points, ref.points), "out_ascii.ply: coordinates")
tag = per_type(m, "tag")
check(tag.get("triangle") == TAG["triangle"] and tag.get("quad") == TAG["quad"], f"out_ascii.ply: tags {tag}")

# meshio 5's binary PLY reader mishandles a scalar face property after the index list, so the binary
# file is checked with a direct parse of the (standard, row-wise) layout.
with open(os.path.join(T, "out_mixed.ply"), "rb") as fh:
    data = fh.read()
head, body = data.split(b"end_header\n", 1)
check(b"format binary_little_endian 1.0" in head and b"property int tag" in head, "out_mixed.ply: header")
nv = int(head.split(b"element vertex ")[1].split(b"\n")[0])
nf = int(head.split(b"element face ")[1].split(b"\n")[0])
pts = np.frombuffer(body[: nv * 24], dtype="<f8").reshape(-1, 3)
check(nv == 12 and np.array_equal(pts, ref.points), "out_mixed.ply: binary coordinates")
at, faces, ftags = nv * 24, [], []
for _ in range(nf):
    n = body[at]
    faces.append(struct.unpack_from("<%di" % n, body, at + 1))
    ftags.append(struct.unpack_from("<i", body, at + 1 + 4 * n)[0])
    at += 1 + 4 * n + 4
check(at == len(body) and ftags == TAG["triangle"] + TAG["quad"], f"out_mixed.ply: binary faces and tags {ftags}")
check([list(f) for f in faces[:12]] == conn(ref, "triangle").tolist(), "out_mixed.ply: binary triangles")

m = meshio.read(os.path.join(T, "out_mixed.obj"))
check(per_type(m) == {"triangle": 12, "quad": 5}, f"out_mixed.obj: {per_type(m)}")
check(np.array_equal(m.points, ref.points), "out_mixed.obj: coordinates")

# Foreign dialects through ivmesh: meshio's zlib-compressed VTU, ascii VTU, MSH 4.1 and MEDIT.
def via_ivmesh(src, name):
    out = os.path.join(T, "back_" + name + ".mesh")
    r = subprocess.run([IVMESH, "convert", src, out], capture_output=True, text=True)
    check(r.returncode == 0, f"ivmesh convert {name}: {r.stderr.strip()}")
    return meshio.read(out) if r.returncode == 0 else None


src = meshio.read(os.path.join(T, "out_mixed.vtu"))
variants = [
    ("meshio_zlib.vtu", dict(binary=True, compression="zlib")),
    ("meshio_raw.vtu", dict(binary=True, compression=None)),
    ("meshio_ascii.vtu", dict(binary=False)),
]
for name, kw in variants:
    p = os.path.join(T, name)
    meshio.write(p, src, file_format="vtu", **kw)
    back = via_ivmesh(p, name)
    if back is not None:
        # meshio's ascii VTU rounds coordinates; its binary ones are exact.
        same_volume_mesh(back, "ivmesh reading " + name, "medit:ref", "medit:ref", exact=kw["binary"])

# (meshio 5's own MSH 4.1 writer emits $Entities it cannot read back, so MSH from other writers
# is covered by a hand-written Gmsh-style file in tests/test_io_mesh.cpp instead.)
p = os.path.join(T, "meshio.mesh")
meshio.write(p, ref, file_format="medit")
back = via_ivmesh(p, "meshio.mesh")
if back is not None:
    same_volume_mesh(back, "ivmesh reading meshio.mesh", "medit:ref", "medit:ref")

# VTK itself (ParaView's reader), when Debian's python3-vtk9 is installed: it must read both VTU
# encodings, and what it writes (zlib-compressed appended raw, and ascii) must read through ivmesh.
try:
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
except ImportError:
    vtk = None
    print("python vtk not installed: skipping the VTK reader check")
if vtk is not None:
    for f in ("out_mixed.vtu", "out_b64.vtu"):
        r = vtk.vtkXMLUnstructuredGridReader()
        r.SetFileName(os.path.join(T, f))
        r.Update()
        g = r.GetOutput()
        check(r.GetErrorCode() == 0 and g.GetNumberOfPoints() == 12 and g.GetNumberOfCells() == 24, f"VTK reads {f}")
        if g.GetNumberOfCells() == 24:
            types = list(vtk_to_numpy(g.GetCellTypesArray()))
            check(types == [10] * 6 + [12] + [5] * 12 + [9] * 5, f"VTK {f}: cell types {types}")
            tags = list(vtk_to_numpy(g.GetCellData().GetArray("tag")))
            check(tags == [0] * 7 + TAG["triangle"] + TAG["quad"], f"VTK {f}: tags")
            check(np.array_equal(vtk_to_numpy(g.GetPoints().GetData()), ref.points), f"VTK {f}: coordinates")
            for mode, name in ((0, "vtk_ascii.vtu"), (2, "vtk_zlib.vtu")):
                w = vtk.vtkXMLUnstructuredGridWriter()
                w.SetFileName(os.path.join(T, name))
                w.SetInputData(g)
                w.SetDataMode(mode)
                if mode == 2:
                    w.SetCompressorTypeToZLib()
                    w.SetHeaderTypeToUInt64()
                w.Write()
                back = via_ivmesh(os.path.join(T, name), name)
                if back is not None:
                    same_volume_mesh(back, "ivmesh reading " + name, "medit:ref", "medit:ref", exact=(mode == 2))
            break

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("meshio accepted: vtu (raw, base64), msh, mesh, inp, off, stl, ply (ascii; binary parsed directly), obj;"
      " ivmesh read meshio's zlib/raw/ascii vtu and medit")
