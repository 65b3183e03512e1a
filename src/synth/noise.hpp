// Deterministic random numbers and smoothed-noise volumes, for the soak test and the backend
// comparisons. Everything here is implemented in this file's .cpp (no std:: distributions, whose
// output differs between standard libraries), so a seed gives the same bits on every platform,
// thread count and build.
#pragma once
#include <array>
#include <cstdint>

#include "core/volume.hpp"

namespace ivmesh {

// The splitmix64 finalizer: a stateless 64-bit mix (bijective).
uint64_t mix64(uint64_t x);
// A uniform double in [0, 1) from (seed, counter), stateless: value k of stream `seed`.
double hash_uniform(uint64_t seed, uint64_t counter);

// xoshiro256** seeded through splitmix64.
class Rng {
 public:
  explicit Rng(uint64_t seed);
  uint64_t next();
  double uniform();                   // [0, 1), 53 bits
  double uniform(double lo, double hi);
  double normal();                    // standard normal (Box–Muller, one value per call)
  uint64_t below(uint64_t n);         // uniform integer in [0, n), n ≥ 1 (unbiased)

 private:
  uint64_t s_[4];
};

// Smoothed white noise: i.i.d. uniform [−1, 1] samples (sample k is hash_uniform(seed, k)),
// filtered by a separable Gaussian of standard deviation `smoothing_voxels` (kernel radius
// ceil(3σ), edge samples clamped), then scaled so the standard deviation is 1/3 and clamped to
// [−1, 1] (so about 99.7% of values are unclamped). smoothing_voxels < 0.3 gives the raw noise
// (then already in [−1, 1], not rescaled). Spacing 1, origin 0. Deterministic; parallel over z.
// dims must be ≥ 1 each (usage Error otherwise).
Volume make_smoothed_noise(uint64_t seed, std::array<int64_t, 3> dims, double smoothing_voxels);

// A copy of `v` with independent normal noise of standard deviation `sigma` added to each sample
// (sample k draws from the stream (seed, k)). For the denoising tests.
Volume add_noise(const Volume& v, uint64_t seed, double sigma);

}  // namespace ivmesh
