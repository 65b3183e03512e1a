#include <catch2/catch.hpp>

#include "core/mesh.hpp"
#include "core/parallel.hpp"
#include "core/volume.hpp"

using namespace ivmesh;

TEST_CASE("volume physical transform applies spacing, directions and origin", "[core]") {
  Volume v = make_volume(2, 3, 4);
  v.spacing = {0.5, 2, 3};
  v.origin = {1, 2, 3};
  v.direction = Mat3{{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}};
  const auto p = v.to_physical(1, 1, 1);
  CHECK(p[0] == Approx(1 - 2));
  CHECK(p[1] == Approx(2 + 0.5));
  CHECK(p[2] == Approx(3 + 3));
  CHECK(v.transform_determinant() == Approx(3.0));
}

TEST_CASE("a mirroring transform keeps tets positively oriented", "[core]") {
  Mesh m;
  m.add_vertex(0, 0, 0);
  m.add_vertex(1, 0, 0);
  m.add_vertex(0, 1, 0);
  m.add_vertex(0, 0, 1);
  m.tets = {0, 1, 2, 3};
  Volume v = make_volume(2, 2, 2);
  v.direction = Mat3{{{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  apply_physical_transform(m, v);
  auto P = [&](int i) { return std::array<double, 3>{m.x[m.tets[i]], m.y[m.tets[i]], m.z[m.tets[i]]}; };
  auto a = P(0), b = P(1), c = P(2), d = P(3);
  double u[3], w[3], t[3];
  for (int r = 0; r < 3; ++r) u[r] = b[r] - a[r], w[r] = c[r] - a[r], t[r] = d[r] - a[r];
  const double det = u[0] * (w[1] * t[2] - w[2] * t[1]) - u[1] * (w[0] * t[2] - w[2] * t[0]) +
                     u[2] * (w[0] * t[1] - w[1] * t[0]);
  CHECK(det > 0);
}

TEST_CASE("parallel slabs cover the range exactly once", "[core]") {
  std::vector<int> hits(1000, 0);
  parallel_slabs(hits.size(), 3, [&](int, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) hits[i]++;
  });
  for (int h : hits) CHECK(h == 1);
}
