#include <catch2/catch.hpp>
#include <cmath>

#include "quality/metrics.hpp"

using namespace ivmesh;

TEST_CASE("quality: regular tet metrics", "[quality]") {
  const Vec3 a(1, 1, 1), b(1, -1, -1), c(-1, 1, -1), d(-1, -1, 1);
  // orient: make it positive
  const bool pos = orient6(a, b, c, d) > 0;
  const TetQuality q = pos ? tet_quality(a, b, c, d) : tet_quality(a, c, b, d);
  CHECK(q.volume == Approx(8.0 / 3.0));
  CHECK(q.joe_liu == Approx(1.0));
  CHECK(q.radius_ratio == Approx(1.0));
  CHECK(q.edge_ratio == Approx(1.0));
  CHECK(q.min_dihedral == Approx(70.528779365509308));
  CHECK(q.max_dihedral == Approx(70.528779365509308));
  // Inverted: signed metrics become negative.
  const TetQuality qi = pos ? tet_quality(a, c, b, d) : tet_quality(a, b, c, d);
  CHECK(qi.volume == Approx(-8.0 / 3.0));
  CHECK(qi.joe_liu == Approx(-1.0));
  CHECK(qi.radius_ratio == Approx(-1.0));
}

TEST_CASE("quality: right-corner tet metrics", "[quality]") {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0), d(0, 0, 1);
  const TetQuality q = tet_quality(a, b, c, d);
  CHECK(q.volume == Approx(1.0 / 6.0));
  CHECK(q.edge_ratio == Approx(std::sqrt(2.0)));
  CHECK(q.joe_liu == Approx(12.0 * std::cbrt(0.25) / 9.0));
  CHECK(q.min_dihedral == Approx(std::acos(1.0 / std::sqrt(3.0)) * 180.0 / M_PI));
  CHECK(q.max_dihedral == Approx(90.0));
  CHECK(q.radius_ratio == Approx(std::sqrt(3.0) - 1.0));
  CHECK(tet_signed_volume(a, b, c, d) == Approx(1.0 / 6.0));
  CHECK(tet_joe_liu(a, b, c, d) == Approx(q.joe_liu));
  CHECK(tet_dihedral_range(a, b, c, d)[1] == Approx(90.0));
}

TEST_CASE("quality: degenerate tet metrics are zero", "[quality]") {
  const TetQuality q = tet_quality({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0});
  CHECK(q.volume == 0.0);
  CHECK(q.joe_liu == 0.0);
  CHECK(q.radius_ratio == 0.0);
}

TEST_CASE("quality: hex metrics: unit cube, box, sheared and inverted", "[quality]") {
  std::array<Vec3, 8> p = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0),
                           Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(1, 1, 1), Vec3(0, 1, 1)};
  HexQuality q = hex_quality(p);
  CHECK(q.scaled_jacobian == Approx(1.0));
  CHECK(q.volume == Approx(1.0));
  CHECK(q.edge_ratio == Approx(1.0));
  for (int i = 0; i < 8; ++i) CHECK(hex_corner_jacobian(p, i) == Approx(1.0));
  // A 2x3x4 box.
  std::array<Vec3, 8> b = p;
  for (auto& v : b) v = Vec3(2 * v.x, 3 * v.y, 4 * v.z);
  q = hex_quality(b);
  CHECK(q.scaled_jacobian == Approx(1.0));
  CHECK(q.volume == Approx(24.0));
  CHECK(q.edge_ratio == Approx(2.0));
  // Sheared top: a parallelepiped, volume still 1, scaled Jacobian cos(45°).
  std::array<Vec3, 8> s = p;
  for (int i = 4; i < 8; ++i) s[size_t(i)].x += 1;
  q = hex_quality(s);
  CHECK(q.volume == Approx(1.0));
  CHECK(q.scaled_jacobian == Approx(std::sqrt(0.5)));
  // A non-planar (twisted) hex: exact trilinear volume vs. the analytic value.
  std::array<Vec3, 8> t = p;
  t[6].z = 2;  // corner (1,1,1) lifted to z = 2: volume = 1 + 1/4
  CHECK(hex_volume(t) == Approx(1.25));
  // Mirrored hex: every corner inverted.
  std::array<Vec3, 8> m = p;
  for (auto& v : m) v.x = -v.x;
  CHECK(hex_scaled_jacobian(m) == Approx(-1.0));
  CHECK(hex_volume(m) == Approx(-1.0));
}

TEST_CASE("quality: stats and histogram", "[quality]") {
  Stats s;
  Histogram h(0, 1, 4);
  for (double v : {0.1, 0.3, 0.6, 0.9, -1.0, 2.0}) {
    s.add(v);
    h.add(v);
  }
  CHECK(s.min == -1.0);
  CHECK(s.max == 2.0);
  CHECK(s.mean() == Approx(2.9 / 6));
  CHECK(h.below == 1);
  CHECK(h.above == 1);
  CHECK(h.counts == std::vector<uint64_t>{1, 1, 1, 1});
}
