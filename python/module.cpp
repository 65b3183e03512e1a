// ivmesh._ivmesh: the pybind11 module over the library (DESIGN §1 python/). The Python package
// (python/ivmesh/__init__.py) wraps it: docstrings, argument coercion, to_meshio, progress printing.
//
// - Volume: the library's Volume (x fastest) and the name it came from. From numpy, an array
//   indexed [z, y, x] (C order, as numpy users hold volumes, e.g. SimpleITK's GetArrayFromImage)
//   is copied as it lies in memory: its last axis is ivmesh's x (dims[0]), its first is z. spacing,
//   origin and the direction columns are in ivmesh's (x, y, z) order, as ITK/SimpleITK give them.
// - Mesh: the library's Mesh and, for a mesh made by mesh(), the pipeline's report. Its arrays are
//   read-only numpy views of the Mesh's own vectors (no copy; each keeps the Mesh alive), except
//   points, which the library stores as three arrays x, y, z (also views) and are interleaved into
//   one (N, 3) copy.
// - mesh(): the CLI's `ivmesh mesh` options as keywords (--no-X as X=False), turned into the CLI's
//   argv and parsed by its own option code (tools/mesh_options.cpp, compiled in), then mesh_volume_tolerances and finish_mesh
//   (src/pipeline), the functions `ivmesh mesh` calls. The GIL is released while the library works.
// - Errors: an ivmesh::Error of kind usage or input becomes ValueError, any other RuntimeError, with
//   the message the CLI prints after "ivmesh: " (so options are named as the CLI spells them:
//   --max-size is max_size=).
// - Progress: the pipeline's ProgressFn calls back into Python (GIL held) with a dict per event,
//   and checks for signals there, so Ctrl-C stops a long mesh() at the next stage boundary or
//   improvement pass with KeyboardInterrupt.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "backend_options.hpp"
#include "check/checker.hpp"
#include "core/error.hpp"
#include "core/mesh.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"
#include "denoise_options.hpp"
#include "core/volume.hpp"
#include "extract/mesher.hpp"
#include "io/mesh_reader.hpp"
#include "io/mesh_writer.hpp"
#include "io/output_path.hpp"
#include "io/volume_detail.hpp"
#include "io/volume_reader.hpp"
#include "io/volume_writer.hpp"
#include "mesh_options.hpp"
#include "pictures/slice_scene.hpp"
#include "pipeline/mesh_pipeline.hpp"
#include "preprocess/denoise.hpp"
#include "preprocess/spectrum.hpp"

namespace py = pybind11;
using namespace ivmesh;

namespace {

struct PyVolume {
  Volume volume;
  std::string source;  // the file read, or "<array>": the report's input.file
  double read_ms = 0;
};

struct PyMesh {
  Mesh mesh;
  nlohmann::json report;  // null unless made by mesh()
};

py::object json_to_py(const nlohmann::json& j) {
  if (j.is_null()) return py::none();
  return py::module_::import("json").attr("loads")(j.dump());
}

std::array<double, 3> triple(const py::object& o, const std::string& what) {
  std::vector<double> v;
  try {
    v = o.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
    throw usage_error(what + ": expected three numbers (x, y, z)");
  }
  if (v.size() != 3) throw usage_error(what + ": expected three numbers (x, y, z), got " + std::to_string(v.size()));
  for (double x : v)
    if (!std::isfinite(x)) throw usage_error(what + ": expected three finite numbers");
  return {v[0], v[1], v[2]};
}

// ---- Volume ---------------------------------------------------------------------------------

std::shared_ptr<PyVolume> volume_from_array(py::array array, const py::object& spacing, const py::object& origin,
                                            const py::object& direction, std::optional<float> nan_as) {
  if (array.ndim() != 3)
    throw usage_error("Volume: expected a 3-D array indexed [z, y, x], got " + std::to_string(array.ndim()) + "-D");
  const std::string dtype = py::str(array.dtype());
  const char kind = array.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw usage_error("Volume: expected a real-valued array, got dtype " + dtype);
  auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!f) throw usage_error("Volume: cannot convert dtype " + dtype + " to float32");
  auto v = std::make_shared<PyVolume>();
  v->source = "<array>";
  Volume& vol = v->volume;
  for (int a = 0; a < 3; ++a) {
    vol.dims[a] = int64_t(f.shape(2 - a));
    if (vol.dims[a] < 1) throw input_error("Volume: every axis needs at least one sample");
  }
  vol.data.assign(f.data(), f.data() + f.size());
  vol.sample_type = dtype == "bool" ? "uint8" : dtype;
  vol.spacing = triple(spacing, "spacing");
  for (double s : vol.spacing)
    if (!(s > 0)) throw usage_error("spacing: expected three positive numbers (x, y, z)");
  vol.origin = triple(origin, "origin");
  if (!direction.is_none()) {
    auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(direction);
    if (!d || d.ndim() != 2 || d.shape(0) != 3 || d.shape(1) != 3)
      throw usage_error("direction: expected a 3x3 matrix whose column c is grid axis c's unit vector");
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        vol.direction[r][c] = d.at(r, c);
        if (!std::isfinite(vol.direction[r][c])) throw usage_error("direction: expected finite numbers");
      }
    vol.index_matrix();  // throws an input Error when singular
  }
  VolumeReadOptions ro;
  ro.nan_as = nan_as;
  VolumeFileInfo info;
  detail::apply_nonfinite_policy(vol, ro, "Volume", info);
  return v;
}

