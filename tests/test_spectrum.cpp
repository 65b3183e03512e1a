// The contour spectrum (preprocess/spectrum.hpp): closed forms on a sphere SDF and a linear ramp,
// determinism, bad parameters, and the suggestions on the real CT head.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "io/volume_reader.hpp"
#include "preprocess/spectrum.hpp"
#include "synth/analytic.hpp"

using namespace ivmesh;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST_CASE("spectrum: a sphere SDF's area and volume within 2% of 4πr² and 4/3πr³ at every isovalue", "[spectrum]") {
  const double r0 = 26.0;
  const AnalyticCase c = make_sphere(65, r0);  // F = r0 − |x − centre|
  SpectrumParams p;
  p.bins = 64;
  p.range_set = true, p.lo = -2.0, p.hi = 20.0;  // radii 28 down to 6 (measured: 0.06% to 1.3% volume)
  const Spectrum s = contour_spectrum(c.volume, p);
  REQUIRE(s.isovalues.size() == 64);
  double worst_a = 0, worst_v = 0;
  for (size_t b = 0; b < s.isovalues.size(); ++b) {
    const double r = r0 - s.isovalues[b];
    worst_a = std::max(worst_a, std::abs(s.area[b] / (4 * kPi * r * r) - 1));
    worst_v = std::max(worst_v, std::abs(s.volume[b] / (4.0 / 3.0 * kPi * r * r * r) - 1));
    // |∇F| = 1 up to the interpolation: the gradient integral is about the area.
    CHECK(std::abs(s.gradient_integral[b] / s.area[b] - 1) < 0.05);
  }
  INFO("worst relative area error " << worst_a << ", volume " << worst_v);
  CHECK(worst_a < 0.02);
  CHECK(worst_v < 0.02);
}

TEST_CASE("spectrum: a linear ramp's gradient integral is exact, with physical spacing", "[spectrum]") {
  Volume v;
  v.dims = {9, 7, 5};
  v.spacing = {0.5, 2.0, 1.5};
  v.data.resize(v.size());
  for (int64_t k = 0; k < 5; ++k)
    for (int64_t j = 0; j < 7; ++j)
      for (int64_t i = 0; i < 9; ++i) v.at(i, j, k) = float(3 * i);  // F = 6·x (physical x = 0.5 i)
  SpectrumParams p;
  p.bins = 17;
  const Spectrum s = contour_spectrum(v, p);
  const double plane = (6 * 2.0) * (4 * 1.5), length = 8 * 0.5;
  for (size_t b = 0; b < s.isovalues.size(); ++b) {
    const double a = s.isovalues[b], x = a / 6.0;
    CHECK(s.area[b] == Approx(plane).epsilon(1e-12));
    CHECK(s.gradient_integral[b] == Approx(6.0 * plane).epsilon(1e-12));
    CHECK(s.volume[b] == Approx(plane * (length - x)).epsilon(1e-12));
  }
  CHECK(s.suggested.empty());  // a flat mean gradient has no peak
}

TEST_CASE("spectrum: swapping the x and y axes changes no curve (rows of 12 and 9 cells: partial lane groups)",
          "[spectrum]") {
  // The 6 Freudenthal tets of a cell map onto each other under an axis swap, so the curves agree up
  // to the order of the sums. The rows are cut into groups of 2, 4 or 8 lanes, whichever the CPU
  // runs, with padded lanes at the end of a row: one of them adding anything would show here.
  Volume a, b;
  a.dims = {13, 10, 6}, b.dims = {10, 13, 6};
  a.data.resize(a.size()), b.data.resize(b.size());
  uint32_t r = 12345;
  for (int64_t k = 0; k < 6; ++k)
    for (int64_t j = 0; j < 10; ++j)
      for (int64_t i = 0; i < 13; ++i) {
        r = r * 1664525u + 1013904223u;
        const float x = float(i) - 0.5f * float(j) + float(r >> 8) / float(1 << 24);  // a ramp and noise
        a.at(i, j, k) = x, b.at(j, i, k) = x;
      }
  SpectrumParams p;
  p.bins = 48;
  p.range_set = true, p.lo = -6, p.hi = 14;  // beyond the samples' range at both ends
  const Spectrum sa = contour_spectrum(a, p), sb = contour_spectrum(b, p);
  const double amax = *std::max_element(sa.area.begin(), sa.area.end()), box = 12.0 * 9 * 5;
  REQUIRE(amax > 10);
  for (size_t k = 0; k < sa.isovalues.size(); ++k) {
    CHECK(std::abs(sa.area[k] - sb.area[k]) <= 1e-12 * amax);
    CHECK(std::abs(sa.gradient_integral[k] - sb.gradient_integral[k]) <= 1e-12 * amax);
    CHECK(std::abs(sa.volume[k] - sb.volume[k]) <= 1e-12 * box);
  }
  CHECK(sa.volume.front() == Approx(box).epsilon(1e-15));  // every tet whole above the lowest isovalue
  CHECK(sa.area.front() == 0);
  CHECK(sa.volume.back() == 0);
  CHECK(sa.area.back() == 0);
}

TEST_CASE("spectrum: the same numbers for any thread count; bad parameters are usage errors", "[spectrum]") {
  const AnalyticCase c = make_torus(33, 9, 4);
  SpectrumParams p;
  p.bins = 32;
  setenv("IVMESH_THREADS", "1", 1);
  const Spectrum one = contour_spectrum(c.volume, p);
  setenv("IVMESH_THREADS", "2", 1);
  const Spectrum two = contour_spectrum(c.volume, p);
  unsetenv("IVMESH_THREADS");
  CHECK(one.area == two.area);
  CHECK(one.volume == two.volume);
  CHECK(one.gradient_integral == two.gradient_integral);
  p.bins = 1;
  CHECK_THROWS_AS(contour_spectrum(c.volume, p), Error);
  p.bins = 16, p.range_set = true, p.lo = 2, p.hi = 2;
  CHECK_THROWS_AS(contour_spectrum(c.volume, p), Error);
  Volume flat;
  flat.dims = {4, 4, 4};
  flat.data.assign(64, 7.f);
  CHECK_THROWS_AS(contour_spectrum(flat, SpectrumParams{}), Error);
}

TEST_CASE("spectrum: the CT head's suggestions include skin (-800..-200) and bone (150..700)", "[spectrum][data]") {
  const std::string path = std::string(IVMESH_SHARED_DIR) + "/data/ct_head_promed0051.nrrd";
  if (!std::filesystem::exists(path)) {
    WARN("skipping: " << path << " not present");
    return;
  }
  const Spectrum s = contour_spectrum(read_volume(path, {}), SpectrumParams{});
  bool skin = false, bone = false;
  for (double a : s.suggested) skin |= a > -800 && a < -200, bone |= a > 150 && a < 700;
  INFO("suggested: " << Catch::Detail::stringify(s.suggested));
  CHECK(skin);
  CHECK(bone);
}
