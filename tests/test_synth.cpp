#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "synth/analytic.hpp"
#include "synth/noise.hpp"
#include "synth/phantom.hpp"

using namespace ivmesh;

namespace {

// Runs `body` with IVMESH_THREADS set to `threads`, restoring the previous value afterwards.
template <class F>
auto with_threads(const char* threads, F body) {
  const char* prev = std::getenv("IVMESH_THREADS");
  const std::optional<std::string> saved = prev ? std::optional<std::string>(prev) : std::nullopt;
  setenv("IVMESH_THREADS", threads, 1);
  auto result = body();
  if (saved) setenv("IVMESH_THREADS", saved->c_str(), 1);
  else unsetenv("IVMESH_THREADS");
  return result;
}

size_t count_in(const Volume& v, double lo, double hi) {
  size_t n = 0;
  for (float f : v.data) n += (f >= lo && f <= hi) ? 1 : 0;
  return n;
}

// Trapezoid-rule volume of the in-region in voxels³: samples on the volume's faces stand for half
// a voxel per axis (what matters when the region is cut by the volume edge).
double trapezoid_in(const Volume& v, double lo, double hi) {
  double sum = 0;
  auto w = [](int64_t i, int64_t n) { return (i == 0 || i == n - 1) ? 0.5 : 1.0; };
  for (int64_t k = 0; k < v.dims[2]; ++k)
    for (int64_t j = 0; j < v.dims[1]; ++j)
      for (int64_t i = 0; i < v.dims[0]; ++i) {
        const float f = v.at(i, j, k);
        if (f >= lo && f <= hi) sum += w(i, v.dims[0]) * w(j, v.dims[1]) * w(k, v.dims[2]);
      }
  return sum;
}

// Points on the zero set of f found by bisection on every sign change along the axis-parallel
// lines of a grid of step h over [lo, hi]³: an independent sampling of the true surface.
template <class F>
std::vector<Vec3> surface_cloud(F f, double lo, double hi, double h) {
  std::vector<Vec3> out;
  const int m = int(std::ceil((hi - lo) / h));
  for (int axis = 0; axis < 3; ++axis)
    for (int a = 0; a <= m; ++a)
      for (int b = 0; b <= m; ++b) {
        Vec3 p;
        p[(axis + 1) % 3] = lo + a * h;
        p[(axis + 2) % 3] = lo + b * h;
        p[axis] = lo;
        double prev = f(p);
        for (int s = 1; s <= m; ++s) {
          Vec3 q = p;
          q[axis] = lo + s * h;
          const double cur = f(q);
          if ((prev >= 0) != (cur >= 0)) {
            double t0 = lo + (s - 1) * h, t1 = lo + s * h;
            for (int it = 0; it < 50; ++it) {
              const double tm = 0.5 * (t0 + t1);
              Vec3 r = p;
              r[axis] = tm;
              if ((f(r) >= 0) == (prev >= 0)) t0 = tm;
              else t1 = tm;
            }
            Vec3 r = p;
            r[axis] = 0.5 * (t0 + t1);
            out.push_back(r);
          }
          prev = cur;
        }
      }
  return out;
}

double cloud_distance(const std::vector<Vec3>& cloud, Vec3 q) {
  double best = 1e300;
  for (const Vec3& s : cloud) best = std::min(best, norm2(s - q));
  return std::sqrt(best);
}

}  // namespace

TEST_CASE("synth: phantom dims, determinism and thread independence", "[synth]") {
  const Volume a = make_phantom(33);
  CHECK(a.dims == std::array<int64_t, 3>{33, 33, 33});
  CHECK(a.data.size() == size_t(33 * 33 * 33));
  CHECK(a.spacing == std::array<double, 3>{1, 1, 1});
  const Volume b = make_phantom(33);
  CHECK(a.data == b.data);
  const Volume one = with_threads("1", [] { return make_phantom(40); });
  const Volume three = with_threads("3", [] { return make_phantom(40); });
  CHECK(one.data == three.data);
  // The fast row kernel gives exactly h·phantom_sdf at every sample.
  for (int n : {33, 40, 65}) {
    const Volume v = make_phantom(n);
    size_t bad = 0;
    for (int64_t k = 0; k < n; ++k)
      for (int64_t j = 0; j < n; ++j)
        for (int64_t i = 0; i < n; ++i)
          bad += v.at(i, j, k) != float(phantom_value(n, Vec3(double(i), double(j), double(k))));
    CHECK(bad == 0);
  }
  CHECK_THROWS_AS(make_phantom(8), Error);
  CHECK_THROWS_AS(make_phantom(1026), Error);
}