py::array volume_array(const py::object& self) {
  const Volume& vol = self.cast<PyVolume&>().volume;
  py::array_t<float> a({size_t(vol.dims[2]), size_t(vol.dims[1]), size_t(vol.dims[0])},
                       {size_t(vol.dims[0] * vol.dims[1]) * sizeof(float), size_t(vol.dims[0]) * sizeof(float),
                        sizeof(float)},
                       vol.data.data(), self);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// ---- Mesh: read-only views ------------------------------------------------------------------

template <class T>
py::array view(const py::object& owner, const std::vector<T>& v, size_t per) {
  const size_t n = v.size() / per;
  py::array_t<T> a;
  if (per == 1)
    a = py::array_t<T>({n}, {sizeof(T)}, v.data(), owner);
  else
    a = py::array_t<T>({n, per}, {per * sizeof(T), sizeof(T)}, v.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

template <class T>
std::vector<T> rows_from(const py::object& o, size_t per, const std::string& what) {
  if (o.is_none()) return {};
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(o);
  if (!a) throw usage_error("Mesh: " + what + ": expected an array of numbers");
  if (per > 1 && !(a.ndim() == 2 && size_t(a.shape(1)) == per) && !(a.size() == 0))
    throw usage_error("Mesh: " + what + ": expected shape (n, " + std::to_string(per) + ")");
  if (per == 1 && a.ndim() != 1) throw usage_error("Mesh: " + what + ": expected a 1-D array");
  return std::vector<T>(a.data(), a.data() + a.size());
}

std::shared_ptr<PyMesh> mesh_from_arrays(const py::object& points, const py::object& tets, const py::object& hexes,
                                         const py::object& triangles, const py::object& quads,
                                         const py::object& tet_region, const py::object& hex_region,
                                         const py::object& triangle_tag, const py::object& quad_tag) {
  auto m = std::make_shared<PyMesh>();
  Mesh& mesh = m->mesh;
  const std::vector<double> p = rows_from<double>(points, 3, "points");
  for (size_t i = 0; i < p.size(); i += 3) mesh.add_vertex(p[i], p[i + 1], p[i + 2]);
  mesh.tets = rows_from<uint32_t>(tets, 4, "tets");
  mesh.hexes = rows_from<uint32_t>(hexes, 8, "hexes");
  mesh.tris = rows_from<uint32_t>(triangles, 3, "triangles");
  mesh.quads = rows_from<uint32_t>(quads, 4, "quads");
  auto per_element = [](const py::object& o, size_t n, const std::string& what) {
    std::vector<int32_t> v = rows_from<int32_t>(o, 1, what);
    if (o.is_none()) v.assign(n, 0);
    if (v.size() != n)
      throw usage_error("Mesh: " + what + ": expected " + std::to_string(n) + " values, got " + std::to_string(v.size()));
    return v;
  };
  mesh.tet_region = per_element(tet_region, mesh.num_tets(), "tet_region");
  mesh.hex_region = per_element(hex_region, mesh.num_hexes(), "hex_region");
  mesh.tri_tag = per_element(triangle_tag, mesh.num_tris(), "triangle_tag");
  mesh.quad_tag = per_element(quad_tag, mesh.num_quads(), "quad_tag");
  const size_t nv = mesh.num_vertices();
  for (const auto* conn : {&mesh.tets, &mesh.hexes, &mesh.tris, &mesh.quads})
    for (uint32_t i : *conn)
      if (i >= nv)
        throw input_error("Mesh: an element refers to vertex " + std::to_string(i) + ", but there are only " +
                          std::to_string(nv) + " vertices");
  return m;
}

// ---- Progress -------------------------------------------------------------------------------

// The pipeline's sink: the Python callable (or none) with the GIL held, and a signal check, so
// KeyboardInterrupt ends the run (the exception unwinds the pipeline; AtomicFile removes any
// temporary). The callable is held as a borrowed pointer: the caller's argument keeps it alive for
// the call, and the sink is copied and dropped where the GIL is released, so it must not touch
// reference counts.
ProgressFn python_progress(const py::object& callback) {
  PyObject* const cb = callback.is_none() ? nullptr : callback.ptr();
  return [cb](const ProgressEvent& e) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!cb) return;
    py::dict d;
    d["stage"] = e.stage;
    d["kind"] = e.kind == ProgressEvent::Kind::begin ? "begin" : e.kind == ProgressEvent::Kind::update ? "update" : "end";
    d["fraction"] = e.fraction;
    if (e.kind == ProgressEvent::Kind::end) {
      d["ms"] = e.ms;
      py::dict counts;
      for (const auto& [k, v] : e.counts) {
        if (v == std::floor(v) && std::fabs(v) < 9e15)
          counts[py::str(k)] = py::int_(int64_t(v));
        else
          counts[py::str(k)] = py::float_(v);
      }
      d["counts"] = counts;
    }
    const py::handle callable(cb);
    callable(d);
  };
}

// ---- mesh() ---------------------------------------------------------------------------------

std::string choice(const py::object& o, const std::string& option, const std::string& fallback,
                   const std::vector<std::string>& allowed) {
  if (o.is_none()) return fallback;
  if (!py::isinstance<py::str>(o)) throw usage_error("--" + option + ": expected a string");
  const std::string v = o.cast<std::string>();
  for (const auto& a : allowed)
    if (v == a) return v;
  std::string list;
  for (size_t i = 0; i < allowed.size(); ++i) list += (i ? "|" : "") + allowed[i];
  throw usage_error("--" + option + ": '" + v + "' is not one of " + list);
}

double number(const py::object& o, const std::string& option) {
  if (py::isinstance<py::bool_>(o) || !(py::isinstance<py::float_>(o) || py::isinstance<py::int_>(o) ||
                                        py::hasattr(o, "__float__")))
    throw usage_error("--" + option + ": expected a number");
  return o.cast<double>();
}

// ---- Keywords as the CLI's argv ----------------------------------------------------------------
// mesh() and denoise() hand their keywords to the CLI's own option parsers (tools/mesh_options,
// denoise_options, backend_options) as the tokens `ivmesh mesh` would get, so the two front ends
// share every rule and message. Python types are checked here; numbers go in their shortest
// round-trip form (std::to_chars), so the parsers read back the very doubles given.
class Argv {
 public:
  void flag(const std::string& name, bool on) {
    if (on) tokens_.push_back("--" + name);
  }
  void text(const std::string& name, const py::object& o) {  // a string option
    if (o.is_none()) return;
    if (!py::isinstance<py::str>(o)) throw usage_error("--" + name + ": expected a string");
    put(name, o.cast<std::string>());
  }
  void num(const std::string& name, const py::object& o) {
    if (!o.is_none()) put(name, number_text(o, name));
  }
  // A number or a sequence of them, as "a,b,c".
  void list(const std::string& name, const py::object& o) {
    if (o.is_none()) return;
    if (py::isinstance<py::str>(o) || !py::isinstance<py::sequence>(o)) return num(name, o);
    std::string v;
    for (const py::handle h : o) v += (v.empty() ? "" : ",") + number_text(py::reinterpret_borrow<py::object>(h), name);
    put(name, v);
  }
  // A pair (a, b) as "a,b".
  void pair(const std::string& name, const py::object& o) {
    if (o.is_none()) return;
    if (!py::isinstance<py::sequence>(o) || py::isinstance<py::str>(o) || py::len(o) != 2)
      throw usage_error("--" + name + ": expected a pair of numbers");
    put(name, number_text(o[py::int_(0)], name) + "," + number_text(o[py::int_(1)], name));
  }
  void put(const std::string& name, const std::string& value) {
    tokens_.push_back("--" + name);
    tokens_.push_back(value);
  }
  cli::Args args(const std::string& command, std::vector<cli::OptionSpec> spec) const {
    return cli::Args(command, tokens_, std::move(spec), 0, 0, command);
  }

  static std::string number_text(const py::object& o, const std::string& name) {
    const double v = number(o, name);
    char b[40];
    const auto r = std::to_chars(b, b + sizeof b, v);
    return std::string(b, r.ptr);
  }

 private:
  std::vector<std::string> tokens_;
};

// refine=: one box (x0, y0, z0, x1, y1, z1[, size]) or a list of them, as --refine X0,..,Z1[:S].
void refine_boxes(Argv& a, const py::object& refine) {
  if (refine.is_none()) return;
  auto box = [&](const py::object& o) {
    std::vector<double> v;
    try {
      v = o.cast<std::vector<double>>();
    } catch (const py::cast_error&) {
      v.clear();
    }
    if (v.size() != 6 && v.size() != 7)
      throw usage_error("--refine: expected (x0, y0, z0, x1, y1, z1) or (x0, y0, z0, x1, y1, z1, size)");
    std::string t;
    for (size_t i = 0; i < 6; ++i) t += (i ? "," : "") + Argv::number_text(py::float_(v[i]), "refine");
    if (v.size() == 7) t += ":" + Argv::number_text(py::float_(v[6]), "refine");
    a.put("refine", t);
  };
  bool one = false;
  try {
    one = py::len(refine) > 0 && !py::isinstance<py::sequence>(refine[py::int_(0)]);
  } catch (const py::error_already_set&) {
    throw usage_error("--refine: expected (x0, y0, z0, x1, y1, z1[, size]) or a list of them");
  }
  if (one) return box(refine);
  for (const py::handle h : refine) box(py::reinterpret_borrow<py::object>(h));
}

std::vector<cli::OptionSpec> mesh_specs() {
  std::vector<cli::OptionSpec> spec = cli::mesh_option_specs();
  for (auto v : {cli::backend_option_specs("auto"), cli::denoise_option_specs()}) spec.insert(spec.end(), v.begin(), v.end());
  spec.push_back({"denoise", false, ""});
  return spec;
}

py::object mesh(const std::shared_ptr<PyVolume>& vol, const py::object& iso, const py::object& mode_o,
                const py::object& iso2, bool below, const py::object& element_o, const py::object& outer_o,
                const py::object& radius, bool topology, const py::object& max_splits, const py::object& tol,
                const py::object& error, const py::object& max_size, const py::object& min_size,
                const py::object& refine, const py::object& size_field, bool improve,
                const py::object& improve_effort, const py::object& backend, const py::object& device, bool check,
                const py::object& progress, bool denoise_first, const py::object& bilateral, const py::object& diffusion,
                const py::object& labels, const py::object& min_voxels, const py::object& smooth_labels) {
  Volume volume_denoised;
  const Volume* source = &vol->volume;
  Argv a;
  a.text("mode", mode_o);
  if (py::isinstance<py::str>(iso) && iso.cast<std::string>() == "auto")
    a.put("iso", "auto");
  else
    a.num("iso", iso);
  a.num("iso2", iso2);
  a.flag("below", below);
  a.text("element", element_o);
  a.text("outer", outer_o);
  a.num("radius", radius);
  a.flag("no-topology", !topology);
  a.num("max-splits", max_splits);
  a.list("tol", tol);
  a.text("error", error);
  a.num("max-size", max_size);
  a.num("min-size", min_size);
  refine_boxes(a, refine);
  a.flag("no-improve", !improve);
  a.text("improve-effort", improve_effort);
  a.text("backend", backend);
  a.num("device", device);
  a.flag("denoise", denoise_first);
  a.pair("bilateral", bilateral);
  a.pair("diffusion", diffusion);
  a.list("labels", labels);
  a.num("min-voxels", min_voxels);
  a.num("smooth-labels", smooth_labels);
  const cli::Args args = a.args("mesh", mesh_specs());
  MeshParams p = cli::mesh_params_from(args, "mesh");
  p.backend = cli::backend_from(args, Backend::automatic);
  p.device = cli::device_from(args);
  const std::optional<DenoiseParams> denoising = cli::denoise_from(args, p);
  if (!size_field.is_none()) p.size_field = cli::checked_size_field(size_field.cast<PyVolume&>().volume);
  const bool iso_auto = args.get("iso") == "auto";
  std::vector<double> tols;
  for (const std::string& t : cli::tol_list_from(args)) tols.push_back(cli::parse_double(t, "--tol"));
  const DenoiseParams dp = denoising.value_or(DenoiseParams{});
  DenoiseReport denoised;
  for (double t : tols) {
    p.selection.tol = t;
    validate_params(p);
  }

  const ProgressFn sink = python_progress(progress);
  std::vector<MeshResult> results;
  std::vector<nlohmann::json> reports;
  {
    py::gil_scoped_release nogil;
    if (denoise_first) {  // as `mesh --denoise`: the denoised volume is meshed and checked
      Progress pr(&sink);
      pr.begin("denoise");
      volume_denoised = denoise_for_mesh(vol->volume, dp, p, &denoised);
      source = &volume_denoised;
      pr.end(denoised.total_ms);
    }
    const Volume& volume = *source;
    if (iso_auto) {  // as `mesh --iso auto`: the contour spectrum's strongest suggestion
      Progress pr(&sink);
      pr.begin("spectrum");
      const auto t0 = std::chrono::steady_clock::now();
      const Spectrum s = auto_isovalue_spectrum(volume);
      pr.end(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      p.region.iso1 = s.suggested[0];
    }
    results = mesh_volume_tolerances(volume, p, tols, sink);
    if (denoise_first) results[0].timings_ms["denoise"] = denoised.total_ms;
    for (size_t i = 0; i < results.size(); ++i) {
      p.selection.tol = tols[i];
      FinishOptions fo;
      fo.check = check;
      fo.input = vol->source;
      fo.read_ms = i == 0 ? vol->read_ms : 0;
      fo.progress = sink;
      if (denoise_first) fo.denoise = denoise_json(denoised);
      reports.push_back(finish_mesh(volume, p, results[i], fo));
    }
  }
  py::list out;
  for (size_t i = 0; i < results.size(); ++i) {
    auto m = std::make_shared<PyMesh>();
    m->mesh = std::move(results[i].mesh);
    m->report = std::move(reports[i]);
    out.append(py::cast(m));
  }
  if (py::isinstance<py::str>(tol) || !py::isinstance<py::sequence>(tol)) return out[0];
  return out;
}

}  // namespace

PYBIND11_MODULE(_ivmesh, m) {
  m.doc() = "ivmesh's C++ core; use the ivmesh package, which wraps it.";
  m.attr("__version__") = version();

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      const bool value = e.kind() == ErrorKind::usage || e.kind() == ErrorKind::input;
      PyErr_SetString(value ? PyExc_ValueError : PyExc_RuntimeError, e.what());
    }
  });

  py::class_<PyVolume, std::shared_ptr<PyVolume>>(m, "Volume")
      .def(py::init(&volume_from_array), py::arg("array"), py::arg("spacing") = py::make_tuple(1, 1, 1),
           py::arg("origin") = py::make_tuple(0, 0, 0), py::arg("direction") = py::none(),
           py::arg("nan_as") = py::none())
      .def_property_readonly("array", &volume_array)
      .def_property_readonly("dims", [](const PyVolume& v) { return v.volume.dims; })
      .def_property_readonly("shape", [](const PyVolume& v) {
        return py::make_tuple(v.volume.dims[2], v.volume.dims[1], v.volume.dims[0]);
      })
      .def_property_readonly("spacing", [](const PyVolume& v) { return v.volume.spacing; })
      .def_property_readonly("origin", [](const PyVolume& v) { return v.volume.origin; })
      .def_property_readonly("direction",
                             [](const PyVolume& v) {
                               py::array_t<double> d({3, 3});
                               for (int r = 0; r < 3; ++r)
                                 for (int c = 0; c < 3; ++c) d.mutable_at(r, c) = v.volume.direction[r][c];
                               return d;
                             })
      .def_property_readonly("sample_type", [](const PyVolume& v) { return v.volume.sample_type; })
      .def_property_readonly("source", [](const PyVolume& v) { return v.source; })
      .def("__repr__", [](const PyVolume& v) {
        const Volume& x = v.volume;
        return "<ivmesh.Volume " + std::to_string(x.dims[0]) + " x " + std::to_string(x.dims[1]) + " x " +
               std::to_string(x.dims[2]) + " (x, y, z), " + x.sample_type + ", from " + v.source + ">";
      });

  m.def(
      "read_volume",
      [](const std::string& path, bool raw, const py::object& dims, const py::object& type, const std::string& endian,
         const py::object& spacing, uint64_t header_bytes, std::optional<float> nan_as, uint64_t max_memory) {
        VolumeReadOptions o;
        o.force_raw = raw;
        if (!dims.is_none()) {
          const auto d = triple(dims, "--dims");
          for (int a = 0; a < 3; ++a) {
            if (d[a] < 1 || d[a] > 1e12 || d[a] != std::floor(d[a]))
              throw usage_error("--dims: expected three positive whole numbers");
            o.raw_dims[a] = int64_t(d[a]);
          }
        }
        if (!type.is_none())
          o.raw_type = choice(type, "type", "", {"uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64"});
        o.raw_endian = choice(py::str(endian), "endian", "little", {"little", "big"});
        if (!spacing.is_none()) {
          o.raw_spacing = triple(spacing, "--spacing");
          for (double s : o.raw_spacing)
            if (!(s > 0)) throw usage_error("--spacing: expected three positive numbers");
        }
        o.raw_header_bytes = header_bytes;
        o.nan_as = nan_as;
        o.max_memory_bytes = max_memory;
        if (o.force_raw && (o.raw_dims[0] == 0 || o.raw_type.empty()))
          throw usage_error("--raw needs --dims X,Y,Z and --type T");
        auto v = std::make_shared<PyVolume>();
        v->source = path;
        py::gil_scoped_release nogil;
        const auto t0 = std::chrono::steady_clock::now();
        v->volume = read_volume(path, o);
        v->read_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        return v;
      },
      py::arg("path"), py::kw_only(), py::arg("raw") = false, py::arg("dims") = py::none(),
      py::arg("type") = py::none(), py::arg("endian") = "little", py::arg("spacing") = py::none(),
      py::arg("header_bytes") = 0, py::arg("nan_as") = py::none(), py::arg("max_memory") = 0);

  m.def(
      "write_volume",
      [](const PyVolume& v, const std::string& path, bool gzip) {
        check_output_path("write_volume", "", path);
        py::gil_scoped_release nogil;
        write_nrrd(path, v.volume, gzip);
      },
      py::arg("volume"), py::arg("path"), py::kw_only(), py::arg("gzip") = true);

  py::class_<PyMesh, std::shared_ptr<PyMesh>>(m, "Mesh")
      .def(py::init(&mesh_from_arrays), py::arg("points"), py::kw_only(), py::arg("tets") = py::none(),
           py::arg("hexes") = py::none(), py::arg("triangles") = py::none(), py::arg("quads") = py::none(),
           py::arg("tet_region") = py::none(), py::arg("hex_region") = py::none(),
           py::arg("triangle_tag") = py::none(), py::arg("quad_tag") = py::none())
      .def_property_readonly("points",
                             [](const PyMesh& m) {
                               const Mesh& x = m.mesh;
                               py::array_t<double> a({x.num_vertices(), size_t(3)});
                               double* d = a.mutable_data();
                               for (size_t i = 0; i < x.num_vertices(); ++i)
                                 d[3 * i] = x.x[i], d[3 * i + 1] = x.y[i], d[3 * i + 2] = x.z[i];
                               return a;
                             })
      .def_property_readonly("x", [](const py::object& s) { return view(s, s.cast<PyMesh&>().mesh.x, 1); })
      .def_property_readonly("y", [](const py::object& s) { return view(s, s.cast<PyMesh&>().mesh.y, 1); })
      .def_property_readonly("z", [](const py::object& s) { return view(s, s.cast<PyMesh&>().mesh.z, 1); })
      .def_property_readonly("tets", [](const py::object& s) { return view(s, s.cast<PyMesh&>().mesh.tets, 4); })
      .def_property_readonly("hexes", [](const py::object& s) { return view(s, s.cast<PyMesh&>().mesh.hexes, 8); })
      .def_property_readonly("triangles", [](const py::object& s) { return view(s, s.cast<PyMesh&>().mesh.tris, 3); })
      .def_property_readonly("quads", [](const py::object& s) { return view(s, s.cast<PyMesh&>().mesh.quads, 4); })
      .def_property_readonly("tet_region",
                             [](const py::object& s) { return view(s, s.cast<PyMesh&>().mesh.tet_region, 1); })
      .def_property_readonly("hex_region",
                             [](const py::object& s) { return view(s, s.cast<PyMesh&>().mesh.hex_region, 1); })
      .def_property_readonly("triangle_tag",
                             [](const py::object& s) { return view(s, s.cast<PyMesh&>().mesh.tri_tag, 1); })
      .def_property_readonly("quad_tag", [](const py::object& s) { return view(s, s.cast<PyMesh&>().mesh.quad_tag, 1); })
      .def_property_readonly("triangle_labels",
                             [](const py::object& s) { return view(s, s.cast<PyMesh&>().mesh.tri_labels, 2); })
      .def_property_readonly("report", [](const PyMesh& m) { return json_to_py(m.report); })
      .def_property_readonly("counts", [](const PyMesh& m) {
        const Mesh& x = m.mesh;
        py::dict d;
        d["vertices"] = x.num_vertices(), d["tets"] = x.num_tets(), d["hexes"] = x.num_hexes();
        d["triangles"] = x.num_tris(), d["quads"] = x.num_quads();
        return d;
      });

  m.def("_mesh", &mesh, py::arg("volume"), py::arg("iso"), py::arg("mode"), py::arg("iso2"), py::arg("below"),
        py::arg("element"), py::arg("outer"), py::arg("radius"), py::arg("topology"), py::arg("max_splits"),
        py::arg("tol"), py::arg("error"), py::arg("max_size"), py::arg("min_size"), py::arg("refine"),
        py::arg("size_field"), py::arg("improve"), py::arg("improve_effort"), py::arg("backend"),
        py::arg("device"), py::arg("check"), py::arg("progress"), py::arg("denoise"), py::arg("bilateral"),
        py::arg("diffusion"), py::arg("labels"), py::arg("min_voxels"), py::arg("smooth_labels"));
  m.def(
      "_denoise",
      [](const std::shared_ptr<PyVolume>& vol, const py::object& bilateral, const py::object& diffusion,
         const py::object& backend, const py::object& device) {
        Argv a;
        a.pair("bilateral", bilateral);
        a.pair("diffusion", diffusion);
        a.text("backend", backend);
        a.num("device", device);
        std::vector<cli::OptionSpec> spec = cli::denoise_option_specs();
        for (auto& o : cli::backend_option_specs("auto")) spec.push_back(o);
        const cli::Args args = a.args("denoise", spec);
        const DenoiseParams dp = cli::denoise_params_from(args);
        BackendChoice bc;
        bc.requested = cli::backend_from(args, Backend::automatic);
        bc.device = cli::device_from(args);
        auto out = std::make_shared<PyVolume>();
        DenoiseReport rep;
        {
          py::gil_scoped_release nogil;
          out->volume = denoise(vol->volume, dp, bc, &rep);
        }
        out->source = vol->source;
        return py::make_tuple(out, json_to_py(denoise_json(rep)));
      },
      py::arg("volume"), py::arg("bilateral"), py::arg("diffusion"), py::arg("backend"), py::arg("device"));

  m.def(
      "check",
      [](const PyMesh& m, const std::shared_ptr<PyVolume>& volume, const py::object& iso, const py::object& iso2,
         const py::object& progress) {
        // As `ivmesh check`, with its messages.
        if (!iso.is_none() != bool(volume)) throw usage_error("check: --volume and --iso go together");
        if (!iso2.is_none() && iso.is_none()) throw usage_error("check: --iso2 needs --iso and --volume");
        CheckOptions o;
        if (volume) {
          o.volume = &volume->volume;
          o.iso1 = number(iso, "iso");
          if (!iso2.is_none()) o.iso2 = number(iso2, "iso2");
        }
        const ProgressFn sink = python_progress(progress);
        nlohmann::json r;
        {
          py::gil_scoped_release nogil;
          Progress pr(&sink);
          pr.begin("check");
          o.progress = pr.updater();
          const auto t0 = std::chrono::steady_clock::now();
          r = check_mesh(m.mesh, o);
          pr.end(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        }
        r["ivmesh_version"] = version();
        return json_to_py(r);
      },
      py::arg("mesh"), py::arg("volume") = nullptr, py::arg("iso") = py::none(), py::kw_only(),
      py::arg("iso2") = py::none(), py::arg("progress") = py::none());

  m.def(
      "write",
      [](const PyMesh& m, const std::string& path, bool compress, bool base64, bool ply_ascii) {
        if (!is_mesh_write_extension(path))
          throw usage_error("write: " + path + ": unknown mesh extension (use .vtu .msh .mesh .inp .xdmf .off .stl .ply .obj)");
        check_output_path("write", "", path);
        MeshWriteOptions o;
        o.vtu_compress = compress;
        o.vtu_base64 = base64;
        o.ply_ascii = ply_ascii;
        py::gil_scoped_release nogil;
        write_mesh(path, m.mesh, o);
      },
      py::arg("mesh"), py::arg("path"), py::kw_only(), py::arg("compress") = true, py::arg("base64") = false,
      py::arg("ply_ascii") = false);

  m.def(
      "slice",
      [](const PyMesh& m, const std::string& path, const std::shared_ptr<PyVolume>& volume, const py::object& axis_o,
         const py::object& at, const py::object& colour_o) {
        // As `ivmesh slice`, with its messages.
        const int axis = axis_from_name(choice(axis_o, "axis", "z", {"x", "y", "z"}));
        const bool by_quality = choice(colour_o, "color", "region", {"region", "quality"}) == "quality";
        if (!is_slice_picture_extension(path)) throw usage_error("slice: --out " + path + ": the picture must be .png or .svg");
        check_output_path("slice", "", path);
        const Volume* v = volume ? &volume->volume : nullptr;
        const double plane = at.is_none() ? centre_plane(m.mesh, v, axis) : number(at, "at");
        if (!m.mesh.has_volume_elements()) throw input_error("slice: no tets or hexes to cut (a surface mesh)");
        py::gil_scoped_release nogil;
        const SliceScene scene =
            make_slice_scene(m.mesh, v, axis, plane, by_quality ? SliceColour::quality : SliceColour::region);
        write_slice_picture(path, scene);
        return std::make_pair(scene.cut.tets_cut, scene.cut.hexes_cut);
      },
      py::arg("mesh"), py::arg("path"), py::arg("volume") = nullptr, py::kw_only(), py::arg("axis") = py::none(),
      py::arg("at") = py::none(), py::arg("color") = py::none());

  m.def(
      "read_mesh",
      [](const std::string& path) {
        if (!is_mesh_read_extension(path))
          throw usage_error("read_mesh: cannot read '" + path + "' (readable: .vtu, .msh, .mesh)");
        auto r = std::make_shared<PyMesh>();
        py::gil_scoped_release nogil;
        r->mesh = read_mesh(path);
        return r;
      },
      py::arg("path"));
}
