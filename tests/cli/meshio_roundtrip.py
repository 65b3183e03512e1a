"""Checks ivmesh convert's outputs with meshio; see meshio_roundtrip.sh. argv: TMPDIR IVMESH."""
import os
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


for f in ("out_mixed.vtu", "out_raw.vtu", "out_b64.vtu"):  # zlib (the default), uncompressed, base64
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

# Abaqus: the volume elements, and the boundary as *SURFACE, TYPE=ELEMENT lines "element, Sk" that
# must name exactly the tagged faces (Abaqus face numbering; meshio skips *SURFACE, so parse it).
m = meshio.read(os.path.join(T, "out_mixed.inp"))
check(len(m.points) == 12 and np.array_equal(m.points, ref.points), "out_mixed.inp: points")
# Four of the hand-written triangles (on the cube side 3-4-8-7, cut along 3-8) are no tet's faces
# (the tets cut it along 4-7): they have no element to hang on and stay S3 elements, the rest are
# surfaces on element faces.
check(per_type(m) == {"tetra": 6, "hexahedron": 1, "triangle": 4}, f"out_mixed.inp: cells {per_type(m)}")
for t in ("tetra", "hexahedron"):
    check(np.array_equal(conn(m, t), conn(ref, t)), f"out_mixed.inp: {t} connectivity")
check({"REGION1", "REGION2", "REGION3"} <= set(m.cell_sets), f"out_mixed.inp: element sets {sorted(m.cell_sets)}")
ABAQUS_FACES = {4: [(0, 1, 2), (0, 3, 1), (1, 3, 2), (2, 3, 0)],
                8: [(0, 1, 2, 3), (4, 7, 6, 5), (0, 4, 5, 1), (1, 5, 6, 2), (2, 6, 7, 3), (3, 7, 4, 0)]}
elements = list(conn(ref, "tetra")) + list(conn(ref, "hexahedron"))  # numbered 1.. in this order
surfaces, name = {}, None
for line in open(os.path.join(T, "out_mixed.inp")).read().splitlines():
    if line.startswith("*"):
        name = line.split("NAME=")[1] if line.startswith("*SURFACE, TYPE=ELEMENT") else None
    elif name:
        e, label = (x.strip() for x in line.split(","))
        cell = elements[int(e) - 1]
        surfaces.setdefault(name, []).append(frozenset(int(cell[i]) for i in ABAQUS_FACES[len(cell)][int(label[1:]) - 1]))
element_faces = {frozenset(int(c[i]) for i in f) for c in elements for f in ABAQUS_FACES[len(c)]}
want, loose = {}, []
for t in ("triangle", "quad"):
    for face, tag in zip(conn(ref, t), TAG[t]):
        f = frozenset(int(v) for v in face)
        if f in element_faces:
            want.setdefault({1: "ISO1", 2: "ISO2", 4: "VOLUME_EDGE"}[tag], []).append(f)
        else:
            loose.append(f)
check(len(loose) == 4 and sorted(map(sorted, loose)) == sorted(sorted(int(v) for v in f) for f in conn(m, "triangle")),
      f"out_mixed.inp: the S3 elements are the faces on no tet: {loose}")
check({k: sorted(map(sorted, v)) for k, v in surfaces.items()} == {k: sorted(map(sorted, v)) for k, v in want.items()},
      f"out_mixed.inp: *SURFACE faces {surfaces}")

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

# Binary PLY: meshio's reader takes only vertex_indices on faces, so the tags live in ascii PLY.
m = meshio.read(os.path.join(T, "out_mixed.ply"))
check(per_type(m) == {"triangle": 12, "quad": 5}, f"out_mixed.ply: {per_type(m)}")
check(np.array_equal(m.points, ref.points), "out_mixed.ply: coordinates")
for t in ("triangle", "quad"):
    check(np.array_equal(conn(m, t), conn(ref, t)), f"out_mixed.ply: {t} connectivity")

m = meshio.read(os.path.join(T, "out_mixed.obj"))
check(per_type(m) == {"triangle": 12, "quad": 5}, f"out_mixed.obj: {per_type(m)}")
check(np.array_equal(m.points, ref.points), "out_mixed.obj: coordinates")

