// ivmesh spectrum FILE [--bins N] [--range A,B] [--json] [--svg FILE] [volume options]: the contour
// spectrum (preprocess/spectrum.hpp): area, volume of F >= α and gradient integral per isovalue, and
// the suggested isovalues. Text: the suggestions and a coarse table; --json: one object with
// `isovalues`, `area`, `volume`, `gradient_integral`, `suggested` (DESIGN §5).
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/volume_reader.hpp"
#include "output_paths.hpp"
#include "preprocess/spectrum.hpp"
#include "preprocess/spectrum_svg.hpp"
#include "volume_options.hpp"

namespace ivmesh::cli {

int cmd_spectrum(const std::vector<std::string>& argv) {
  auto spec = volume_option_specs();
  spec.push_back({"bins", true, "isovalues, evenly spaced (default 256)"});
  spec.push_back({"range", true, "A,B: the isovalues' range (default: the samples' range)"});
  spec.push_back({"json", false, "print one JSON object instead of text"});
  spec.push_back({"svg", true, "write a plot of the three curves with the suggestions marked"});
  Args args("spectrum", argv, spec, 1, 1, "spectrum FILE [--bins N] [--range A,B] [--json] [--svg FILE]");
  if (args.help_requested()) {
    std::fputs(args.help_text().c_str(), stdout);
    return 0;
  }
  SpectrumParams p;
  p.bins = int(args.get_int("bins", 256, 2, 10000));
  if (args.has("range")) {
    const auto r = parse_number_list(args.get("range"), "--range", 2);
    if (!(r[1] > r[0])) throw usage_error("--range A,B: B must be above A");
    p.range_set = true, p.lo = r[0], p.hi = r[1];
  }
  if (args.has("svg")) check_output_path("spectrum", "--svg", args.get("svg"));
  const std::string path = args.positional()[0];
  const Volume v = read_volume(path, volume_options_from(args));
  const Spectrum s = contour_spectrum(v, p);
  if (args.has("svg")) {
    AtomicFile f(args.get("svg"), false);
    f.stream() << spectrum_svg(s, path);
    f.commit();
  }
  if (args.has("json")) {
    nlohmann::ordered_json j;
    j["file"] = path;
    j["isovalues"] = s.isovalues, j["area"] = s.area, j["volume"] = s.volume;
    j["gradient_integral"] = s.gradient_integral, j["suggested"] = s.suggested;
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  std::printf("spectrum of %s: %zu isovalues over [%.6g, %.6g]\n", path.c_str(), s.isovalues.size(),
              s.isovalues.front(), s.isovalues.back());
  std::printf("  suggested isovalues (sharpest boundaries first):");
  for (double a : s.suggested) std::printf(" %.6g", a);
  std::printf("%s\n", s.suggested.empty() ? " none" : "");
  std::printf("  %14s %14s %14s %14s %14s\n", "isovalue", "area", "volume>=", "grad integral", "mean grad");
  const size_t step = std::max<size_t>(1, s.isovalues.size() / 16);
  for (size_t b = 0; b < s.isovalues.size(); b += step)
    std::printf("  %14.6g %14.6g %14.6g %14.6g %14.6g\n", s.isovalues[b], s.area[b], s.volume[b],
                s.gradient_integral[b], s.area[b] > 0 ? s.gradient_integral[b] / s.area[b] : 0.0);
  if (args.has("svg")) std::printf("  plot: %s\n", args.get("svg").c_str());
  return 0;
}

}  // namespace ivmesh::cli
