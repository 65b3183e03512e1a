// ivmesh mesh INPUT --mode M --iso A [--iso2 B] --element E --out FILE [--report R.json]:
// reads the volume, meshes it (src/extract); finish_mesh (src/pipeline) maps it to physical space,
// checks it with the independent checker and writes it atomically. Prints a one-screen summary.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "backend_options.hpp"
#include "denoise_options.hpp"
#include "mesh_options.hpp"
#include "output_paths.hpp"
#include "output_dir.hpp"
#include "plots_option.hpp"
#include "preview_option.hpp"
#include "progress_printer.hpp"
#include "cli.hpp"
#include "core/error.hpp"
#include "extract/mesher.hpp"
#include "io/atomic_file.hpp"
#include "io/mesh_writer.hpp"
#include "io/volume_reader.hpp"
#include "pipeline/mesh_pipeline.hpp"
#include "preprocess/denoise.hpp"
#include "preprocess/spectrum.hpp"
#include "volume_options.hpp"
#include "core/stopwatch.hpp"

namespace ivmesh::cli {
namespace {

std::string fmt(const nlohmann::json& v, const char* f = "%.4g") {
  if (!v.is_number()) return "-";
  char b[32];
  std::snprintf(b, sizeof b, f, v.get<double>());
  return b;
}

// Before → after (measured), the tets below 5/10/15°, and where the worst one is.
void print_quality_change(const nlohmann::json& before, const nlohmann::json& after) {
  if (before.is_null() || after.is_null()) return;
  auto range = [](const nlohmann::json& q) {
    return fmt(q["dihedral_deg"]["min"], "%.2f") + ".." + fmt(q["dihedral_deg"]["max"], "%.2f");
  };
  std::printf("  improve   dihedral %s -> %s deg; Joe-Liu min %s -> %s; edge ratio max %s -> %s\n",
              range(before).c_str(), range(after).c_str(), fmt(before["joe_liu"]["min"]).c_str(),
              fmt(after["joe_liu"]["min"]).c_str(), fmt(before["edge_ratio"]["max"]).c_str(),
              fmt(after["edge_ratio"]["max"]).c_str());
  if (after.contains("tets_below_deg")) {
    const auto& b = before["tets_below_deg"];
    const auto& a = after["tets_below_deg"];
    std::printf("            tets below 5/10/15 deg: %s/%s/%s -> %s/%s/%s\n", b["5"].dump().c_str(),
                b["10"].dump().c_str(), b["15"].dump().c_str(), a["5"].dump().c_str(), a["10"].dump().c_str(),
                a["15"].dump().c_str());
  }
  if (!after["worst"].empty()) {
    const auto& w = after["worst"][0];
    const auto& c = w["centroid"];
    std::printf("            worst element %s at (%s, %s, %s)\n", w["element"].dump().c_str(), fmt(c[0]).c_str(),
                fmt(c[1]).c_str(), fmt(c[2]).c_str());
  }
}

}  // namespace

namespace {

void print_summary(const std::string& input, const std::string& out, const Volume& volume, const nlohmann::json& report,
                   const nlohmann::json& check, const MeshResult& r) {
  const auto& c = report["counts"];
  std::printf("ivmesh mesh: %s -> %s\n", input.c_str(), out.c_str());
  std::printf("  input     %lld x %lld x %lld, %s\n", (long long)volume.dims[0], (long long)volume.dims[1],
              (long long)volume.dims[2], volume.sample_type.c_str());
  std::printf("  mesh      %zu vertices, %zu tets, %zu hexes, %zu triangles, %zu quads%s\n",
              c["vertices"].get<size_t>(), c["tets"].get<size_t>(), c["hexes"].get<size_t>(),
              c["triangles"].get<size_t>(), c["quads"].get<size_t>(),
              r.adaptive ? (" (adaptive, tol " + fmt(report["parameters"]["tol"]) + " voxel)").c_str() : "");
  if (!check.is_null()) {
    const auto& q = check["quality"];
    const auto& comps = check["boundary"]["components"];
    std::printf("  check     %s; %zu boundary component(s), genus", check["valid"].get<bool>() ? "valid" : "INVALID",
                comps.size());
    for (size_t i = 0; i < comps.size() && i < 8; ++i) std::printf(" %s", comps[i]["genus"].dump().c_str());
    if (comps.size() > 8) std::printf(" ...");
    if (!check["valid"].get<bool>()) std::printf("; problems %s", check["problems"].dump().c_str());
    std::printf("\n  quality   Joe-Liu min %s mean %s; dihedral %s..%s deg; edge ratio max %s\n",
                fmt(q["joe_liu"]["min"]).c_str(), fmt(q["joe_liu"]["mean"]).c_str(),
                fmt(q["dihedral_deg"]["min"], "%.1f").c_str(), fmt(q["dihedral_deg"]["max"], "%.1f").c_str(),
                fmt(q["edge_ratio"]["max"]).c_str());
    if (check.contains("iso_distance_vox"))
      std::printf("  fidelity  boundary to isosurface: max %s, mean %s voxels\n",
                  fmt(check["iso_distance_vox"]["max"]).c_str(), fmt(check["iso_distance_vox"]["mean"]).c_str());
  }
  print_quality_change(r.quality_before, r.quality_after);
  if (!r.labels.is_null())
    std::printf("  labels    %zu region(s) meshed, %zu interface(s)%s\n", r.labels["meshed"].size(),
                size_t(r.counters.count("interfaces") ? r.counters.at("interfaces") : 0),
                r.labels["dropped"].empty() ? "" : ("; dropped (under --min-voxels) " + r.labels["dropped"].dump()).c_str());
  double total = 0;
  std::string stages;
  for (auto& [k, v] : report["timings_ms"].items()) {
    total += v.get<double>();
    stages += " " + k + " " + fmt(v, "%.0f");
  }
  std::printf("  time      %.0f ms (%s ms)\n", total, stages.c_str() + 1);
}

// --iso auto: the contour spectrum's strongest suggestion (preprocess/spectrum.hpp), said on stdout.
double auto_isovalue(const Volume& volume, const ProgressFn& progress) {
  CliStage stage(progress, "spectrum");
  const Spectrum s = auto_isovalue_spectrum(volume);
  stage.done();
  std::string others;
  for (size_t i = 1; i < s.suggested.size(); ++i) others += (i > 1 ? ", " : "") + fmt(s.suggested[i], "%.6g");
  std::printf("iso auto: %s, the sharpest boundary of the contour spectrum%s\n", fmt(s.suggested[0], "%.6g").c_str(),
              others.empty() ? "" : (" (also suggested: " + others + ")").c_str());
  return s.suggested[0];
}

// The denoised volume, meshed and checked in place of the one read; the parameters on stderr.
Volume denoise_stage(const Args& args, const Volume& volume, const DenoiseParams& dp, const MeshParams& p,
                     const ProgressFn& progress, DenoiseReport& rep) {
  CliStage stage(progress, "denoise");
  Volume out = denoise_for_mesh(volume, dp, p, &rep);
  stage.done();
  if (!args.has("quiet")) std::fprintf(stderr, "ivmesh: %s\n", denoise_summary(rep).c_str());
  return out;
}

// Transform, check, write and report one mesh; the exit code (1: the checker failed it).
int finish(const Args& args, const std::string& input, const Volume& volume, const MeshParams& p, MeshResult& r,
           const std::string& out, const std::string& report_path, const std::string& plots_dir,
           const std::string& preview_dir, double read_ms, const nlohmann::json& denoised, const ProgressFn& progress) {
  FinishOptions fo;
  fo.denoise = denoised;
  fo.check = !args.has("no-check");
  fo.output = out;
  fo.write.vtu_base64 = args.has("base64");
  fo.write.ply_ascii = args.has("ply-ascii");
  fo.write.vtu_compress = !args.has("no-compress");
  fo.input = input;
  fo.read_ms = read_ms;
  fo.progress = progress;
  const nlohmann::json report = finish_mesh(volume, p, r, fo);
  const nlohmann::json check = report.contains("check") ? report["check"] : nlohmann::json();
  if (!report_path.empty()) {
    AtomicFile f(report_path, false);
    f.stream() << report.dump(2) << "\n";
    f.commit();
  }
  // auto falling back says why only when it was asked for by name (it is the default).
  if (!r.labels.is_null() && !r.labels["dropped"].empty())
    std::fprintf(stderr, "ivmesh: --min-voxels %s: dropped labels %s (fewer samples)\n", args.get("min-voxels").c_str(),
                 r.labels["dropped"].dump().c_str());
  if (!r.backend_note.empty() && args.has("backend") && !args.has("quiet"))
    std::fprintf(stderr, "ivmesh: %s\n", r.backend_note.c_str());
  std::vector<std::string> plots;
  if (!plots_dir.empty()) plots = write_plots(plots_dir, r.quality_before, r.quality_after);
  std::vector<std::string> previews;
  if (!preview_dir.empty()) previews = write_previews(preview_dir, r.mesh, volume);  // r.mesh: physical now
  if (!args.has("quiet")) {
    print_summary(input, out, volume, report, check, r);
    print_output_list("plots", plots);
    print_output_list("preview", previews);
  }
  if (!check.is_null() && !check["valid"].get<bool>()) {
    std::fprintf(stderr, "ivmesh: warning: the mesh written to %s failed the checker (see --report)\n", out.c_str());
    return 1;
  }
  return 0;
}

// `path` with "{tol}" replaced by the tolerance as given on the command line.
std::string with_tol(const std::string& path, const std::string& tol) {
  std::string s = path;
  for (size_t at; (at = s.find("{tol}")) != std::string::npos;) s.replace(at, 5, tol);
  return s;
}

// The folder of --plots or --preview for one tolerance's mesh ("" without the option).
std::string tol_dir(const Args& args, const char* option, const std::string& tol) {
  return args.has(option) ? with_tol(args.get(option), tol) : "";
}

// Each tolerance's folder of --plots or --preview, made and probed before any work.
void prepare_tol_dirs(const Args& args, const char* option, const std::vector<std::string>& tol_text) {
  if (!args.has(option)) return;
  const std::string flag = std::string("--") + option;
  if (tol_text.size() > 1 && args.get(option).find("{tol}") == std::string::npos)
    throw usage_error("mesh: several tolerances need {tol} in " + flag + " too");
  for (const std::string& t : tol_text) prepare_output_dir("mesh", flag, tol_dir(args, option, t));
}

}  // namespace

int cmd_mesh(const std::vector<std::string>& argv) {
  auto spec = volume_option_specs();
  const auto region_specs = mesh_option_specs();
  spec.insert(spec.end(), region_specs.begin(), region_specs.end());
  const std::vector<OptionSpec> own = {
      {"out", true, "output mesh: .vtu .msh .mesh .inp .xdmf .off .stl .ply .obj ({tol}: the tolerance, for --tol a,b,c)",
       false, 'o'},
      {"report", true, "write a JSON report (parameters, counts, timings, quality, check; {tol} as in --out)"},
      {"base64", false, "VTU: inline base64 (uncompressed) instead of appended binary data"},
      {"no-compress", false, "VTU: appended data without zlib compression (faster to write, about 4x larger)"},
      {"ply-ascii", false, "PLY: ascii with a per-face tag instead of binary little endian (no tags)"},
      {"no-check", false, "skip the checker (no check in the report)"},
      {"quiet", false, "print nothing on success (no summary, no progress lines)"},
      {"denoise", false, "denoise the volume first, as ivmesh denoise: --bilateral, --diffusion, or the default estimated from the data"},
      verbose_option_spec(),
      plots_option_spec(),
      preview_option_spec(),
  };
  spec.insert(spec.end(), own.begin(), own.end());
  for (auto v : {backend_option_specs("auto"), denoise_option_specs()}) spec.insert(spec.end(), v.begin(), v.end());
  Args args("mesh", argv, spec, 1, 1, "mesh INPUT --iso A [--mode M] [--iso2 B] [--element E] --out FILE [options]");
  if (args.help_requested()) {
    std::printf("%s", args.help_text().c_str());
    return 0;
  }
  const std::string input = args.positional()[0];
  MeshParams p = mesh_params_from(args, "mesh");
  p.backend = backend_from(args, Backend::automatic);
  p.device = device_from(args);
  const std::optional<DenoiseParams> denoising = denoise_from(args, p);
  if (!args.has("out")) throw usage_error("mesh: --out FILE is required");
  const std::string out = args.get("out");
  if (!is_mesh_write_extension(out))
    throw usage_error("mesh: --out " + out + ": unknown mesh extension (use .vtu .msh .mesh .inp .xdmf .off .stl .ply .obj)");
  const bool surface_elem = p.element == ElementType::tri || p.element == ElementType::quad;
  const std::string ext = out.substr(out.find_last_of('.') + 1);
  if (!surface_elem && (ext == "off" || ext == "stl" || ext == "ply" || ext == "obj"))
    throw usage_error("mesh: --out " + out + " is a surface format; volume elements need .vtu .msh .mesh .inp or .xdmf");
  const std::vector<std::string> tol_text = tol_list_from(args);
  std::vector<double> tols;
  for (const std::string& t : tol_text) tols.push_back(parse_double(t, "--tol"));
  if (tols.size() > 1 && (out.find("{tol}") == std::string::npos ||
                          (args.has("report") && args.get("report").find("{tol}") == std::string::npos)))
    throw usage_error("mesh: several tolerances need {tol} in --out (and --report), e.g. --out mesh_{tol}.vtu");
  for (double t : tols) {
    p.selection.tol = t;
    validate_params(p);
  }
  for (const std::string& t : tol_text) {
    check_output_path("mesh", "--out", with_tol(out, t));
    if (args.has("report")) check_output_path("mesh", "--report", with_tol(args.get("report"), t));
  }
  if (args.has("plots") && p.element != ElementType::tet)
    throw usage_error("mesh: --plots is for --element tet (dihedral angles and Joe-Liu)");
  for (const char* option : {"plots", "preview"}) prepare_tol_dirs(args, option, tol_text);

  const ProgressFn progress = progress_printer(args, "mesh");
  auto t0 = std::chrono::steady_clock::now();
  CliStage read_stage(progress, "read");
  Volume volume = read_volume(input, volume_options_from(args));
  read_stage.done({{"samples", double(volume.size())}});
  const double read_ms = ms_since(t0);
  DenoiseReport denoised;
  if (denoising) volume = denoise_stage(args, volume, *denoising, p, progress, denoised);
  if (args.get("iso") == "auto") p.region.iso1 = auto_isovalue(volume, progress);
  std::vector<MeshResult> results = mesh_volume_tolerances(volume, p, tols, progress);
  if (denoising) results[0].timings_ms["denoise"] = denoised.total_ms;
  int rc = 0;
  for (size_t i = 0; i < results.size(); ++i) {
    p.selection.tol = tols[i];
    const std::string report = args.has("report") ? with_tol(args.get("report"), tol_text[i]) : "";
    rc = std::max(rc, finish(args, input, volume, p, results[i], with_tol(out, tol_text[i]), report,
                             tol_dir(args, "plots", tol_text[i]), tol_dir(args, "preview", tol_text[i]), i == 0 ? read_ms : 0,
                             denoising ? denoise_json(denoised) : nlohmann::json(), progress));
    results[i] = MeshResult{};  // written: free it before the next
  }
  return rc;
}

}  // namespace ivmesh::cli