TEST_CASE("synth: phantom sign structure", "[synth]") {
  namespace g = phantom_geometry;
  const int n = 65;
  const Volume v = make_phantom(n);
  auto sample_near = [&](Vec3 p_norm) {
    const Vec3 q = phantom_to_index(n, p_norm);
    return v.at(int64_t(std::lround(q.x)), int64_t(std::lround(q.y)), int64_t(std::lround(q.z)));
  };
  CHECK(phantom_scale(n) == 30.0);
  // The centre of the through-hole, the cavity's centre: outside.
  CHECK(phantom_sdf({g::kHoleAxis[0], g::kHoleAxis[1], 0}) == Approx(-g::kHoleRadius));
  CHECK(sample_near({g::kHoleAxis[0], g::kHoleAxis[1], 0}) < -3.0f);
  CHECK(phantom_sdf({g::kCavityCentre[0], g::kCavityCentre[1], g::kCavityCentre[2]}) == Approx(-g::kCavityRadius));
  CHECK(sample_near({g::kCavityCentre[0], g::kCavityCentre[1], g::kCavityCentre[2]}) < -3.0f);
  // The thin fin: inside, with the samples on its mid-plane at +0.9 voxels and the next plane out.
  const Vec3 fin{0.5, 0.0, 0.0};
  CHECK(phantom_sdf(fin) == Approx(g::kFinHalf[2]));
  CHECK(sample_near(fin) == Approx(0.9f));
  CHECK(v.at(47, 32, 33) < 0.0f);
  CHECK(v.at(47, 32, 31) < 0.0f);
  CHECK(phantom_truth(n).fin_thickness == Approx(1.8));
  // Solid block material between the hole, the cavity and the faces: inside.
  CHECK(sample_near({-0.6, 0.0, 0.0}) > 2.0f);
  // Everything within 2 voxels of the volume edge is outside.
  for (int64_t k = 0; k < n; ++k)
    for (int64_t j = 0; j < n; ++j)
      for (int64_t i = 0; i < n; ++i) {
        const int64_t e = std::min({i, j, k, n - 1 - i, n - 1 - j, n - 1 - k});
        if (e <= 2 && v.at(i, j, k) >= 0) FAIL("inside sample at the edge");
      }
}

TEST_CASE("synth: phantom truth and volume", "[synth]") {
  const PhantomTruth t = phantom_truth(65);
  CHECK(t.components == 2);
  CHECK(t.genus == std::vector<int>{0, 1});
  CHECK(t.pieces == 1);
  const double pi = std::numbers::pi;
  const double v1 = 1.17 * 0.94 - pi * 0.17 * 0.17 * 0.94 - 4.0 / 3.0 * pi * 0.15 * 0.15 * 0.15 + 0.6 * 0.78 * 0.06;
  CHECK(phantom_volume_normalized() == Approx(v1).epsilon(1e-12));
  CHECK(t.volume == Approx(27000.0 * v1));
  CHECK(t.volume == Approx(27766.75).margin(0.01));
  // Counting inside samples approximates the volume (the fin is 3.6 voxels thick at N = 129).
  const int n = 129;
  const Volume v = make_phantom(n);
  CHECK(double(count_in(v, 0, 1e30)) == Approx(phantom_volume(n)).epsilon(0.02));
}

