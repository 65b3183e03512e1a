"""ivmesh: volumetric images to tetrahedral, hexahedral and surface finite-element meshes.

    import numpy as np, ivmesh
    z, y, x = np.mgrid[:40, :40, :40]                  # arrays are indexed [z, y, x]
    vol = ivmesh.Volume(12.0 - np.sqrt((x - 20.0)**2 + (y - 20.0)**2 + (z - 20.0)**2), spacing=(0.5, 0.5, 0.5))
    m = ivmesh.mesh(vol, iso=0.0)                      # a ball, radius 12 voxels = 6 units
    print(m, ivmesh.check(m)["valid"]); ivmesh.write(m, "ball.vtu")

The functions run the library's own pipeline, the one `ivmesh mesh` runs, so a mesh made here is
the mesh the CLI writes for the same volume and options. Errors raise ValueError (bad usage or
input) or RuntimeError (resources, device, internal) with the message the CLI prints after
"ivmesh: "; options are named there as the CLI spells them (--max-size is max_size=, --no-improve
is improve=False).
"""
import os as _os
import sys as _sys
import time as _time

from . import _ivmesh
from ._ivmesh import Mesh, Volume

__version__ = _ivmesh.__version__
__all__ = ["Volume", "Mesh", "read_volume", "write_volume", "denoise", "mesh", "check", "write", "read_mesh",
           "slice", "print_progress"]

Volume.__doc__ = """A scalar volume: Volume(array, spacing=(1, 1, 1), origin=(0, 0, 0), direction=None, nan_as=None).

array is indexed [z, y, x] (C order, as numpy users hold volumes; SimpleITK's GetArrayFromImage
gives this): its last axis is ivmesh's x, its first is z. ivmesh stores samples x fastest, which is
exactly that array's memory order, so sample array[k, j, i] is ivmesh's sample (i, j, k) at
origin + direction @ (spacing * (i, j, k)). spacing and origin are (x, y, z), and column c of the
3x3 direction matrix is grid axis c's unit vector (x first), as ITK and SimpleITK give them. For
an array indexed [x, y, z] (nibabel's get_fdata()), pass array.transpose(2, 1, 0).

The samples are copied as float32; NaN or infinite samples are refused unless nan_as replaces
them. Properties: array (a read-only [z, y, x] view of ivmesh's copy), dims (x, y, z), shape
(z, y, x), spacing, origin, direction, sample_type, source."""

Mesh.__doc__ = """A mesh: vertices and elements, in physical space when made by ivmesh.mesh().

Arrays (numpy; read-only views of the mesh's own memory, no copy, except points):
  points        (N, 3) float64, a copy (the library keeps x, y, z apart: also views)
  tets          (M, 4) uint32, positive volume;        tet_region (M,) int32
  hexes         (H, 8) uint32, VTK_HEXAHEDRON order;   hex_region (H,) int32
  triangles     (T, 3) uint32, the boundary, outward;  triangle_tag (T,) int32
  quads         (Q, 4) uint32, outward;                quad_tag (Q,) int32
  triangle_labels (T, 2) int32 in labels mode, else empty
cells, cell_type, regions, faces, face_type and tags give the one volume element type and the one
face type present. Boundary tags: 1 the surface F = iso, 2 F = iso2, 3 exterior mode's outer
boundary, 4 where the volume's edge cuts the region. report is the pipeline's report (what
`mesh --report` writes) for a mesh made by ivmesh.mesh(), else None. to_meshio() gives a
meshio.Mesh with cell data region and tag, as the VTU file carries them.

Mesh(points, tets=None, hexes=None, triangles=None, quads=None, tet_region=None, hex_region=None,
triangle_tag=None, quad_tag=None) builds one from arrays (for check() and write())."""


def _cells(self):
    return self.tets if len(self.tets) or not len(self.hexes) else self.hexes


def _cell_type(self):
    return "tetra" if len(self.tets) else "hexahedron" if len(self.hexes) else None


def _regions(self):
    return self.tet_region if len(self.tets) or not len(self.hexes) else self.hex_region


def _faces(self):
    return self.triangles if len(self.triangles) or not len(self.quads) else self.quads


