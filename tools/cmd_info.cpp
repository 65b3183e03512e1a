// ivmesh info FILE [volume options] [--json]: the volume's header (dims, type, spacing, origin,
// directions, format), its value range and mean, and a 16-bin histogram (text bars, or a JSON
// object with `dims`, `spacing`, `origin`, `direction` (3x3, rows: direction[r][c] is component r
// of axis c), `type`, `min`, `max`, `mean`, `histogram`, `file`, `format`, `encoding`, `space`).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include "cli.hpp"
#include "core/version.hpp"
#include "core/error.hpp"
#include "io/volume_reader.hpp"
#include "volume_options.hpp"

namespace ivmesh::cli {

namespace {

constexpr int kBins = 16;

struct Stats {
  double min = 0, max = 0, mean = 0;
  std::vector<uint64_t> counts = std::vector<uint64_t>(kBins, 0);
};

Stats compute_stats(const Volume& v) {
  Stats s;
  if (v.data.empty()) return s;
  float lo = v.data[0], hi = v.data[0];
  double sum = 0;
  for (const float x : v.data) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    sum += x;
  }
  s.min = lo;
  s.max = hi;
  s.mean = sum / double(v.data.size());
  const double width = (s.max - s.min) / kBins;
  for (const float x : v.data) {
    int b = width > 0 ? int((double(x) - s.min) / width) : 0;
    s.counts[size_t(std::clamp(b, 0, kBins - 1))]++;
  }
  return s;
}

std::string g(double d) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", d);
  return buf;
}

}  // namespace

int cmd_info(const std::vector<std::string>& argv) {
  auto spec = volume_option_specs();
  spec.push_back({"json", false, "print one JSON object instead of text"});
  Args args("info", argv, spec, 1, 1, "info FILE [volume options] [--json]");
  if (args.help_requested()) {
    std::fputs(args.help_text().c_str(), stdout);
    return 0;
  }
  const std::string path = args.positional()[0];
  const VolumeReadOptions options = volume_options_from(args);
  VolumeFileInfo info;
  const Volume v = read_volume(path, options, &info);
  const Stats s = compute_stats(v);
  const double width = (s.max - s.min) / kBins;

  if (args.has("json")) {
    nlohmann::ordered_json j;
    j["file"] = path;
    j["format"] = info.format;
    j["encoding"] = info.encoding;
    j["endian"] = info.endian;
    j["dims"] = {v.dims[0], v.dims[1], v.dims[2]};
    j["type"] = v.sample_type;
    j["spacing"] = {v.spacing[0], v.spacing[1], v.spacing[2]};
    j["origin"] = {v.origin[0], v.origin[1], v.origin[2]};
    j["direction"] = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) j["direction"].push_back({v.direction[r][0], v.direction[r][1], v.direction[r][2]});
    j["space"] = info.space;
    j["samples"] = v.data.size();
    j["min"] = s.min;
    j["max"] = s.max;
    j["mean"] = s.mean;
    std::vector<double> edges(kBins + 1);
    for (int b = 0; b <= kBins; ++b) edges[size_t(b)] = s.min + width * b;
    edges[kBins] = s.max;
    j["histogram"] = {{"bins", kBins}, {"edges", edges}, {"counts", s.counts}};
    if (info.replaced_nonfinite) j["replaced_nonfinite"] = info.replaced_nonfinite;
    j["ivmesh_version"] = version();
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }

  std::printf("file:       %s\n", path.c_str());
  std::printf("format:     %s (%s%s%s)\n", info.format.c_str(), info.encoding.c_str(),
              info.endian.empty() ? "" : ", ", info.endian.c_str());
  if (info.data_file != path) std::printf("data file:  %s (offset %llu)\n", info.data_file.c_str(),
                                          static_cast<unsigned long long>(info.data_offset));
  std::printf("dims:       %lld x %lld x %lld  (%zu samples)\n", static_cast<long long>(v.dims[0]),
              static_cast<long long>(v.dims[1]), static_cast<long long>(v.dims[2]), v.data.size());
  std::printf("type:       %s\n", v.sample_type.c_str());
  std::printf("spacing:    %s %s %s\n", g(v.spacing[0]).c_str(), g(v.spacing[1]).c_str(), g(v.spacing[2]).c_str());
  std::printf("origin:     %s %s %s\n", g(v.origin[0]).c_str(), g(v.origin[1]).c_str(), g(v.origin[2]).c_str());
  std::printf("directions:");
  for (int c = 0; c < 3; ++c)
    std::printf(" (%s,%s,%s)", g(v.direction[0][c]).c_str(), g(v.direction[1][c]).c_str(), g(v.direction[2][c]).c_str());
  std::printf("   (axis vectors)\n");
  if (!info.space.empty()) std::printf("space:      %s\n", info.space.c_str());
  std::printf("range:      %s .. %s  (mean %s)\n", g(s.min).c_str(), g(s.max).c_str(), g(s.mean).c_str());
  if (info.replaced_nonfinite)
    std::printf("replaced:   %llu NaN/Inf samples\n", static_cast<unsigned long long>(info.replaced_nonfinite));
  std::printf("histogram (%d bins):\n", kBins);
  const uint64_t peak = *std::max_element(s.counts.begin(), s.counts.end());
  for (int b = 0; b < kBins; ++b) {
    const uint64_t c = s.counts[size_t(b)];
    int bar = peak ? int(std::lround(40.0 * double(c) / double(peak))) : 0;
    if (c > 0 && bar == 0) bar = 1;  // a non-empty bin always shows
    const double lo = s.min + width * b, hi = b == kBins - 1 ? s.max : s.min + width * (b + 1);
    std::printf("  [%12s, %12s%c %-40s %llu\n", g(lo).c_str(), g(hi).c_str(), b == kBins - 1 ? ']' : ')',
                std::string(size_t(bar), '#').c_str(), static_cast<unsigned long long>(c));
  }
  return 0;
}

}  // namespace ivmesh::cli