# XDMF: meshio 5 reads a Domain of one Grid only ("Only supports one grid right now"), while dolfinx
# reads the cell and facet tags from sibling Grids (read_meshtags(mesh, "tag")), so meshio refuses
# the whole file. Its reader does read the "mesh" Grid's data, handed that Grid alone: points,
# tets and region straight from the .h5.
import xml.etree.ElementTree as ET  # noqa: E402
try:
    import h5py  # noqa: F401 (meshio's XDMF reader needs it for the HDF5 data)
except ImportError:
    h5py = None
    print("h5py not installed: skipping the XDMF check (tools/test.sh installs python3-h5py)")
if h5py:
    xdmf = os.path.join(T, "out_tets.xdmf")
    try:
        meshio.xdmf.read(xdmf)  # meshio.read would print the refusal and exit
        check(False, "meshio now reads the three-grid XDMF: round-trip all of it")
    except meshio.ReadError as e:
        check("one grid" in str(e), f"out_tets.xdmf: meshio's refusal: {e}")
    tree = ET.parse(xdmf)
    domain = tree.getroot().find("Domain")
    for g in [g for g in domain if g.get("Name") != "mesh"]:
        domain.remove(g)
    tree.write(os.path.join(T, "out_tets_mesh_grid.xdmf"))
    m = meshio.read(os.path.join(T, "out_tets_mesh_grid.xdmf"))
    check(np.array_equal(m.points, ref.points), "out_tets.xdmf: coordinates are bit-exact")
    check(np.array_equal(conn(m, "tetra"), conn(ref, "tetra")), "out_tets.xdmf: tetra connectivity")
    check(per_type(m, "region") == {"tetra": REGION["tetra"]}, f"out_tets.xdmf: region {per_type(m, 'region')}")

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

# VTK itself (ParaView's reader), when Debian's python3-vtk9 is installed: it must read every VTU
# encoding, and what it writes (zlib-compressed appended raw, and ascii) must read through ivmesh;
# its PLY reader must read both PLY files.
try:
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
except ImportError:
    vtk = None
    print("python vtk not installed: skipping the VTK reader check")
if vtk is not None:
    for f in ("out_mixed.vtu", "out_raw.vtu", "out_b64.vtu"):
        r = vtk.vtkXMLUnstructuredGridReader()
        r.SetFileName(os.path.join(T, f))
        r.Update()
        g = r.GetOutput()
        check(r.GetErrorCode() == 0 and g.GetNumberOfPoints() == 12 and g.GetNumberOfCells() == 24, f"VTK reads {f}")
        if g.GetNumberOfCells() != 24:
            continue
        types = list(vtk_to_numpy(g.GetCellTypesArray()))
        check(types == [10] * 6 + [12] + [5] * 12 + [9] * 5, f"VTK {f}: cell types {types}")
        tags = list(vtk_to_numpy(g.GetCellData().GetArray("tag")))
        check(tags == [0] * 7 + TAG["triangle"] + TAG["quad"], f"VTK {f}: tags")
        check(np.array_equal(vtk_to_numpy(g.GetPoints().GetData()), ref.points), f"VTK {f}: coordinates")
        if f != "out_mixed.vtu":
            continue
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
    # A second PLY reader: VTK's, on the binary and the ascii file.
    for f in ("out_mixed.ply", "out_ascii.ply"):
        r = vtk.vtkPLYReader()
        r.SetFileName(os.path.join(T, f))
        r.Update()
        p = r.GetOutput()
        check(p.GetNumberOfPoints() == 12 and p.GetNumberOfPolys() == 17, f"VTK reads {f}: {p.GetNumberOfPolys()} faces")
        if p.GetNumberOfPoints() == 12:
            check(np.array_equal(vtk_to_numpy(p.GetPoints().GetData()), ref.points.astype(np.float32)) or
                  np.array_equal(vtk_to_numpy(p.GetPoints().GetData()), ref.points), f"VTK {f}: coordinates")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("meshio accepted: vtu (zlib, raw, base64), msh, mesh, inp (+ *SURFACE parsed), off, stl, ply (binary, ascii), obj;"
      " ivmesh read meshio's zlib/raw/ascii vtu and medit")