TEST_CASE("synth: phantom surface points and exact distance", "[synth]") {
  const auto pts = phantom_surface_points(400);
  CHECK(pts.size() > 3000);
  for (const Vec3& p : pts) {
    REQUIRE(std::abs(phantom_sdf(p)) < 1e-9);
    REQUIRE(phantom_surface_distance(p) < 1e-9);
  }
  // Sampled at index positions, the field is ≈ 0 on the true surface.
  const int n = 65;
  for (size_t s = 0; s < pts.size(); s += 37) CHECK(std::abs(phantom_value(n, phantom_to_index(n, pts[s]))) < 1e-9);
  // Off a face, away from edges: distance = |F| and |∇F| = 1.
  const Vec3 top{-0.6, 0.3, 0.47};
  for (double d : {-0.05, -0.01, 0.01, 0.05}) {
    const Vec3 p{top.x, top.y, top.z + d};
    CHECK(phantom_surface_distance(p) == Approx(std::abs(d)));
    CHECK(phantom_sdf(p) == Approx(-d));
  }
  // Against an independent cloud of surface points: the exact distance is never more than the
  // distance to a true surface point, and the cloud is dense enough to come within 0.03.
  const auto cloud = surface_cloud([](Vec3 p) { return phantom_sdf(p); }, -0.95, 0.95, 0.02);
  REQUIRE(cloud.size() > 10000);
  Rng rng(7);
  for (int s = 0; s < 150; ++s) {
    const Vec3 q{rng.uniform(-0.95, 0.95), rng.uniform(-0.95, 0.95), rng.uniform(-0.95, 0.95)};
    const double d = phantom_surface_distance(q), c = cloud_distance(cloud, q);
    CHECK(d <= c + 1e-9);
    CHECK(d >= c - 0.03);
    CHECK(d >= std::abs(phantom_sdf(q)) - 1e-12);  // |F| is a lower bound (1-Lipschitz)
  }
  // Near the surface |F| is within a factor √3 of the distance (90° edges and corners only).
  for (size_t s = 0; s < pts.size(); s += 3) {
    const Vec3 q = pts[s] + 0.04 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double d = phantom_surface_distance(q), f = std::abs(phantom_sdf(q));
    CHECK(d >= f - 1e-12);
    CHECK(d <= std::sqrt(3.0) * f + 1e-9);
  }
  // The phantom as an analytic case: distances in voxels.
  const AnalyticCase pc = make_phantom_case(65);
  CHECK(pc.genus == std::vector<int>{0, 1});
  CHECK(pc.distance_to_surface(phantom_to_index(65, top + Vec3(0, 0, 0.1))) == Approx(3.0));
}

TEST_CASE("synth: analytic cases are self-consistent", "[synth]") {
  for (const AnalyticCase& c : analytic_catalogue(49)) {
    INFO(c.name);
    const Volume& v = c.volume;
    REQUIRE(v.data.size() == v.size());
    // The sampled data is the field.
    for (size_t s = 0; s < v.data.size(); s += 97) {
      const int64_t i = int64_t(s % size_t(v.dims[0])), j = int64_t((s / size_t(v.dims[0])) % size_t(v.dims[1])),
                    k = int64_t(s / size_t(v.dims[0] * v.dims[1]));
      REQUIRE(v.at(i, j, k) == Approx(c.field(Vec3(double(i), double(j), double(k)))).margin(1e-5));
    }
    if (c.components >= 0) CHECK(c.genus.size() == size_t(c.components));
    CHECK(std::is_sorted(c.genus.begin(), c.genus.end()));
    CHECK(c.volume_exact > 0);
    if (v.dims[0] >= 33) {
      CHECK(v.dims == std::array<int64_t, 3>{49, 49, 49});
      const double hi = c.interval ? c.iso2 : 1e30;
      CHECK(trapezoid_in(v, c.iso, hi) == Approx(c.volume_exact).epsilon(0.03));
    }
    if (!c.cut_by_edge) {  // closed inside the volume: the edge samples are out
      for (int64_t i = 0; i < v.dims[0]; ++i)
        for (int64_t k = 0; k < v.dims[2]; ++k) {
          const double f = v.at(i, 0, k);
          REQUIRE(!(f >= c.iso && (!c.interval || f <= c.iso2)));
        }
    }
  }
}