def _face_type(self):
    return "triangle" if len(self.triangles) else "quad" if len(self.quads) else None


def _tags(self):
    return self.triangle_tag if len(self.triangles) or not len(self.quads) else self.quad_tag


def _to_meshio(self):
    """The mesh as a meshio.Mesh: cell blocks tetra, hexahedron, triangle, quad (those present, in
    that order, as ivmesh's files hold them) with cell data "region" (0 on faces) and "tag" (0 on
    volume elements). meshio is imported here, so ivmesh works without it."""
    try:
        import meshio
    except ImportError as e:
        raise ImportError("Mesh.to_meshio() needs meshio, which is not installed "
                          "(Debian: apt-get install python3-meshio; or pip install meshio)") from e
    import numpy as np
    blocks, region, tag = [], [], []
    for kind, conn, reg, tg in (("tetra", self.tets, self.tet_region, None),
                                ("hexahedron", self.hexes, self.hex_region, None),
                                ("triangle", self.triangles, None, self.triangle_tag),
                                ("quad", self.quads, None, self.quad_tag)):
        if len(conn) == 0:
            continue
        blocks.append((kind, conn))
        n = len(conn)
        region.append(reg if reg is not None else np.zeros(n, dtype=np.int32))
        tag.append(tg if tg is not None else np.zeros(n, dtype=np.int32))
    return meshio.Mesh(self.points, blocks, cell_data={"region": region, "tag": tag})


def _repr(self):
    c = self.counts
    return ("<ivmesh.Mesh: {vertices} vertices, {tets} tets, {hexes} hexes, {triangles} triangles, "
            "{quads} quads>".format(**c))


Mesh.cells = property(_cells, doc="the volume elements: tets, or hexes when the mesh has no tets")
Mesh.cell_type = property(_cell_type, doc='"tetra", "hexahedron" or None (a surface mesh)')
Mesh.regions = property(_regions, doc="the region of each of cells")
Mesh.faces = property(_faces, doc="the boundary faces: triangles, or quads when there are no triangles")
Mesh.face_type = property(_face_type, doc='"triangle", "quad" or None')
Mesh.tags = property(_tags, doc="the boundary tag of each of faces")
Mesh.to_meshio = _to_meshio
Mesh.__repr__ = _repr


# The CLI's option names, as keywords: --no-X is X=False.
_MESH_OPTIONS = {
    "mode": None, "iso2": None, "below": False, "element": None, "outer": None, "radius": None,
    "topology": True, "max_splits": None, "tol": None, "error": None, "max_size": None,
    "min_size": None, "refine": None, "size_field": None, "improve": True, "improve_effort": None,
    "backend": None, "device": None, "check": True, "progress": None,
    "denoise": False, "bilateral": None, "diffusion": None,
    "labels": None, "min_voxels": None, "smooth_labels": None,
}


def read_volume(path, **options):
    """Reads a volume file (raw, NRRD .nrrd/.nhdr, MetaImage .mhd/.mha, NIfTI .nii/.nii.gz) into
    a Volume, as every `ivmesh` command does. Options as the CLI's volume options: raw=False,
    dims=(x, y, z), type="uint8".."float64", endian="little", spacing=(x, y, z), header_bytes=0
    (raw files), nan_as=None (replace NaN/Inf samples; default: refuse them), max_memory=0 (bytes;
    0: half the RAM)."""
    return _ivmesh.read_volume(_os.fspath(path), **options)


def denoise(volume, bilateral=None, diffusion=None, backend=None, device=None):
    """Denoises a volume as `ivmesh denoise` does and returns (Volume, parameters): bilateral=
    (sigma_s voxels, sigma_r data units) first, then diffusion=(iterations, K) Perona-Malik steps;
    with neither, the default estimated from the data (README, Denoising). parameters is the dict
    `mesh --denoise` puts in its report (the values used, the estimate, the backend)."""
    return _ivmesh._denoise(_volume_of(volume, "denoise"), bilateral, diffusion, backend, device)


def write_volume(volume, path, gzip=True):
    """Writes a Volume as NRRD (attached, gzip unless gzip=False), as `ivmesh phantom` does."""
    _ivmesh.write_volume(volume, _os.fspath(path), gzip=gzip)


