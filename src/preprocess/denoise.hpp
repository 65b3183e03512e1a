// Denoising (paper §2): the bilateral filter, then Perona–Malik diffusion (preprocess/filters.hpp),
// either or both as given, or a default estimated from the data:
//   σ_noise = 1.4826 · MAD(r) / √(7/6), r the Laplacian residual f − (mean of the 6 neighbours)
//             at the interior samples (for white noise of σ, r has σ·√(7/6)); MAD the median
//             absolute deviation, 1.4826 its Gaussian scale
//   s = max(3 σ_noise, (p99 − p1) / 12), p the samples' percentiles
//   bilateral σ_s = 1, σ_r = s, then diffusion 10 steps, K = 2s/3.
// The contrast term keeps the default strong enough on scans whose noise is correlated (the CT
// head's MAD sees little of it): the noise scale alone left 183 of the bone's 210 pieces.
// Why Perona–Malik and not the paper's level-set-aligned diffusion: README, Denoising.
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/volume.hpp"
#include "device/backend.hpp"

namespace ivmesh {

struct BilateralParams {
  double sigma_s = 1, sigma_r = 1;  // voxels, data units
};
struct DiffusionParams {
  int iterations = 10;
  double k = 1;  // data units
};
struct DenoiseParams {
  std::optional<BilateralParams> bilateral;
  std::optional<DiffusionParams> diffusion;
  bool estimate() const { return !bilateral && !diffusion; }  // neither given: the default
};

struct NoiseEstimate {
  double sigma = 0, p1 = 0, p99 = 0, scale = 0;  // σ_noise, percentiles, s
};

// Largest σ_s accepted (radius 16 voxels, 17,000 taps), most diffusion steps.
inline constexpr double kMaxSigmaS = 8;
inline constexpr int kMaxDiffusionSteps = 10000;

// A usage Error naming `option` (--bilateral / --diffusion) for a non-positive, non-finite or
// too large parameter.
void validate_denoise(const DenoiseParams& p);
// --diffusion ITERS,K as numbers: a usage Error unless ITERS is a whole number in [1, 10000].
DiffusionParams diffusion_params(double iterations, double k);
NoiseEstimate estimate_noise(const Volume& v);
DenoiseParams default_denoise(const NoiseEstimate& e);

struct DenoiseReport {
  DenoiseParams used;
  std::optional<NoiseEstimate> estimate;  // when the default was estimated
  std::map<std::string, double> ms;       // bilateral, diffusion, estimate
  double total_ms = 0;                    // the whole of denoise()
  std::string backend = "cpu", device = "cpu", note;
  std::map<std::string, double> device_ms;
};

// The filtered volume (same grid); an input Error for non-finite samples.
Volume denoise(const Volume& v, const DenoiseParams& p, BackendChoice& choice, DenoiseReport* report = nullptr);

// {bilateral: {sigma_s_voxels, sigma_r}, diffusion: {iterations, k}, estimated: {...}, backend}
nlohmann::json denoise_json(const DenoiseReport& r);
// One line: "denoise: bilateral 1,4.2 then diffusion 10,2.8 (default: noise sigma ..., p1..p99 ...)".
std::string denoise_summary(const DenoiseReport& r);

}  // namespace ivmesh
