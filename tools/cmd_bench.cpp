// ivmesh bench [INPUT | --phantom N] [--iso A] [mesh options] [--backend B] [--device N] [--repeat R]
// [--json]: times each stage of the mesher and reports rates (voxels/s for the per-cell stages,
// tets/s for extraction), as a table and as JSON (DESIGN §5); then times the octree build + error
// + QEF (run_octree, every level: octree_ms) on the chosen backend, with the device's own kernel
// times (timestamp queries) and, when that backend is Vulkan, the CPU path in the same run as the
// reference (speedup_vs_reference = CPU time / Vulkan time). Timing targets live here, never in tests.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <thread>

#include "backend_options.hpp"
#include "cli.hpp"
#include "huge_pages.hpp"
#include "core/error.hpp"
#include "core/memory.hpp"
#include "core/parallel.hpp"
#include "core/stopwatch.hpp"
#include "extract/mesher.hpp"
#include "octree/octree.hpp"
#include "preprocess/denoise.hpp"
#include "preprocess/filters.hpp"
#include "preprocess/spectrum.hpp"
#include "io/volume_reader.hpp"
#include "mesh_options.hpp"
#include "synth/phantom.hpp"
#include "volume_options.hpp"

namespace ivmesh::cli {
namespace {

double sum_ms(const MeshResult& r) {
  double t = 0;
  for (const auto& [k, v] : r.timings_ms) t += v;
  return t;
}

// Each tolerance's mesher time within one --tol list run (the first holds the octree) against a
// run of its own, best of `repeat`: what re-extraction from one octree saves.
nlohmann::json bench_tolerances(const Volume& volume, MeshParams p, const std::vector<std::string>& text, int repeat) {
  std::vector<double> tols;
  for (const std::string& t : text) tols.push_back(parse_double(t, "--tol"));
  std::vector<double> in_list(tols.size(), 1e300), alone(tols.size(), 1e300);
  std::vector<size_t> tets(tols.size());
  for (int r = 0; r < repeat; ++r) {
    const std::vector<MeshResult> all = mesh_volume_tolerances(volume, p, tols);
    for (size_t i = 0; i < tols.size(); ++i) in_list[i] = std::min(in_list[i], sum_ms(all[i])), tets[i] = all[i].mesh.num_tets();
    for (size_t i = 0; i < tols.size(); ++i) {
      p.selection.tol = tols[i];
      alone[i] = std::min(alone[i], sum_ms(mesh_volume(volume, p)));
    }
  }
  nlohmann::json out = nlohmann::json::array();
  for (size_t i = 0; i < tols.size(); ++i)
    out.push_back({{"tol", text[i]}, {"tets", tets[i]}, {"ms_in_list", in_list[i]}, {"ms_alone", alone[i]},
                   {"ratio", alone[i] > 0 ? in_list[i] / alone[i] : 0.0}});
  return out;
}

// --mode labels: the labels mesh against the one-surface mesh of the same volume at iso 0.5
// (every nonzero label as one material), best of `repeat` each (issue 19's speed target: ≤ 2×),
// with the labels mesh's extract and improve times (the last run's).
int bench_labels(const Volume& volume, const std::string& input, const MeshParams& p, int repeat, bool json) {
  MeshParams one;
  one.region.iso1 = 0.5;
  one.backend = p.backend;
  double labels_ms = 1e300, one_ms = 1e300, extract_ms = 0, improve_ms = 0;
  size_t labels_tets = 0, one_tets = 0, regions = 0;
  for (int r = 0; r < repeat; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    const MeshResult a = mesh_volume(volume, p);
    labels_ms = std::min(labels_ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    labels_tets = a.mesh.num_tets(), regions = a.labels["meshed"].size();
    if (a.timings_ms.count("improve")) extract_ms = a.timings_ms.at("extract"), improve_ms = a.timings_ms.at("improve");
    t0 = std::chrono::steady_clock::now();
    const MeshResult b = mesh_volume(volume, one);
    one_ms = std::min(one_ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    one_tets = b.mesh.num_tets();
  }
  nlohmann::json j = {{"input", input},
                      {"dims", volume.dims},
                      {"labels", {{"ms", labels_ms}, {"tets", labels_tets}, {"regions", regions},
                                  {"extract_ms", extract_ms}, {"improve_ms", improve_ms}}},
                      {"one_surface_iso_0_5", {{"ms", one_ms}, {"tets", one_tets}}},
                      {"labels_over_one_surface", one_ms > 0 ? labels_ms / one_ms : 0.0},
                      {"peak_rss_bytes", peak_rss_bytes()}};
  if (json) std::printf("%s\n", j.dump(2).c_str());
  else
    std::printf("bench %s: labels %.0f ms (%zu tets, %zu regions; extract %.0f ms, improve %.0f ms); one surface at 0.5 "
                "%.0f ms (%zu tets); ratio %.2f\n",
                input.c_str(), labels_ms, labels_tets, regions, extract_ms, improve_ms, one_ms, one_tets,
                j["labels_over_one_surface"].get<double>());
  return 0;
}

// The denoising filters at the default's parameters (preprocess/denoise.hpp; bilateral σ_s = 1, so
// radius 2): best of `repeat` on the chosen backend, and on the CPU path too when that was a device.
nlohmann::json bench_filters(const Volume& volume, Backend backend, int device, int repeat) {
  const DenoiseParams d = default_denoise(estimate_noise(volume));
  struct Timed {
    double ms = 1e300, cpu_ms = 0;
    BackendChoice choice;
  };
  auto time = [&](Backend b, const char* what) {
    Timed t;
    t.choice.requested = b, t.choice.device = device;
    for (int r = 0; r < repeat; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = process_cpu_ms();
      if (what[0] == 'b') run_bilateral(volume, d.bilateral->sigma_s, d.bilateral->sigma_r, t.choice);
      else run_diffusion(volume, d.diffusion->iterations, d.diffusion->k, t.choice);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (ms < t.ms) t.ms = ms, t.cpu_ms = process_cpu_ms() - c0;
    }
    return t;
  };
  nlohmann::json j = {{"bilateral", {{"sigma_s_voxels", 1}, {"sigma_r", d.bilateral->sigma_r}}},
                      {"diffusion", {{"iterations", d.diffusion->iterations}, {"k", d.diffusion->k}}}};
  for (const char* f : {"bilateral", "diffusion"}) {
    const Timed t = time(backend, f);
    j[f]["ms"] = t.ms, j[f]["process_cpu_ms"] = t.cpu_ms;
    j[f]["backend"] = backend_name(t.choice.used), j[f]["device"] = t.choice.device_name;
    for (const auto& [k, v] : t.choice.device_ms) j[f]["device_ms"][k] = v;
    if (t.choice.used == Backend::vulkan) j[f]["cpu_path_ms"] = time(Backend::cpu, f).ms;
  }
  return j;
}

}  // namespace

int cmd_bench(const std::vector<std::string>& argv) {
  auto spec = volume_option_specs();
  const auto mesh_specs = mesh_option_specs();  // --iso defaults to 0 for the phantom
  spec.insert(spec.end(), mesh_specs.begin(), mesh_specs.end());
  const std::vector<OptionSpec> own = {
      {"phantom", true, "bench the bundled phantom of size N instead of a file (default 129)"},
      {"repeat", true, "runs per measurement; the fastest is reported (default 3)"},
      {"json", false, "print one JSON object"},
  };
  spec.insert(spec.end(), own.begin(), own.end());
  const auto backend_specs = backend_option_specs("auto");
  spec.insert(spec.end(), backend_specs.begin(), backend_specs.end());
  Args args("bench", argv, spec, 0, 1, "bench [INPUT | --phantom N] [--iso A] [--repeat R] [--json]");
  if (args.help_requested()) {
    std::printf("%s", args.help_text().c_str());
    return 0;
  }
  Volume volume;
  std::string input;
  if (!args.positional().empty()) {
    if (args.has("phantom")) throw usage_error("bench: give either INPUT or --phantom, not both");
    input = args.positional()[0];
    volume = read_volume(input, volume_options_from(args));
    if (!args.has("iso") && args.get("mode") != "labels") throw usage_error("bench: --iso is required with an input file");
  } else {
    const int n = int(args.get_int("phantom", 129, 9, 1025));
    input = "phantom " + std::to_string(n);
    volume = make_phantom(n);
  }
  MeshParams p = mesh_params_from(args, "bench", 0.0);
  if (p.region.mode == MeshMode::labels)
    return bench_labels(volume, input, p, int(args.get_int("repeat", 3, 1, 100)), args.has("json"));
  const std::string mode = args.get_choice("mode", "interior", {"interior", "exterior", "interval", "surface"});
  const std::string el = args.get_choice("element", p.region.mode == MeshMode::surface ? "tri" : "tet", {"tet", "hex", "tri", "quad"});
  const int repeat = int(args.get_int("repeat", 3, 1, 100));
  p.backend = backend_from(args, Backend::automatic);
  p.device = device_from(args);

  std::map<std::string, double> best, best_cpu;
  size_t tets = 0, elements = 0;
  std::string mesh_backend;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    MeshResult res = mesh_volume(volume, p);
    mesh_backend = res.backend;
    const double total = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    tets = res.mesh.num_tets();
    elements = res.mesh.num_tets() + res.mesh.num_hexes() + res.mesh.num_tris() + res.mesh.num_quads();
    res.timings_ms["total"] = total;
    for (auto& [k, v] : res.timings_ms) best[k] = best.count(k) ? std::min(best[k], v) : v;
    for (auto& [k, v] : res.cpu_ms) best_cpu[k] = best_cpu.count(k) ? std::min(best_cpu[k], v) : v;
  }
  // The octree build + error + QEF over every level (what a GPU runs), best of `repeat`.
  OctreeRequest oreq;
  oreq.field.alpha1 = float(p.region.iso1);
  oreq.field.alpha2 = float(p.region.iso2);
  oreq.field.interval = p.region.mode == MeshMode::interval;
  for (int a = 0; a < 3; ++a) oreq.field.spacing[a] = volume.spacing[a];
  struct OctreeTime {
    double ms = 1e300;
    std::map<std::string, double> host_ms, device_ms;
    BackendChoice choice;
  };
  auto time_octree = [&](Backend b) {
    OctreeTime t;
    t.choice.requested = b;
    t.choice.device = p.device;
    for (int r = 0; r < repeat; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      const OctreeResult o = run_octree(volume, oreq, t.choice);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (ms < t.ms) t.ms = ms, t.host_ms = o.host_ms, t.device_ms = t.choice.device_ms;
    }
    return t;
  };
  const OctreeTime chosen = time_octree(p.backend);
  const bool on_device = chosen.choice.used == Backend::vulkan;
  const OctreeTime reference = on_device ? time_octree(Backend::cpu) : OctreeTime{};
  const double voxels = double(volume.size());
  nlohmann::json j;
  j["device"] = chosen.choice.device_name;
  j["backend"] = backend_name(chosen.choice.used);
  j["backend_requested"] = backend_name(p.backend);
  j["mesh_backend"] = mesh_backend;
  if (!chosen.choice.note.empty()) j["backend_note"] = chosen.choice.note;
  j["threads"] = thread_count();
  j["transparent_hugepages"] = transparent_hugepage_mode();
  j["huge_page_advice"] = huge_page_advice();
  j["input"] = {{"name", input}, {"dims", volume.dims}};
  j["tets"] = tets;
  j["elements"] = elements;
  for (auto& [k, v] : best) {
    if (k == "total") continue;
    const bool per_element =
        k == "extract" || k == "untangle" || k == "improve" || k == "quality_before" || k == "quality_after";
    const double per_s = v > 0 ? (per_element ? double(elements) : voxels) / (v / 1000.0) : 0.0;
    j["stages"][k] = {{"ms", v}, {"per_s", per_s}, {"unit", per_element ? "elements/s" : "voxels/s"}, {"cpu_ms", best_cpu[k]}};
    if (k == "extract") j["stages"][k]["tets_per_s"] = v > 0 ? double(tets) / (v / 1000.0) : 0.0;
  }
  // The cost bound for the quality stage: at most the extraction's time (1 or less).
  if (best.count("improve") && best.count("extract") && best["extract"] > 0)
    j["improve_vs_extract"] = best["improve"] / best["extract"];
  if (best_cpu.count("improve") && best_cpu.count("extract") && best_cpu["extract"] > 0)
    j["improve_vs_extract_cpu"] = best_cpu["improve"] / best_cpu["extract"];
  j["octree_ms"] = chosen.ms;
  j["octree_voxels_per_s"] = chosen.ms > 0 ? voxels / (chosen.ms / 1000.0) : 0.0;
  for (auto& [k, v] : chosen.host_ms) j["octree_stages_ms"][k] = v;
  for (auto& [k, v] : chosen.device_ms) j["device_ms"][k] = v;
  if (on_device) {
    j["reference"] = {{"backend", "cpu"}, {"octree_ms", reference.ms}};
    for (auto& [k, v] : reference.host_ms) j["reference"]["octree_stages_ms"][k] = v;
    j["speedup_vs_reference"] = chosen.ms > 0 ? reference.ms / chosen.ms : 0.0;
  }
  // The mesher proper (paper pipeline without read, check and write), and the improvement apart.
  double mesher = 0;
  for (const char* k : {"classify", "octree", "select", "subdivide", "well_composed", "extract", "untangle"})
    if (best.count(k)) mesher += best[k];
  j["mesher_ms"] = mesher;
  j["adaptive"] = p.selection.tol > 0 || p.selection.sized();
  j["tol"] = p.selection.tol;
  const std::vector<std::string> tol_text = tol_list_from(args);
  if (tol_text.size() > 1) j["tolerances"] = bench_tolerances(volume, p, tol_text, repeat);
  j["total_ms"] = best["total"];
  {  // the contour spectrum at its default 256 isovalues (preprocess/spectrum.hpp), best of `repeat`
    double ms = 1e300, cpu_ms = 0;
    for (int r = 0; r < repeat; ++r) {
      const auto ts = std::chrono::steady_clock::now();
      const double c0 = process_cpu_ms();
      contour_spectrum(volume, SpectrumParams{});
      const double t = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - ts).count();
      if (t < ms) ms = t, cpu_ms = process_cpu_ms() - c0;
    }
    j["spectrum_ms"] = ms, j["spectrum_process_cpu_ms"] = cpu_ms;
  }
  j["filters"] = bench_filters(volume, p.backend, p.device, repeat);
  j["peak_rss_bytes"] = peak_rss_bytes();
  j["voxels_per_s"] = best["total"] > 0 ? voxels / (best["total"] / 1000.0) : 0.0;
  if (args.has("json")) {
    std::printf("%s\n", with_version(j).dump(2).c_str());
    return 0;
  }
  std::printf("ivmesh bench: %s (%lld x %lld x %lld), %s %s, %d thread(s), best of %d, mesh minimisers on %s, THP %s\n",
              input.c_str(), (long long)volume.dims[0], (long long)volume.dims[1], (long long)volume.dims[2],
              mode.c_str(), el.c_str(), thread_count(), repeat, mesh_backend.c_str(),
              j["transparent_hugepages"].get<std::string>().c_str());
  std::printf("  %-10s %10s %10s %14s\n", "stage", "ms", "cpu ms", "rate");
  for (auto& [k, v] : j["stages"].items()) {
    std::printf("  %-10s %10.1f %10.1f %14.3g %s", k.c_str(), v["ms"].get<double>(), v["cpu_ms"].get<double>(),
                v["per_s"].get<double>(), v["unit"].get<std::string>().c_str());
    if (v.contains("tets_per_s")) std::printf(" (%.3g tets/s)", v["tets_per_s"].get<double>());
    std::printf("\n");
  }
  std::printf("  %-10s %10.1f %14.3g voxels/s; %zu elements (%zu tets)\n", "total", best["total"],
              j["voxels_per_s"].get<double>(), elements, tets);
  if (j.contains("improve_vs_extract"))  // the bound: improve at most extract
    std::printf("  improve vs extract: %.1f / %.1f ms (%.2fx), cpu %.1f / %.1f ms (%.2fx); bound 1x\n", best["improve"],
                best["extract"], j["improve_vs_extract"].get<double>(), best_cpu["improve"], best_cpu["extract"],
                j.value("improve_vs_extract_cpu", 0.0));
  std::printf("  octree build + error + QEF, all levels, on %s (%s): %.1f ms, %.3g voxels/s\n",
              j["backend"].get<std::string>().c_str(), j["device"].get<std::string>().c_str(), chosen.ms,
              j["octree_voxels_per_s"].get<double>());
  for (auto& [k, v] : chosen.host_ms) std::printf("    host   %-12s %10.1f ms\n", k.c_str(), v);
  for (auto& [k, v] : chosen.device_ms) std::printf("    device %-12s %10.1f ms\n", k.c_str(), v);
  if (on_device)
    std::printf("  reference (cpu path, same run): %.1f ms; speedup_vs_reference %.3g\n", reference.ms,
                j["speedup_vs_reference"].get<double>());
  if (!chosen.choice.note.empty()) std::printf("  note: %s\n", chosen.choice.note.c_str());
  std::printf("  mesher (%s, tol %g): %.1f ms without read, check, write%s\n",
              j["adaptive"].get<bool>() ? "adaptive" : "uniform", p.selection.tol, mesher,
              best.count("improve") ? (", improve " + std::to_string(int(best["improve"])) + " ms apart").c_str() : "");
  std::printf("  contour spectrum, 256 isovalues: %.1f ms (process CPU %.1f ms)\n", j["spectrum_ms"].get<double>(),
              j["spectrum_process_cpu_ms"].get<double>());
  for (const char* f : {"bilateral", "diffusion"}) {
    const auto& b = j["filters"][f];
    const bool bil = f[0] == 'b';
    std::printf("  %s %s %.4g: %.1f ms (%.1f ms of CPU) on %s", f, bil ? "sigma_s 1 (radius 2), sigma_r" : "10 steps, K",
                b[bil ? "sigma_r" : "k"].get<double>(), b["ms"].get<double>(), b["process_cpu_ms"].get<double>(),
                b["device"].get<std::string>().c_str());
    if (b.contains("cpu_path_ms")) std::printf(" (cpu path %.1f ms)", b["cpu_path_ms"].get<double>());
    std::printf("\n");
  }
  if (j.contains("tolerances"))
    for (const auto& t : j["tolerances"])
      std::printf("  --tol list: tol %-6s %9zu tets  %8.1f ms in the list, %8.1f ms alone (%.2f)\n",
                  t["tol"].get<std::string>().c_str(), t["tets"].get<size_t>(), t["ms_in_list"].get<double>(),
                  t["ms_alone"].get<double>(), t["ratio"].get<double>());
  return 0;
}

}  // namespace ivmesh::cli