def read_mesh(path):
    """Reads a mesh file (.vtu as ivmesh writes it, .msh Gmsh 4.1 ASCII, .mesh MEDIT) into a Mesh
    (its regions and tags from the file's cell data or groups), as `ivmesh check` does."""
    return _ivmesh.read_mesh(_os.fspath(path))


def write(mesh, path, compress=True, base64=False, ply_ascii=False):
    """Writes a Mesh, format by extension as `mesh --out`: .vtu .msh .mesh .inp .xdmf (+ .h5),
    surfaces .off .stl .ply .obj; atomically (a temporary beside it, renamed when complete).
    compress=False is --no-compress (VTU), base64=True --base64, ply_ascii=True --ply-ascii."""
    _ivmesh.write(mesh, _os.fspath(path), compress=compress, base64=base64, ply_ascii=ply_ascii)


def slice(mesh, path, volume=None, axis="z", at=None, color="region"):
    """Draws the mesh's cut through one plane as `ivmesh slice` does (.png or .svg by extension):
    over the volume's voxel plane `at` along axis "x", "y" or "z" (default its middle plane) when
    a volume is given, else at the physical coordinate `at` on white. color="quality" fills by
    min dihedral (tets) or scaled Jacobian (hexes). Returns (tets cut, hexes cut)."""
    if volume is not None:
        volume = _volume_of(volume, "slice")
    return _ivmesh.slice(mesh, _os.fspath(path), volume, axis=axis, at=at, color=color)


def check(mesh, volume=None, iso=None, iso2=None, progress=None):
    """The independent checker's report as a dict (`ivmesh check --json`: valid, problems,
    counts, inverted, boundary {closed, manifold, components [{tag, genus, ...}]}, volume,
    quality, ...; see src/check/checker.hpp). With a volume and iso (and iso2), each boundary
    vertex's distance to its isosurface too (iso_distance_vox). The mesh must be in the volume's
    physical space, as mesh() makes it."""
    if volume is not None:
        volume = _volume_of(volume, "check")
    if progress is True:
        progress = print_progress()
    return _ivmesh.check(mesh, volume, iso, iso2=iso2, progress=progress or None)


