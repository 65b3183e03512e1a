// The denoising filters (preprocess/filters.hpp) on a Vulkan device against their CPU twins: the
// bilateral filter and Perona–Malik diffusion give bitwise equal samples on a small noisy volume
// (a step, Gaussian noise, values near the subnormal range), with the outputs poisoned first and
// with windows forced small enough that the volume runs in several z-slabs. On lavapipe unless the
// environment names a driver; skips (WARN) without a Vulkan device.
#include <catch2/catch.hpp>

#include <cstring>
#include <random>

#include "preprocess/filters.hpp"
#include "vulkan_env.hpp"

using namespace ivmesh;

namespace {

Volume noisy_volume() {
  Volume v = make_volume(23, 19, 17);
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0, 6);
  for (int64_t k = 0; k < 17; ++k)
    for (int64_t j = 0; j < 19; ++j)
      for (int64_t i = 0; i < 23; ++i) v.at(i, j, k) = (i + j > 20 ? 100.0f : 0.0f) + n(rng);
  for (size_t i = 0; i < v.data.size(); i += 97) v.data[i] *= 1e-33f;  // tiny values: the flushes
  return v;
}

// The first index where a and b differ bitwise, or a.size().
size_t first_difference(const std::vector<float>& a, const std::vector<float>& b) {
  for (size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], 4) != 0) return i;
  return a.size();
}

template <class Run>
void compare(const Run& run) {
  BackendChoice cpu;
  cpu.requested = Backend::cpu;
  const std::vector<float> want = run(cpu);
  for (uint64_t window : {uint64_t(0), uint64_t(23 * 19 * 4 * 9)}) {
    BackendChoice dev;
    dev.requested = Backend::vulkan;
    dev.poison_outputs = true;
    dev.max_chunk_bytes = window;
    const std::vector<float> got = run(dev);
    INFO("window " << window << " bytes, " << dev.chunks << " dispatches on " << dev.device_name);
    REQUIRE(got.size() == want.size());
    CHECK(first_difference(got, want) == want.size());
    if (window) CHECK(dev.chunks > 1);
  }
}

}  // namespace

TEST_CASE("vulkan filters: bilateral is bitwise equal to its CPU twin", "[vulkan][denoise]") {
  if (!test::have_vulkan("Vulkan bilateral comparison")) return;
  const Volume v = noisy_volume();
  compare([&](BackendChoice& c) { return run_bilateral(v, 1, 12, c); });
  compare([&](BackendChoice& c) { return run_bilateral(v, 1.5, 40, c); });
}

TEST_CASE("vulkan filters: Perona-Malik diffusion is bitwise equal to its CPU twin", "[vulkan][denoise]") {
  if (!test::have_vulkan("Vulkan diffusion comparison")) return;
  const Volume v = noisy_volume();
  compare([&](BackendChoice& c) { return run_diffusion(v, 4, 9, c); });
}