TEST_CASE("synth: analytic truths", "[synth]") {
  const double pi = std::numbers::pi;
  SECTION("sphere") {
    const AnalyticCase c = make_sphere(41, 12.5);
    CHECK(c.components == 1);
    CHECK(c.genus == std::vector<int>{0});
    CHECK(c.volume_exact == Approx(4.0 / 3.0 * pi * 12.5 * 12.5 * 12.5));
    CHECK(c.distance_to_surface({20 + 12.5, 20, 20}) == Approx(0).margin(1e-12));
    CHECK(c.distance_to_surface({20, 20, 20}) == Approx(12.5));
    CHECK_THROWS_AS(make_sphere(41, 19), Error);  // would come within 2 voxels of the edge
  }
  SECTION("anisotropic spacing keeps the physical shape") {
    const Grid g{{41, 61, 31}, {1.0, 0.5, 1.5}};
    const AnalyticCase c = make_sphere(g, 10);
    CHECK(c.volume.spacing == g.spacing);
    // Physical centre (20, 15, 22.5): index (20, 30, 15). The sample 10/1.5 planes up is near 0.
    CHECK(c.field({20, 30, 15}) == Approx(10));
    CHECK(c.distance_to_surface({20, 30, 15 + 10 / 1.5}) == Approx(0).margin(1e-12));
    CHECK(c.distance_to_surface({20, 30 + 20, 15}) == Approx(0).margin(1e-12));
    CHECK(double(count_in(c.volume, 0, 1e30)) * 0.75 == Approx(c.volume_exact).epsilon(0.03));
  }
  SECTION("torus") {
    const AnalyticCase c = make_torus(49, 12, 5);
    CHECK(c.genus == std::vector<int>{1});
    CHECK(c.volume_exact == Approx(2 * pi * pi * 12 * 25));
    CHECK(c.field({24, 24, 24}) == Approx(-7));  // the torus' hole is outside
    CHECK(c.field({36, 24, 24}) == Approx(5));
  }
  SECTION("genus 3 plate: exact distance") {
    const AnalyticCase c = make_genus3(49);
    CHECK(c.components == 1);
    CHECK(c.genus == std::vector<int>{3});
    const double L = 48, rh = 0.07 * L;
    CHECK(c.field({24, 24, 24}) < 0);  // the middle hole's axis
    CHECK(c.distance_to_surface({24, 24, 24}) == Approx(rh));
    CHECK(c.field({24 + 0.11 * L, 24, 24}) > 0);  // between two holes
    const auto cloud = surface_cloud([&](Vec3 p) { return c.field(p); }, 2, 46, 0.5);
    Rng rng(3);
    for (int s = 0; s < 150; ++s) {
      const Vec3 q{rng.uniform(2, 46), rng.uniform(10, 38), rng.uniform(14, 34)};
      const double d = c.distance_to_surface(q), e = cloud_distance(cloud, q);
      CHECK(d <= e + 1e-9);
      CHECK(d >= e - 0.75);
      if (c.field(q) >= 0) CHECK(d == Approx(c.field(q)).margin(1e-9));  // exact inside
    }
  }
  SECTION("shell for interval mode") {
    const AnalyticCase c = make_shell(49, 8, 18);
    CHECK(c.interval);
    CHECK(c.iso == 8);
    CHECK(c.iso2 == 18);
    CHECK(c.components == 2);
    CHECK(c.genus == std::vector<int>{0, 0});
    CHECK(c.volume_exact == Approx(4.0 / 3.0 * pi * (18.0 * 18 * 18 - 8.0 * 8 * 8)));
    CHECK(c.distance_to_surface({24, 24, 24}) == Approx(8));
    CHECK(c.distance_to_surface({24 + 13, 24, 24}) == Approx(5));
  }
  SECTION("box: exact distance and sharp corners") {
    const AnalyticCase c = make_box(33, {8.5, 6.25, 5}, {0.25, 0, 0});
    CHECK(c.volume_exact == Approx(8 * 8.5 * 6.25 * 5));
    const Vec3 corner{16.25 + 8.5, 16 + 6.25, 16 + 5};
    CHECK(c.distance_to_surface(corner) == Approx(0).margin(1e-12));
    CHECK(c.distance_to_surface(corner + Vec3(1, 1, 1)) == Approx(std::sqrt(3.0)));
    CHECK(c.distance_to_surface({16.25, 16, 16}) == Approx(5));
    CHECK(c.field({16.25, 16, 16}) == Approx(5));
    CHECK(box_sdf_inside({0, 0, 3}, {0, 0, 0}, {1, 1, 1}) == Approx(-2));
  }
  SECTION("periodic sheets") {
    const AnalyticCase gy = make_gyroid(cube_grid(41), 20, 0.3);
    CHECK(gy.interval);
    CHECK(gy.cut_by_edge);
    CHECK(gy.volume_numeric);
    // Two whole periods per axis: the field at the centre is 0 and periodic with period 20.
    CHECK(gy.field({20, 20, 20}) == Approx(0).margin(1e-12));
    CHECK(gy.field({3, 7, 11}) == Approx(gy.field({23, 27, 31})).margin(1e-12));
    const AnalyticCase sp = make_schwarz_p(cube_grid(41), 20, 0.5);
    CHECK(sp.field({20, 20, 20}) == Approx(3));
    const double q = quadrature_volume([&](Vec3 p) { return sp.field(p); }, {40, 40, 40}, -0.5, 0.5, {120, 120, 120});
    CHECK(sp.volume_exact == Approx(q).epsilon(0.01));
  }
}

