#include "extract/labels/coarse_cell.hpp"

#include <algorithm>

#include "extract/labels/label_octree.hpp"

namespace ivmesh {

namespace {

using P3 = std::array<int64_t, 3>;

void face_tets(const LabelOctree* tree, int l, const P3& c, int axis, int side, const P3& centre, const std::function<void(const CellTet&)>& f) {
  const int64_t s = int64_t(1) << l;
  const int b = (axis + 1) % 3, d = (axis + 2) % 3;
  P3 lo{c[0] * s, c[1] * s, c[2] * s};
  lo[size_t(axis)] += side * s;
  const auto point = [&](int64_t u, int64_t w) {  // (u, w) in half-cell units along b and d
    P3 p = lo;
    p[size_t(b)] += u * s / 2, p[size_t(d)] += w * s / 2;
    return p;
  };
  const auto kuhn_square = [&](int64_t u, int64_t w, int64_t n) {  // lowest corner to highest
    const P3 p00 = point(u, w), p10 = point(u + n, w), p11 = point(u + n, w + n), p01 = point(u, w + n);
    f({p00, p10, p11, centre});
    f({p00, p11, p01, centre});
  };
  if (tree && tree->face_split(l, c, axis, side)) {
    for (int64_t u = 0; u < 2; ++u)
      for (int64_t w = 0; w < 2; ++w) kuhn_square(u, w, 1);
    return;
  }
  // Boundary cycle (0,0) (2,0) (2,2) (0,2) in half units, with the split edges' midpoints.
  const int64_t cu[4] = {0, 2, 2, 0}, cw[4] = {0, 0, 2, 2};
  std::array<P3, 8> ring;
  size_t n = 0;
  for (int e = 0; e < 4; ++e) {
    ring[n++] = point(cu[e], cw[e]);
    const int next = (e + 1) % 4;
    P3 q{0, 0, 0};  // the edge's lower corner as a cell-corner offset
    q[size_t(axis)] = side;
    q[size_t(b)] = std::min(cu[e], cu[next]) / 2, q[size_t(d)] = std::min(cw[e], cw[next]) / 2;
    const int ea = cu[e] != cu[next] ? b : d;
    if (tree && tree->edge_split(l, c, ea, int(q[size_t((ea + 1) % 3)]), int(q[size_t((ea + 2) % 3)])))
      ring[n++] = point((cu[e] + cu[next]) / 2, (cw[e] + cw[next]) / 2);
  }
  if (n == 4) return kuhn_square(0, 0, 2);
  const P3 fc = point(1, 1);
  for (size_t i = 0; i < n; ++i) f({fc, ring[i], ring[(i + 1) % n], centre});
}

}  // namespace

void for_each_coarse_tet(const LabelOctree* tree, int l, const std::array<int64_t, 3>& c, const std::function<void(const CellTet&)>& f) {
  const int64_t s = int64_t(1) << l;
  const P3 centre{c[0] * s + s / 2, c[1] * s + s / 2, c[2] * s + s / 2};
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) face_tets(tree, l, c, axis, side, centre, f);
}

}  // namespace ivmesh