def _closest_word(word, candidates):
    """The CLI's "did you mean" rule (tools/suggest.cpp): the nearest candidate within an optimal
    string alignment distance of a third of the word (1 to 3), else one the word abbreviates."""
    def distance(a, b):
        d = [[i + j if i * j == 0 else 0 for j in range(len(b) + 1)] for i in range(len(a) + 1)]
        for i in range(1, len(a) + 1):
            for j in range(1, len(b) + 1):
                d[i][j] = min(d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1]))
                if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                    d[i][j] = min(d[i][j], d[i - 2][j - 2] + 1)
        return d[len(a)][len(b)]
    limit = min(max(len(word) // 3, 1), 3)
    best, best_d = "", limit + 1
    for c in candidates:
        dc = distance(word, c)
        if dc < best_d:
            best, best_d = c, dc
    if best or len(word) < 3:
        return best
    return next((c for c in candidates if c.startswith(word)), "")


def _volume_of(v, what):
    if isinstance(v, Volume):
        return v
    if isinstance(v, str) or hasattr(v, "__fspath__"):
        return read_volume(v)
    if hasattr(v, "__array__"):
        return Volume(v)
    raise TypeError("%s: expected an ivmesh.Volume, a numpy array [z, y, x] or a path, got %s"
                    % (what, type(v).__name__))


def mesh(volume, iso=None, **options):
    """Meshes a volume as `ivmesh mesh` does; returns an ivmesh.Mesh in physical space (a list of
    them when tol is a list: one per tolerance, from one octree build).

    volume: an ivmesh.Volume, a numpy array indexed [z, y, x] (spacing 1, origin 0) or a path
    (read with read_volume). iso: the isovalue (the lower one in interval mode), or "auto" for the
    contour spectrum's strongest suggestion. The options are the CLI's, with their defaults:

      mode="interior"      interior | exterior | interval | surface | labels (an integer array, one
                           region per nonzero label; no iso; element tet or tri)
      iso2=None            the upper isovalue (interval mode)
      below=False          interior is F <= iso
      element="tet"        tet | hex | tri | quad (surface mode: tri or quad)
      outer="sphere"       exterior mode's outer boundary: sphere | box
      radius=None          the outer sphere's radius, physical units (default: just inside the volume)
      topology=True        the topology subdivision of ambiguous cells (--no-topology: False)
      max_splits=None      most cells the subdivision may split
      tol=0.25             adaptive tolerance in voxels (0: uniform); a list gives one mesh each
      error="qef"          qef | eq5
      max_size=None        largest cell edge, voxels
      min_size=None        no boundary leaf smaller than this, voxels, where the topology allows
      refine=None          a physical box (x0, y0, z0, x1, y1, z1[, size]) meshed at most size
                           voxels fine (default 1), or a list of them
      size_field=None      a Volume (or array [z, y, x]) on the same grid: the largest edge, voxels
      improve=True         the tet quality improvement (--no-improve: False)
      improve_effort=None  normal | high
      backend="auto"       auto | cpu | vulkan (the mesh is the same on each)
      device=None          the Vulkan device index
      check=True           run the checker: report["check"] (--no-check: False)
      denoise=False        denoise the volume first (as denoise()); the mesh and its check are of
                           the denoised volume, report["parameters"]["denoise"] says how
      bilateral=None       with denoise: (sigma_s, sigma_r), as --bilateral
      diffusion=None       with denoise: (iterations, K), as --diffusion (neither: the default)
      labels=None          labels mode: mesh only these labels, e.g. [1, 3, 7] (default: all)
      min_voxels=None      labels mode: drop regions of fewer samples (report["labels"]["dropped"])
      smooth_labels=None   labels mode: Gaussian sigma (voxels) of each label's indicator
      progress=None        a callable given one dict per stage event: {"stage", "kind" ("begin",
                           "update", "end"), "fraction"} and at the end "ms" and "counts"; True
                           prints one line per finished stage on sys.stderr (print_progress)

    The result's report holds the parameters, counts, counters, timings_ms, quality_before/after
    and check, as `mesh --report` writes them. Ctrl-C stops a long run with KeyboardInterrupt at
    the next stage or improvement pass.
    """
    for k in options:
        if k not in _MESH_OPTIONS:
            near = _closest_word(k, ["iso"] + list(_MESH_OPTIONS))
            raise TypeError("mesh() got an unexpected keyword argument '%s'%s"
                            % (k, " (did you mean '%s'?)" % near if near else ""))
    o = dict(_MESH_OPTIONS)
    o.update(options)
    if o["size_field"] is not None:
        o["size_field"] = _volume_of(o["size_field"], "size_field")
    if o["progress"] is True:
        o["progress"] = print_progress()
    elif o["progress"] is False:
        o["progress"] = None
    return _ivmesh._mesh(_volume_of(volume, "mesh"), iso, **o)


class print_progress:
    """A progress callable for mesh(progress=...) and check(progress=...): one line per finished
    stage on `file` (default sys.stderr), "[ivmesh] improve  100%  1234 ms", as the CLI prints
    them; on a terminal the running stage's line is redrawn with its percentage, at most 10 times a
    second. verbose=True adds each stage's counts."""

    def __init__(self, file=None, verbose=False):
        self.file = file
        self.verbose = verbose
        self._open = False
        self._last = 0.0

    def __call__(self, e):
        f = self.file or _sys.stderr
        tty = hasattr(f, "isatty") and f.isatty()
        if e["kind"] == "end":
            line = "[ivmesh] %-15s 100%% %8.0f ms" % (e["stage"], e["ms"])
            if self.verbose and e["counts"]:
                line += "  " + ", ".join("%s %s" % kv for kv in e["counts"].items())
            f.write(("\r\x1b[K" if tty and self._open else "") + line + "\n")
            self._open = False
        elif tty:
            now = _time.monotonic()
            if e["kind"] == "update" and now - self._last < 0.1:
                return
            f.write("\r\x1b[K[ivmesh] %-15s %3d%%" % (e["stage"], int(e["fraction"] * 100)))
            self._last = now
            self._open = True
        f.flush()