TEST_CASE("synth: Fig. 11 ambiguous cell", "[synth]") {
  SECTION("corner values and the diagonal cubic") {
    const AnalyticCase c = make_fig11_cell(true);
    REQUIRE(c.volume.dims == std::array<int64_t, 3>{2, 2, 2});
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          const bool pos = (i + j + k == 0) || (i + j + k == 3);
          CHECK(c.volume.at(i, j, k) == (pos ? 1.0f : -1.0f));
        }
    for (double t = 0; t <= 1.0; t += 0.125) CHECK(c.field({t, t, t}) == Approx(1 - 6 * t + 6 * t * t).margin(1e-12));
    CHECK(c.field({0.5, 0.5, 0.5}) == Approx(kFig11Saddle));
    CHECK(kFig11IsoTunnel < kFig11Saddle);
    CHECK(kFig11IsoDisks > kFig11Saddle);
    CHECK(c.cut_by_edge);
    CHECK(make_fig11_cell(false).components == 2);
  }
  SECTION("padded: only the two diagonal samples are in") {
    const AnalyticCase c = make_fig11_padded(false);
    REQUIRE(c.volume.dims == std::array<int64_t, 3>{4, 4, 4});
    CHECK(count_in(c.volume, -0.999, 1e30) == 2);
    CHECK(c.volume.at(1, 1, 1) == 1.0f);
    CHECK(c.volume.at(2, 2, 2) == 1.0f);
    CHECK(!c.cut_by_edge);
  }
  SECTION("the stated topology matches a flood fill of the trilinear interpolant") {
    for (bool tunnel : {false, true}) {
      for (bool padded : {false, true}) {
        const AnalyticCase c = padded ? make_fig11_padded(tunnel) : make_fig11_cell(tunnel);
        INFO(c.name);
        const int per = 24, m = int(c.volume.dims[0] - 1) * per + 1;
        std::vector<int> label(size_t(m) * m * m, -1);
        auto id = [&](int i, int j, int k) { return size_t(i) + size_t(m) * (size_t(j) + size_t(m) * size_t(k)); };
        for (int k = 0; k < m; ++k)
          for (int j = 0; j < m; ++j)
            for (int i = 0; i < m; ++i)
              if (c.field({double(i) / per, double(j) / per, double(k) / per}) >= c.iso) label[id(i, j, k)] = 0;
        int pieces = 0;
        std::vector<std::array<int, 3>> stack;
        for (int k = 0; k < m; ++k)
          for (int j = 0; j < m; ++j)
            for (int i = 0; i < m; ++i) {
              if (label[id(i, j, k)] != 0) continue;
              ++pieces;
              label[id(i, j, k)] = pieces;
              stack.push_back({i, j, k});
              while (!stack.empty()) {
                const auto p = stack.back();
                stack.pop_back();
                for (int a = 0; a < 3; ++a)
                  for (int s : {-1, 1}) {
                    auto q = p;
                    q[size_t(a)] += s;
                    if (q[size_t(a)] < 0 || q[size_t(a)] >= m) continue;
                    if (label[id(q[0], q[1], q[2])] != 0) continue;
                    label[id(q[0], q[1], q[2])] = pieces;
                    stack.push_back(q);
                  }
              }
            }
        CHECK(pieces == c.pieces);
        const double ext = double(c.volume.dims[0] - 1);
        const double q = quadrature_volume(c.field, {ext, ext, ext}, c.iso, 1e30, {120, 120, 120});
        CHECK(c.volume_exact == Approx(q).epsilon(0.01));
      }
    }
  }
}

