#include "pipeline/mesh_pipeline.hpp"

#include <chrono>
#include <cmath>

#include "check/checker.hpp"
#include "core/error.hpp"
#include "core/memory.hpp"
#include "core/version.hpp"
#include "core/stopwatch.hpp"

namespace ivmesh {

Volume denoise_for_mesh(const Volume& volume, const DenoiseParams& denoising, const MeshParams& params,
                        DenoiseReport* report) {
  BackendChoice choice;
  choice.requested = params.backend;
  choice.device = params.device;
  return denoise(volume, denoising, choice, report);
}

Spectrum auto_isovalue_spectrum(const Volume& volume) {
  Spectrum s = contour_spectrum(volume, SpectrumParams{});
  if (s.suggested.empty())
    throw input_error("mesh: --iso auto: the contour spectrum suggests no isovalue for this volume; give --iso A");
  return s;
}

namespace {

// --max-size, --min-size, --refine, --size-field, where given.
void add_size_options(const MeshParams& p, nlohmann::json& j) {
  if (p.selection.max_size > 0) j["max_size_voxels"] = p.selection.max_size;
  if (p.selection.min_size > 0) j["min_size_voxels"] = p.selection.min_size;
  for (const auto& b : p.refine)
    j["refine"].push_back({{"lo", b.lo}, {"hi", b.hi}, {"size_voxels", b.size}, {"box_unit", "physical"}});
  if (p.size_field) j["size_field"] = "given (voxels)";
}

}  // namespace

nlohmann::json mesh_parameters_json(const MeshParams& p, const std::string& out) {
  if (p.region.mode == MeshMode::labels) {
    nlohmann::json j = {{"mode", "labels"}, {"element", to_string(p.element)}, {"output", out}, {"min_voxels", p.labels.min_voxels}};
    if (!p.labels.keep.empty()) j["labels"] = p.labels.keep;
    if (p.labels.smooth > 0) j["smooth_labels_voxels"] = p.labels.smooth;
    add_size_options(p, j);
    if (p.element == ElementType::tet) j["improve_effort"] = p.improve ? "normal" : "off";
    return j;
  }
  nlohmann::json j = {{"mode", to_string(p.region.mode)}, {"iso", p.region.iso1},
                      {"element", to_string(p.element)}, {"below", p.region.below},
                      {"topology_subdivision", p.topology_subdivision}, {"output", out},
                      {"tol", p.selection.tol}, {"tol_unit", "voxel"}, {"error", to_string(p.selection.error)}};
  if (p.region.mode == MeshMode::interval) j["iso2"] = p.region.iso2;
  if (p.element == ElementType::tet) j["improve_effort"] = !p.improve ? "off" : p.improve_effort == ImproveEffort::high ? "high" : "normal";
  if (p.region.mode == MeshMode::exterior) j["outer"] = p.region.outer == OuterKind::box ? "box" : "sphere";
  add_size_options(p, j);
  return j;
}

nlohmann::json finish_mesh(const Volume& volume, const MeshParams& p, MeshResult& r, const FinishOptions& options) {
  nlohmann::json report;
  report["ivmesh_version"] = version();
  report["timings_ms"]["read"] = options.read_ms;
  for (auto& [k, v] : r.timings_ms) report["timings_ms"][k] = v;
  Progress progress(&options.progress);
  progress.begin("transform");
  auto t0 = std::chrono::steady_clock::now();
  apply_physical_transform(r.mesh, volume);
  report["timings_ms"]["transform"] = ms_since(t0);
  progress.end(report["timings_ms"]["transform"]);
  nlohmann::json check;
  if (options.check) {
    progress.begin("check");
    t0 = std::chrono::steady_clock::now();
    CheckOptions co;
    if (p.region.mode != MeshMode::labels) co.volume = &volume, co.iso1 = p.region.iso1;
    if (p.region.mode == MeshMode::interval) co.iso2 = p.region.iso2;
    co.progress = progress.updater();
    check = check_mesh(r.mesh, co);
    report["timings_ms"]["check"] = ms_since(t0);
    progress.end(report["timings_ms"]["check"], {{"valid", check["valid"].get<bool>() ? 1 : 0},
                                                 {"problems", double(check["problems"].size())}});
  }
  if (!options.output.empty()) {
    progress.begin("write");
    t0 = std::chrono::steady_clock::now();
    write_mesh(options.output, r.mesh, options.write);
    report["timings_ms"]["write"] = ms_since(t0);
    progress.end(report["timings_ms"]["write"]);
  }

  report["input"] = {{"file", options.input}, {"dims", volume.dims}, {"spacing", volume.spacing},
                     {"origin", volume.origin}, {"type", volume.sample_type}};
  report["memory"] = {{"peak_rss_bytes", peak_rss_bytes()}};  // the whole run so far: read, mesh, check, write
  report["parameters"] = mesh_parameters_json(p, options.output);
  report["parameters"]["adaptive"] = r.adaptive;
  if (!options.denoise.is_null()) report["parameters"]["denoise"] = options.denoise;
  report["counts"] = {{"vertices", r.mesh.num_vertices()}, {"tets", r.mesh.num_tets()},
                      {"hexes", r.mesh.num_hexes()}, {"triangles", r.mesh.num_tris()},
                      {"quads", r.mesh.num_quads()}};
  // Counts as integers; the few real-valued figures (e.g. a minimum scaled Jacobian) stay numbers.
  for (auto& [k, v] : r.counters)
    report["counters"][k] = v == std::floor(v) && std::fabs(v) < 9e15 ? nlohmann::json(int64_t(v)) : nlohmann::json(v);
  report["backend"] = {{"requested", backend_name(p.backend)}, {"used", r.backend}, {"device", r.device}};
  if (!r.backend_note.empty()) report["backend"]["note"] = r.backend_note;
  for (auto& [k, v] : r.device_ms) report["backend"]["device_ms"][k] = v;
  if (!r.quality_before.is_null()) report["quality_before"] = r.quality_before;
  if (!r.quality_after.is_null()) report["quality_after"] = r.quality_after;
  if (!check.is_null()) report["check"] = check;
  if (!r.labels.is_null()) report["labels"] = r.labels;
  return report;
}

}  // namespace ivmesh
