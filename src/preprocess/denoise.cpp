#include "preprocess/denoise.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/error.hpp"
#include "preprocess/filters.hpp"
#include "core/stopwatch.hpp"

namespace ivmesh {
namespace {

// At most this many samples feed the medians and percentiles (an even stride over the volume).
constexpr size_t kEstimateSamples = size_t(1) << 21;

double median(std::vector<double>& v) {
  if (v.empty()) return 0;
  auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The Laplacian residuals of every stride-th interior sample.
std::vector<double> laplacian_residuals(const Volume& v) {
  const int64_t nx = v.dims[0], ny = v.dims[1], nz = v.dims[2];
  std::vector<double> r;
  if (nx < 3 || ny < 3 || nz < 3) return r;
  const size_t interior = size_t(nx - 2) * size_t(ny - 2) * size_t(nz - 2);
  const size_t stride = std::max<size_t>(1, interior / kEstimateSamples);
  r.reserve(interior / stride + 1);
  size_t count = 0;
  for (int64_t z = 1; z + 1 < nz; ++z)
    for (int64_t y = 1; y + 1 < ny; ++y)
      for (int64_t x = 1; x + 1 < nx; ++x, ++count) {
        if (count % stride) continue;
        const double s = double(v.at(x - 1, y, z)) + v.at(x + 1, y, z) + v.at(x, y - 1, z) + v.at(x, y + 1, z) +
                         v.at(x, y, z - 1) + v.at(x, y, z + 1);
        r.push_back(double(v.at(x, y, z)) - s / 6);
      }
  return r;
}

// Positive and finite; ranges and thresholds below 1e-18 would overflow the kernels' float
// coefficients 1/(2σ_r²) and 1/K².
void require_positive(double v, const char* option, const char* what) {
  if (!(v > 0) || !std::isfinite(v))
    throw usage_error(std::string(option) + ": " + what + " must be a positive number");
  if (v < 1e-18) throw usage_error(std::string(option) + ": " + what + " must be at least 1e-18");
}

}  // namespace

void validate_denoise(const DenoiseParams& p) {
  if (p.bilateral) {
    require_positive(p.bilateral->sigma_s, "--bilateral", "SIGMA_S (voxels)");
    require_positive(p.bilateral->sigma_r, "--bilateral", "SIGMA_R (data units)");
    if (p.bilateral->sigma_s > kMaxSigmaS)
      throw usage_error("--bilateral: SIGMA_S " + std::to_string(p.bilateral->sigma_s) + " is above the largest, 8 voxels");
  }
  if (p.diffusion) {
    if (p.diffusion->iterations < 1 || p.diffusion->iterations > kMaxDiffusionSteps)
      throw usage_error("--diffusion: ITERS must be a whole number of steps in [1, 10000]");
    require_positive(p.diffusion->k, "--diffusion", "K (data units)");
  }
}

DiffusionParams diffusion_params(double iterations, double k) {
  if (iterations != std::floor(iterations) || iterations < 1 || iterations > kMaxDiffusionSteps)
    throw usage_error("--diffusion: ITERS must be a whole number of steps in [1, 10000]");
  return DiffusionParams{int(iterations), k};
}

NoiseEstimate estimate_noise(const Volume& v) {
  NoiseEstimate e;
  std::vector<double> r = laplacian_residuals(v);
  const double m = median(r);
  for (double& x : r) x = std::fabs(x - m);
  e.sigma = 1.4826 * median(r) / std::sqrt(7.0 / 6.0);
  const auto p = sample_percentiles(v, 0.01, 0.99, kEstimateSamples);
  e.p1 = p[0];
  e.p99 = p[1];
  e.scale = std::max(3 * e.sigma, (e.p99 - e.p1) / 12);
  if (!(e.scale > 0)) e.scale = 1;  // a constant volume: any positive scale leaves it as it is
  return e;
}

DenoiseParams default_denoise(const NoiseEstimate& e) {
  DenoiseParams p;
  p.bilateral = BilateralParams{1.0, e.scale};
  p.diffusion = DiffusionParams{10, 2 * e.scale / 3};
  return p;
}

Volume denoise(const Volume& v, const DenoiseParams& given, BackendChoice& choice, DenoiseReport* report) {
  for (float x : v.data)
    if (!std::isfinite(x)) throw input_error("denoise: the volume has NaN or infinite samples (see --nan-as)");
  DenoiseReport local;
  DenoiseReport& rep = report ? *report : local;
  rep = DenoiseReport{};
  DenoiseParams p = given;
  const auto start = std::chrono::steady_clock::now();
  if (p.estimate()) {
    const auto t0 = std::chrono::steady_clock::now();
    rep.estimate = estimate_noise(v);
    p = default_denoise(*rep.estimate);
    rep.ms["estimate"] = ms_since(t0);
    if (!(rep.estimate->scale >= 1e-18) || !std::isfinite(rep.estimate->scale))
      throw input_error("denoise: the volume's values are too small for the estimated default; give --bilateral or --diffusion");
  }
  validate_denoise(p);
  rep.used = p;
  Volume out = v;
  auto note = [&] {
    rep.backend = backend_name(choice.used), rep.device = choice.device_name, rep.note = choice.note;
    for (const auto& [k, ms] : choice.device_ms) rep.device_ms[k] += ms;
  };
  if (p.bilateral) {
    const auto t0 = std::chrono::steady_clock::now();
    out.data = run_bilateral(out, p.bilateral->sigma_s, p.bilateral->sigma_r, choice);
    rep.ms["bilateral"] = ms_since(t0);
    note();
  }
  if (p.diffusion) {
    const auto t0 = std::chrono::steady_clock::now();
    out.data = run_diffusion(out, p.diffusion->iterations, p.diffusion->k, choice);
    rep.ms["diffusion"] = ms_since(t0);
    note();
  }
  rep.total_ms = ms_since(start);
  return out;
}

nlohmann::json denoise_json(const DenoiseReport& r) {
  nlohmann::json j;
  if (r.used.bilateral) j["bilateral"] = {{"sigma_s_voxels", r.used.bilateral->sigma_s}, {"sigma_r", r.used.bilateral->sigma_r}};
  if (r.used.diffusion)
    j["diffusion"] = {{"scheme", "perona-malik"}, {"iterations", r.used.diffusion->iterations}, {"k", r.used.diffusion->k}};
  if (r.estimate)
    j["estimated"] = {{"noise_sigma", r.estimate->sigma}, {"p1", r.estimate->p1}, {"p99", r.estimate->p99},
                      {"scale", r.estimate->scale}};
  j["backend"] = {{"used", r.backend}, {"device", r.device}};
  if (!r.note.empty()) j["backend"]["note"] = r.note;
  for (const auto& [k, ms] : r.ms) j["ms"][k] = ms;
  return j;
}

std::string denoise_summary(const DenoiseReport& r) {
  char b[320];
  std::string s = "denoise:";
  if (r.used.bilateral) {
    std::snprintf(b, sizeof b, " bilateral %.6g,%.6g", r.used.bilateral->sigma_s, r.used.bilateral->sigma_r);
    s += b;
  }
  if (r.used.diffusion) {
    std::snprintf(b, sizeof b, "%s diffusion %d,%.6g", r.used.bilateral ? " then" : "", r.used.diffusion->iterations,
                  r.used.diffusion->k);
    s += b;
  }
  if (r.estimate) {
    std::snprintf(b, sizeof b, " (default from the data: noise sigma %.4g, p1..p99 %.6g..%.6g, scale %.4g)",
                  r.estimate->sigma, r.estimate->p1, r.estimate->p99, r.estimate->scale);
    s += b;
  }
  return s + " on " + r.backend;
}

}  // namespace ivmesh
