#include "synth/noise.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace ivmesh {

namespace {

constexpr uint64_t kGolden = 0x9E3779B97F4A7C15ull;

inline uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
inline double to_unit(uint64_t x) { return double(x >> 11) * 0x1.0p-53; }

// One separable pass along `axis` with a symmetric kernel (weights w[0..r]), edges clamped.
void blur_axis(const std::vector<float>& src, std::vector<float>& dst, std::array<int64_t, 3> d, int axis,
               const std::vector<double>& w) {
  const int64_t r = int64_t(w.size()) - 1;
  const int64_t n = d[size_t(axis)];
  const int64_t stride = axis == 0 ? 1 : (axis == 1 ? d[0] : d[0] * d[1]);
  parallel_slabs(size_t(d[2]), thread_count(), [&](int, size_t k0, size_t k1) {
    for (int64_t k = int64_t(k0); k < int64_t(k1); ++k)
      for (int64_t j = 0; j < d[1]; ++j)
        for (int64_t i = 0; i < d[0]; ++i) {
          const int64_t idx = i + d[0] * (j + d[1] * k);
          const int64_t pos = axis == 0 ? i : (axis == 1 ? j : k);
          const int64_t base = idx - pos * stride;
          double acc = w[0] * src[size_t(idx)];
          for (int64_t t = 1; t <= r; ++t) {
            const int64_t a = std::max<int64_t>(pos - t, 0), b = std::min<int64_t>(pos + t, n - 1);
            acc += w[size_t(t)] * (double(src[size_t(base + a * stride)]) + double(src[size_t(base + b * stride)]));
          }
          dst[size_t(idx)] = float(acc);
        }
  });
}

}  // namespace

uint64_t mix64(uint64_t x) {
  x += kGolden;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

double hash_uniform(uint64_t seed, uint64_t counter) { return to_unit(mix64(mix64(seed) ^ (counter * kGolden))); }

Rng::Rng(uint64_t seed) {
  uint64_t x = seed;
  for (uint64_t& s : s_) {
    s = mix64(x);
    x += kGolden;
  }
}

uint64_t Rng::next() {
  const uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() { return to_unit(next()); }
double Rng::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

double Rng::normal() {
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

uint64_t Rng::below(uint64_t n) {
  if (n <= 1) return 0;
  const uint64_t limit = ~uint64_t(0) - (~uint64_t(0) % n);  // reject the incomplete last block
  uint64_t x;
  do x = next();
  while (x >= limit);
  return x % n;
}

Volume make_smoothed_noise(uint64_t seed, std::array<int64_t, 3> dims, double smoothing_voxels) {
  for (int64_t d : dims)
    if (d < 1) throw usage_error("noise: every dimension needs at least 1 sample");
  if (!std::isfinite(smoothing_voxels)) throw usage_error("noise: smoothing must be finite");
  Volume v = make_volume(dims[0], dims[1], dims[2]);
  const size_t plane = size_t(dims[0]) * size_t(dims[1]);
  parallel_slabs(size_t(dims[2]), thread_count(), [&](int, size_t k0, size_t k1) {
    for (size_t idx = k0 * plane; idx < k1 * plane; ++idx)
      v.data[idx] = float(2.0 * hash_uniform(seed, idx) - 1.0);
  });
  if (smoothing_voxels < 0.3) return v;

  const double sigma = smoothing_voxels;
  const int r = int(std::ceil(3.0 * sigma));
  std::vector<double> w(size_t(r) + 1);
  double sum = 0;
  for (int t = 0; t <= r; ++t) {
    w[size_t(t)] = std::exp(-0.5 * (t * t) / (sigma * sigma));
    sum += (t == 0 ? 1.0 : 2.0) * w[size_t(t)];
  }
  double sq = 0;  // Σ w² of the normalized kernel
  for (int t = 0; t <= r; ++t) {
    w[size_t(t)] /= sum;
    sq += (t == 0 ? 1.0 : 2.0) * w[size_t(t)] * w[size_t(t)];
  }
  std::vector<float> tmp(v.data.size());
  blur_axis(v.data, tmp, dims, 0, w);
  blur_axis(tmp, v.data, dims, 1, w);
  blur_axis(v.data, tmp, dims, 2, w);
  // Uniform [−1, 1] has variance 1/3; after the three passes it is (1/3)·sq³ away from the edges.
  const double stddev = std::sqrt(sq * sq * sq / 3.0);
  const double scale = (1.0 / 3.0) / stddev;
  parallel_slabs(size_t(dims[2]), thread_count(), [&](int, size_t k0, size_t k1) {
    for (size_t idx = k0 * plane; idx < k1 * plane; ++idx)
      v.data[idx] = float(std::clamp(double(tmp[idx]) * scale, -1.0, 1.0));
  });
  return v;
}

Volume add_noise(const Volume& v, uint64_t seed, double sigma) {
  Volume out = v;
  const uint64_t stream = mix64(seed ^ 0x6E6F697365ull);
  const size_t plane = size_t(v.dims[0]) * size_t(v.dims[1]);
  parallel_slabs(size_t(v.dims[2]), thread_count(), [&](int, size_t k0, size_t k1) {
    for (size_t idx = k0 * plane; idx < k1 * plane; ++idx) {
      const double u1 = 1.0 - hash_uniform(stream, 2 * uint64_t(idx));
      const double u2 = hash_uniform(stream, 2 * uint64_t(idx) + 1);
      const double g = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
      out.data[idx] = float(double(v.data[idx]) + sigma * g);
    }
  });
  return out;
}

}  // namespace ivmesh