TEST_CASE("synth: deterministic random numbers", "[synth]") {
  CHECK(mix64(0) == 0xE220A8397B1DCDAFull);  // splitmix64's first output from state 0
  Rng a(42), b(42), c(43);
  std::vector<uint64_t> va, vb, vc;
  for (int i = 0; i < 16; ++i) va.push_back(a.next()), vb.push_back(b.next()), vc.push_back(c.next());
  CHECK(va == vb);
  CHECK(va != vc);
  Rng r(1);
  double sum = 0, sum2 = 0, usum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double g = r.normal();
    sum += g, sum2 += g * g;
    const double u = r.uniform();
    REQUIRE((u >= 0 && u < 1));
    usum += u;
    REQUIRE(r.below(7) < 7);
  }
  CHECK(sum / n == Approx(0).margin(0.05));
  CHECK(sum2 / n == Approx(1).epsilon(0.05));
  CHECK(usum / n == Approx(0.5).epsilon(0.02));
}

TEST_CASE("synth: smoothed noise", "[synth]") {
  const std::array<int64_t, 3> dims{48, 40, 36};
  const Volume a = make_smoothed_noise(5, dims, 2.0);
  CHECK(a.dims == dims);
  CHECK(a.data.size() == size_t(48 * 40 * 36));
  const Volume b = make_smoothed_noise(5, dims, 2.0);
  CHECK(a.data == b.data);
  CHECK(a.data != make_smoothed_noise(6, dims, 2.0).data);
  const Volume one = with_threads("1", [&] { return make_smoothed_noise(9, dims, 1.5); });
  const Volume three = with_threads("3", [&] { return make_smoothed_noise(9, dims, 1.5); });
  CHECK(one.data == three.data);
  double sum = 0, sum2 = 0, lo = 1, hi = -1;
  for (float f : a.data) sum += f, sum2 += double(f) * f, lo = std::min(lo, double(f)), hi = std::max(hi, double(f));
  const double n = double(a.data.size()), mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  CHECK(lo >= -1.0);
  CHECK(hi <= 1.0);
  CHECK(std::abs(mean) < 0.05);
  CHECK(sd == Approx(1.0 / 3.0).epsilon(0.25));
  // Smoothing correlates neighbours; raw noise does not.
  auto neighbour_corr = [](const Volume& v) {
    double s = 0, s2 = 0;
    for (size_t i = 0; i + 1 < v.data.size(); ++i) s += double(v.data[i]) * v.data[i + 1], s2 += double(v.data[i]) * v.data[i];
    return s / s2;
  };
  CHECK(neighbour_corr(a) > 0.7);
  const Volume raw = make_smoothed_noise(5, dims, 0.0);
  CHECK(std::abs(neighbour_corr(raw)) < 0.05);
  for (float f : raw.data) REQUIRE((f >= -1.0f && f <= 1.0f));
  const Volume noisy = add_noise(a, 11, 0.1);
  CHECK(noisy.data != a.data);
  CHECK(add_noise(a, 11, 0.1).data == noisy.data);
  CHECK_THROWS_AS(make_smoothed_noise(1, {0, 4, 4}, 1.0), Error);
}
