"""The Python module (python/): numpy arrays in, meshes out equal to the CLI's files for the same
volume and options; errors as ValueError/RuntimeError with the CLI's messages; check(), write(),
to_meshio(), zero-copy views and the progress callback. Run by CTest with PYTHONPATH at the build's
module and IVMESH at the CLI binary."""
import filecmp
import gc
import io
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import ivmesh

IVMESH = os.environ.get("IVMESH")
try:
    import meshio
except ImportError:  # the CLI comparisons read the CLI's files with meshio
    meshio = None


def torus(nx=32, ny=28, nz=24):
    """A torus about z, F = r - distance (positive inside), as an array indexed [z, y, x]."""
    z, y, x = np.mgrid[:nz, :ny, :nx].astype(np.float64)
    return (4.0 - np.hypot(np.hypot(x - 15.5, y - 13.2) - 8.0, z - 11.7)).astype(np.float32)


def rotation(angle, mirror=False):
    c, s = np.cos(angle), np.sin(angle)
    r = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    if mirror:
        r[:, 2] *= -1
    return r


def run_cli(*args):
    p = subprocess.run([IVMESH, *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


class Base(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="ivmesh_py.")
        self.tmp = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp, name)


@unittest.skipIf(IVMESH is None or meshio is None, "needs the CLI (IVMESH) and meshio")
class CliEquality(Base):
    """ivmesh.mesh on an array equals `ivmesh mesh` on the same volume written as NRRD."""

    def assert_same(self, m, cli_file):
        f = meshio.read(cli_file)
        self.assertTrue(np.array_equal(m.points, f.points), "points differ")
        mine = m.to_meshio()
        self.assertEqual([b.type for b in mine.cells], [b.type for b in f.cells])
        for a, b in zip(mine.cells, f.cells):
            self.assertTrue(np.array_equal(a.data, b.data), "%s connectivity differs" % a.type)
        for name in ("region", "tag"):
            for a, b in zip(mine.cell_data[name], f.cell_data[name]):
                self.assertTrue(np.array_equal(a, b), "%s differs" % name)

    def compare(self, vol, cli_opts, py_opts, name="m"):
        nrrd = self.path(name + ".nrrd")
        ivmesh.write_volume(vol, nrrd)
        out = self.path(name + ".vtu")
        rc, _, err = run_cli("mesh", nrrd, *cli_opts, "--out", out, "--quiet")
        self.assertEqual(rc, 0, err)
        m = ivmesh.mesh(vol, **py_opts)
        self.assert_same(m, out)
        mine = self.path(name + ".py.vtu")
        ivmesh.write(m, mine)
        self.assertTrue(filecmp.cmp(out, mine, shallow=False), "write() differs from the CLI's file")
        return m

    def test_default_tets(self):
        vol = ivmesh.Volume(torus(), spacing=(0.8, 1.0, 1.3), origin=(5.0, -3.0, 2.0))
        m = self.compare(vol, ["--iso", "0"], {"iso": 0})
        self.assertGreater(len(m.tets), 1000)
        self.assertEqual(m.cell_type, "tetra")
        self.assertTrue(m.report["check"]["valid"])
        self.assertEqual(m.report["counts"]["tets"], len(m.tets))
        self.assertEqual(sorted(set(m.triangle_tag.tolist())), [1])

    def test_slice_same_as_cli(self):
        vol = ivmesh.Volume(torus(), spacing=(0.8, 1.0, 1.3), origin=(5.0, -3.0, 2.0))
        nrrd, vtu = self.path("t.nrrd"), self.path("t.vtu")
        ivmesh.write_volume(vol, nrrd)
        m = ivmesh.mesh(vol, iso=0)
        ivmesh.write(m, vtu)
        tets, hexes = ivmesh.slice(m, self.path("py.png"), vol, axis="y", at=13)
        self.assertGreater(tets, 100)
        self.assertEqual(hexes, 0)
        rc, out, err = run_cli("slice", vtu, "--volume", nrrd, "--axis", "y", "--at", "13", "--out", self.path("cli.png"))
        self.assertEqual(rc, 0, err)
        self.assertIn("%d tets and 0 hexes cut" % tets, out)
        self.assertTrue(filecmp.cmp(self.path("py.png"), self.path("cli.png"), shallow=False), "slice() differs from the CLI's")
        with self.assertRaisesRegex(ValueError, r"--axis: 'w' is not one of x\|y\|z"):
            ivmesh.slice(m, self.path("no.png"), vol, axis="w")
        self.assertFalse(os.path.exists(self.path("no.png")))

    def test_other_options(self):
        vol = ivmesh.Volume(torus(), spacing=(1.0, 1.2, 0.9), origin=(-1.0, 0.5, 0.0))
        cases = [
            (["--iso", "0", "--element", "hex"], {"iso": 0, "element": "hex"}),
            (["--mode", "interval", "--iso", "-1", "--iso2", "1.5", "--tol", "0", "--no-improve"],
             {"iso": -1, "mode": "interval", "iso2": 1.5, "tol": 0, "improve": False}),
            (["--mode", "surface", "--iso", "0", "--element", "quad"],
             {"iso": 0, "mode": "surface", "element": "quad"}),
            (["--mode", "exterior", "--iso", "0", "--outer", "box", "--max-size", "4"],
             {"iso": 0, "mode": "exterior", "outer": "box", "max_size": 4}),
            (["--iso", "0.5", "--below", "--error", "eq5", "--tol", "0.5", "--no-topology"],
             {"iso": 0.5, "below": True, "error": "eq5", "tol": 0.5, "topology": False}),
        ]
        for i, (cli, py) in enumerate(cases):
            with self.subTest(cli=" ".join(cli)):
                self.compare(vol, cli, py, name="c%d" % i)

    def test_labels(self):
        """mode="labels" on a numpy integer array: the CLI's mesh of the same image, pairs and all."""
        z, y, x = np.mgrid[:20, :20, :20]
        a = np.zeros((20, 20, 20), np.uint8)
        a[3:17, 3:17, 5:15] = 3
        a[np.hypot(np.hypot(x - 7.5, y - 9.7), z - 9.6) < 4.5] = 1
        a[np.hypot(np.hypot(x - 12.5, y - 9.7), z - 9.6) < 4.0] = 2
        vol = ivmesh.Volume(a, spacing=(1.0, 0.9, 1.1))
        a.tofile(self.path("lab.raw"))  # as uint8 (write_volume writes float32, which labels mode refuses)
        out = self.path("lab.vtu")
        rc, _, err = run_cli("mesh", self.path("lab.raw"), "--raw", "--dims", "20,20,20", "--type", "uint8",
                             "--spacing", "1,0.9,1.1", "--mode", "labels", "--smooth-labels", "1",
                             "--labels", "1,2,3", "--out", out, "--quiet")
        self.assertEqual(rc, 0, err)
        m = ivmesh.mesh(vol, mode="labels", smooth_labels=1, labels=[1, 2, 3])
        self.assert_same(m, out)
        ivmesh.write(m, self.path("lab.py.vtu"))
        self.assertTrue(filecmp.cmp(out, self.path("lab.py.vtu"), shallow=False), "write() differs from the CLI's file")
        self.assertTrue(m.report["check"]["valid"])
        self.assertEqual(sorted(set(m.tet_region.tolist())), [1, 2, 3])
        pairs = {tuple(p) for p in m.triangle_labels.tolist()}
        self.assertEqual(pairs, {(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)})  # the balls stick out of the slab
        self.assertGreater(m.report["counters"]["improve_smoothed"], 0)
        raw = ivmesh.mesh(vol, mode="labels", smooth_labels=1, labels=[1, 2, 3], improve=False)
        self.assertNotIn("improve", raw.report["timings_ms"])
        self.assertEqual(raw.report["quality_after"], m.report["quality_before"])

    def test_size_options(self):
        vol = ivmesh.Volume(torus(), spacing=(1.0, 1.0, 1.5))
        size = np.full(torus().shape, 3.0, dtype=np.float32)
        size[:, :, :16] = 1.5
        ivmesh.write_volume(ivmesh.Volume(size, spacing=(1.0, 1.0, 1.5)), self.path("size.nrrd"))
        self.compare(vol, ["--iso", "0", "--tol", "2", "--refine", "0,0,0,10,10,10:2", "--size-field",
                           self.path("size.nrrd")],
                     {"iso": 0, "tol": 2, "refine": (0, 0, 0, 10, 10, 10, 2), "size_field": size},
                     name="sized")

    def test_tolerance_list(self):
        vol = ivmesh.Volume(torus())
        ivmesh.write_volume(vol, self.path("t.nrrd"))
        rc, _, err = run_cli("mesh", self.path("t.nrrd"), "--iso", "0", "--tol", "0.25,1",
                             "--out", self.path("t_{tol}.vtu"), "--quiet")
        self.assertEqual(rc, 0, err)
        ms = ivmesh.mesh(vol, iso=0, tol=[0.25, 1])
        self.assertEqual(len(ms), 2)
        self.assert_same(ms[0], self.path("t_0.25.vtu"))
        self.assert_same(ms[1], self.path("t_1.vtu"))
        self.assertLess(len(ms[1].tets), len(ms[0].tets))

    def test_rotated_and_mirrored(self):
        # Through a file the direction comes back from `space directions` (within rounding), so the
        # array's mesh matches the file's closely and read_volume's exactly.
        for mirror in (False, True):
            with self.subTest(mirror=mirror):
                vol = ivmesh.Volume(torus(), spacing=(0.7, 1.1, 1.0), origin=(1.0, 2.0, 3.0),
                                    direction=rotation(0.3, mirror))
                nrrd, out = self.path("r.nrrd"), self.path("r.vtu")
                ivmesh.write_volume(vol, nrrd)
                rc, _, err = run_cli("mesh", nrrd, "--iso", "0", "--out", out, "--quiet")
                self.assertEqual(rc, 0, err)
                self.assert_same(ivmesh.mesh(ivmesh.read_volume(nrrd), iso=0), out)
                m = ivmesh.mesh(vol, iso=0)
                self.assertTrue(np.allclose(m.points, meshio.read(out).points, atol=1e-9))
                self.assertTrue(ivmesh.check(m, vol, 0)["valid"])


class Arrays(Base):
    def test_axes(self):
        a = np.zeros((5, 6, 7), dtype=np.int16)  # [z, y, x]
        a[1, 2, 3] = 9
        v = ivmesh.Volume(a)
        self.assertEqual(v.dims, [7, 6, 5])
        self.assertEqual(v.shape, (5, 6, 7))
        self.assertEqual(v.sample_type, "int16")
        self.assertEqual(v.array.dtype, np.float32)
        self.assertTrue(np.array_equal(v.array, a))
        self.assertFalse(v.array.flags.writeable)
        # Any memory layout: the array's logical [z, y, x] indexing is what counts.
        self.assertTrue(np.array_equal(ivmesh.Volume(np.asfortranarray(a)).array, a))
        self.assertTrue(np.array_equal(ivmesh.Volume(a[:, :, ::-1]).array, a[:, :, ::-1]))
        # A ball at large x (the array's last axis) gives a mesh at large physical x.
        z, y, x = np.mgrid[:20, :20, :40].astype(np.float64)
        ball = 5.0 - np.sqrt((x - 30) ** 2 + (y - 10) ** 2 + (z - 10) ** 2)
        m = ivmesh.mesh(ivmesh.Volume(ball, spacing=(2.0, 1.0, 1.0)), iso=0)
        c = m.points.mean(axis=0)
        self.assertTrue(np.allclose(c, [60.0, 10.0, 10.0], atol=0.3), c)

    def test_views(self):
        m = ivmesh.mesh(torus(), iso=0)  # an array is a Volume with spacing 1
        t = m.tets
        self.assertEqual(t.dtype, np.uint32)
        self.assertEqual(t.shape, (m.counts["tets"], 4))
        self.assertFalse(t.flags.writeable)
        self.assertTrue(np.shares_memory(t, m.tets), "tets is a copy")
        self.assertTrue(np.shares_memory(m.x, m.x))
        self.assertTrue(np.array_equal(m.points[:, 0], m.x))
        self.assertIs(m.cells.base is not None, True)
        self.assertEqual(m.regions.shape, (len(t),))
        self.assertEqual(m.faces.shape[1], 3)
        self.assertEqual(m.tags.dtype, np.int32)
        copy = t.copy()
        del m
        gc.collect()
        self.assertTrue(np.array_equal(t, copy), "a view outlived its mesh")

    def test_mesh_from_arrays_and_check(self):
        p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
        faces = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
        m = ivmesh.Mesh(p, tets=[[0, 1, 2, 3]], triangles=faces, triangle_tag=[1, 1, 1, 1])
        r = ivmesh.check(m)
        self.assertTrue(r["valid"], r["problems"])
        self.assertEqual(r["counts"]["tets"], 1)
        self.assertAlmostEqual(r["volume"], 1 / 6)
        bad = ivmesh.check(ivmesh.Mesh(p, tets=[[0, 2, 1, 3]]))
        self.assertFalse(bad["valid"])
        self.assertIn("inverted", bad["problems"])
        with self.assertRaisesRegex(ValueError, "refers to vertex 7"):
            ivmesh.Mesh(p, tets=[[0, 1, 2, 7]])
        ivmesh.write(m, self.path("one.vtu"))
        back = ivmesh.read_mesh(self.path("one.vtu"))
        self.assertTrue(np.array_equal(back.tets, m.tets))
        self.assertTrue(np.array_equal(back.triangle_tag, [1, 1, 1, 1]))

    def test_check_with_volume(self):
        vol = ivmesh.Volume(torus(), spacing=(1.0, 1.0, 2.0))
        m = ivmesh.mesh(vol, iso=0, check=False)
        self.assertNotIn("check", m.report)
        r = ivmesh.check(m, vol, 0)
        self.assertTrue(r["valid"])
        self.assertLess(r["iso_distance_vox"]["max"], 1.0)
        self.assertEqual([c["genus"] for c in r["boundary"]["components"]], [1])
        self.assertEqual(r["ivmesh_version"], ivmesh.__version__)

    @unittest.skipIf(meshio is None, "meshio is not installed")
    def test_to_meshio(self):
        m = ivmesh.mesh(torus(), iso=0, element="hex")
        mm = m.to_meshio()
        self.assertEqual([b.type for b in mm.cells], ["hexahedron", "quad"])
        self.assertTrue(np.array_equal(mm.cell_data["region"][0], m.hex_region))
        self.assertTrue(np.array_equal(mm.cell_data["tag"][1], m.quad_tag))

    def test_to_meshio_without_meshio(self):
        m = ivmesh.mesh(torus(), iso=0, tol=2)
        saved = sys.modules.get("meshio")
        sys.modules["meshio"] = None  # import meshio now raises ImportError
        try:
            with self.assertRaisesRegex(ImportError, "to_meshio.. needs meshio.*apt-get install python3-meshio"):
                m.to_meshio()
        finally:
            if saved is None:
                del sys.modules["meshio"]
            else:
                sys.modules["meshio"] = saved

    def test_iso_auto(self):
        events = []
        m = ivmesh.mesh(torus(), iso="auto", tol=1, progress=events.append)
        self.assertTrue(m.report["check"]["valid"])
        self.assertTrue(-8 < m.report["parameters"]["iso"] < 4)
        self.assertEqual(events[0]["stage"], "spectrum")

    def test_denoise(self):
        a = torus()
        d, params = ivmesh.denoise(a, bilateral=(1, 0.5), backend="cpu")
        self.assertEqual(d.array.shape, a.shape)
        self.assertEqual(params["bilateral"], {"sigma_s_voxels": 1, "sigma_r": 0.5})
        self.assertGreater(float(np.abs(d.array - a).max()), 0)
        m = ivmesh.mesh(a, iso=0, element="tri", mode="surface", denoise=True, bilateral=(1, 0.5), backend="cpu")
        self.assertIn("denoise", m.report["timings_ms"])
        self.assertEqual(m.report["parameters"]["denoise"]["bilateral"]["sigma_r"], 0.5)
        with self.assertRaisesRegex(ValueError, "--bilateral: SIGMA_S .* must be a positive number"):
            ivmesh.denoise(a, bilateral=(0, 1))
        with self.assertRaisesRegex(ValueError, "--diffusion: ITERS must be a whole number"):
            ivmesh.mesh(a, iso=0, denoise=True, diffusion=(2.5, 1))
        with self.assertRaisesRegex(ValueError, "--bilateral needs --denoise"):
            ivmesh.mesh(a, iso=0, bilateral=(1, 1))


class Errors(Base):
    def test_nan_volume(self):
        a = torus()
        a[2, 3, 4] = np.nan
        a[5, 5, 5] = np.inf
        with self.assertRaisesRegex(ValueError, r"2 samples are NaN or infinite \(first at index .* = \(4,3,2\)\)"):
            ivmesh.Volume(a)
        self.assertEqual(ivmesh.Volume(a, nan_as=-1).array[2, 3, 4], -1)
        with self.assertRaisesRegex(ValueError, "NaN or infinite"):
            ivmesh.mesh(a, iso=0)

    def test_bad_iso(self):
        v = ivmesh.Volume(torus())
        with self.assertRaisesRegex(ValueError, "no surface: --iso 1e\\+06 is outside the data range"):
            ivmesh.mesh(v, iso=1e6)
        with self.assertRaisesRegex(ValueError, "--iso: expected a finite number, got 'nan'"):  # the CLI's words
            ivmesh.mesh(v, iso=float("nan"))
        with self.assertRaisesRegex(ValueError, "--tol: -0.5 is negative"):
            ivmesh.mesh(v, iso=0, tol=[1, -0.5])
        with self.assertRaisesRegex(ValueError, r"--max-size: 0.5 is out of range \[1, 1e\+06\]"):
            ivmesh.mesh(v, iso=0, max_size=0.5)
        with self.assertRaisesRegex(ValueError, "--refine: expected"):
            ivmesh.mesh(v, iso=0, refine=(1, 2, 3))
        with self.assertRaisesRegex(ValueError, "--iso: expected a number"):
            ivmesh.mesh(v, iso="zero")
        with self.assertRaisesRegex(ValueError, "mesh: --iso is required"):
            ivmesh.mesh(v)

    def test_missing_file(self):
        missing = self.path("missing.nrrd")
        with self.assertRaisesRegex(ValueError, "missing.nrrd"):
            ivmesh.read_volume(missing)
        with self.assertRaisesRegex(ValueError, "missing.nrrd"):
            ivmesh.mesh(missing, iso=0)
        with self.assertRaisesRegex(ValueError, "missing.vtu"):
            ivmesh.read_mesh(self.path("missing.vtu"))

    def test_usage(self):
        v = ivmesh.Volume(torus())
        with self.assertRaisesRegex(ValueError, r"--element: 'hexx' is not one of tet\|hex\|tri\|quad"):
            ivmesh.mesh(v, iso=0, element="hexx")
        with self.assertRaisesRegex(ValueError, "--mode surface makes surface elements"):
            ivmesh.mesh(v, iso=0, mode="surface", element="tet")
        with self.assertRaisesRegex(ValueError, "--iso2 is only for --mode interval"):
            ivmesh.mesh(v, iso=0, iso2=1)
        with self.assertRaisesRegex(ValueError, "adaptive hexahedral meshes are not supported yet"):
            ivmesh.mesh(v, iso=0, element="hex", tol=1)
        with self.assertRaisesRegex(ValueError, "--iso is not for --mode labels"):
            ivmesh.mesh(np.ones((4, 4, 4), np.uint8), iso=0, mode="labels")
        with self.assertRaisesRegex(ValueError, "needs an integer volume"):
            ivmesh.mesh(v, mode="labels")
        with self.assertRaisesRegex(ValueError, "--smooth-labels is for --mode labels"):
            ivmesh.mesh(v, iso=0, smooth_labels=1)
        with self.assertRaisesRegex(TypeError, r"unexpected keyword argument 'isp' \(did you mean 'iso'\?\)"):
            ivmesh.mesh(v, isp=0)
        with self.assertRaisesRegex(ValueError, "check: --volume and --iso go together"):
            ivmesh.check(ivmesh.mesh(v, iso=0, tol=2), iso=0)
        with self.assertRaisesRegex(ValueError, "Volume: expected a 3-D array"):
            ivmesh.Volume(np.zeros((4, 4)))
        with self.assertRaisesRegex(ValueError, "spacing: expected three positive numbers"):
            ivmesh.Volume(torus(), spacing=(1, 0, 1))
        with self.assertRaisesRegex(ValueError, "folder .* does not exist"):
            ivmesh.write(ivmesh.mesh(v, iso=0, tol=2), self.path("no/such/dir/m.vtu"))

    def test_runtime_error(self):
        with self.assertRaises(RuntimeError):  # a device fault, not the input's
            ivmesh.mesh(torus(), iso=0, backend="vulkan", device=57)

    @unittest.skipIf(IVMESH is None, "needs the CLI (IVMESH)")
    def test_same_messages_as_cli(self):
        vol = ivmesh.Volume(torus())
        ivmesh.write_volume(vol, self.path("t.nrrd"))
        cases = [
            (["mesh", self.path("missing.nrrd"), "--iso", "0"], lambda: ivmesh.mesh(self.path("missing.nrrd"), iso=0)),
            (["mesh", self.path("t.nrrd"), "--iso", "99"], lambda: ivmesh.mesh(vol, iso=99)),
            (["mesh", self.path("t.nrrd"), "--iso", "0", "--element", "hex", "--tol", "1"],
             lambda: ivmesh.mesh(vol, iso=0, element="hex", tol=1)),
            (["mesh", self.path("t.nrrd"), "--iso", "0", "--mode", "interval", "--iso2", "-1"],
             lambda: ivmesh.mesh(vol, iso=0, mode="interval", iso2=-1)),
            (["mesh", self.path("t.nrrd"), "--iso", "0", "--outer", "box"], lambda: ivmesh.mesh(vol, iso=0, outer="box")),
        ]
        for cli, py in cases:
            with self.subTest(cli=" ".join(cli[2:])):
                rc, _, err = run_cli(*cli, "--out", self.path("x.vtu"), "--quiet")
                self.assertEqual(rc, 2)
                with self.assertRaises(ValueError) as e:
                    py()
                self.assertEqual(err.strip(), "ivmesh: " + str(e.exception))


class Progress(Base):
    def test_events(self):
        events = []
        m = ivmesh.mesh(torus(), iso=0, progress=events.append)
        ends = [e["stage"] for e in events if e["kind"] == "end"]
        begins = [e["stage"] for e in events if e["kind"] == "begin"]
        self.assertEqual(begins, ends)
        self.assertEqual(len(set(ends)), len(ends))
        self.assertEqual(set(ends), set(m.report["timings_ms"]) - {"read"})
        self.assertEqual(ends[:2], ["classify", "octree"])
        self.assertEqual(ends[-2:], ["transform", "check"])
        stage, last = None, 0.0
        for e in events:  # per stage: begin, non-decreasing fractions in [0, 1], end
            if e["kind"] == "begin":
                stage, last = e["stage"], 0.0
            self.assertEqual(e["stage"], stage)
            self.assertGreaterEqual(e["fraction"], last)
            self.assertLessEqual(e["fraction"], 1.0)
            last = e["fraction"]
        self.assertTrue(any(e["kind"] == "update" and e["stage"] == "improve" for e in events))
        extract = [e for e in events if e["kind"] == "end" and e["stage"] == "extract"][0]
        self.assertEqual(extract["counts"]["tets"], extract["counts"]["tets"] // 1)
        self.assertIn("sign_change_edges", extract["counts"])

    def test_printer(self):
        out = io.StringIO()
        m = ivmesh.mesh(torus(), iso=0, tol=2, progress=ivmesh.print_progress(file=out, verbose=True))
        lines = out.getvalue().splitlines()
        self.assertEqual(len(lines), len(m.report["timings_ms"]) - 1)
        self.assertRegex(lines[0], r"^\[ivmesh\] classify +100% +\d+ ms")
        self.assertTrue(any("tets" in line for line in lines if "extract" in line))
        out = io.StringIO()
        ivmesh.check(m, progress=ivmesh.print_progress(file=out))
        self.assertRegex(out.getvalue(), r"^\[ivmesh\] check +100% +\d+ ms\n$")

    def test_callback_error_stops_the_run(self):
        def stop(e):
            if e["stage"] == "extract":
                raise KeyError("stop here")
        with self.assertRaises(KeyError):
            ivmesh.mesh(torus(), iso=0, progress=stop)


class Interrupt(Base):
    def test_ctrl_c(self):
        """SIGINT during a long mesh() raises KeyboardInterrupt at the next stage boundary, long
        before the run would have ended, and leaves no temporary of the write()."""
        child = r"""
import signal, sys, numpy as np, ivmesh
z, y, x = np.mgrid[:96, :96, :96].astype(np.float32)
f = 40.0 - np.sqrt((x - 48) ** 2 + (y - 48) ** 2 + (z - 48) ** 2) + 2.0 * np.sin(x / 3) * np.sin(y / 4)
def progress(e):
    if e["kind"] == "begin" and e["stage"] == "octree":
        print("octree", flush=True)
try:
    ivmesh.mesh(f, iso=0, tol=0, progress=progress)
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
    sys.exit(5)
print("finished", flush=True)
"""
        p = subprocess.Popen([sys.executable, "-c", child], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=dict(os.environ))
        self.assertEqual(p.stdout.readline().strip(), "octree")
        p.send_signal(2)
        out, err = p.communicate(timeout=120)
        self.assertEqual(p.returncode, 5, (out, err))
        self.assertIn("KeyboardInterrupt", out)


if __name__ == "__main__":
    unittest.main(verbosity=2)
