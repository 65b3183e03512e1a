#include "extract/labels/kuhn_cut.hpp"

#include <cmath>

#include "core/vec3.hpp"

namespace ivmesh {

namespace {

size_t sample_index(const LabelVolume& v, const Sample3& p) { return v.index(p[0], p[1], p[2]); }

// The cut point of Kuhn edge (a, b), labels differing: computed from the edge's lower end so
// every tet that shares the edge gets the same bits.
Pos3 edge_point(const LabelVolume& v, const Sample3& a, const Sample3& b) {
  const bool up = sample_index(v, a) < sample_index(v, b);
  const Sample3& lo = up ? a : b;
  const Sample3& hi = up ? b : a;
  const double t = v.crossing(sample_index(v, lo), sample_index(v, hi));
  Pos3 p;
  for (int k = 0; k < 3; ++k) p[size_t(k)] = double(lo[size_t(k)]) + t * double(hi[size_t(k)] - lo[size_t(k)]);
  return p;
}

// Corners are samples; a face point is the mean of its face's cut points; the centre the mean of
// the tet's cut points (strictly inside the tet, so every coned piece is positive). Both depend
// only on the samples of their face or tet, so neighbours agree.
Pos3 split_position(const LabelVolume& v, const SplitPoint& p, const std::array<Sample3, 4>& q, const std::array<uint16_t, 4>& lab) {
  if (p.kind == SplitPoint::corner) return {double(q[p.v[0]][0]), double(q[p.v[0]][1]), double(q[p.v[0]][2])};
  if (p.kind == SplitPoint::edge) return edge_point(v, q[p.v[0]], q[p.v[1]]);
  Pos3 c{0, 0, 0};
  int n = 0;
  const auto add = [&](int a, int b) {
    if (lab[size_t(a)] == lab[size_t(b)]) return;
    const Pos3 e = edge_point(v, q[size_t(a)], q[size_t(b)]);
    for (int k = 0; k < 3; ++k) c[size_t(k)] += e[size_t(k)];
    ++n;
  };
  if (p.kind == SplitPoint::face) {
    add(p.v[0], p.v[1]), add(p.v[1], p.v[2]), add(p.v[0], p.v[2]);
  } else {
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) add(a, b);
  }
  for (double& x : c) x /= n;
  return c;
}

void place(const LabelVolume& v, const std::array<Sample3, 4>& q, PlacedCut& c) {
  for (size_t i = 0; i < c.split.points.size(); ++i) c.pos[i] = split_position(v, c.split.points[i], q, c.label);
}

}  // namespace

std::array<Sample3, 4> kuhn_tet(const Sample3& c, int t) {
  static const int kPerm[6][2] = {{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}};
  std::array<Sample3, 4> q{c, c, c, {c[0] + 1, c[1] + 1, c[2] + 1}};
  q[1][size_t(kPerm[t][0])] += 1;
  q[2] = q[1];
  q[2][size_t(kPerm[t][1])] += 1;
  return q;
}

std::array<std::array<Sample3, 4>, 6> kuhn_tets(const Sample3& c) {
  std::array<std::array<Sample3, 4>, 6> out;
  for (int t = 0; t < 6; ++t) out[size_t(t)] = kuhn_tet(c, t);
  return out;
}

double abs_volume6(const Pos3& a, const Pos3& b, const Pos3& c, const Pos3& d) {
  const auto p = [](const Pos3& x) { return Vec3{x[0], x[1], x[2]}; };
  return std::abs(orient6(p(a), p(b), p(c), p(d)));
}

// When moved cut points (--smooth-labels, component biases) twist a prism, the pieces overlap
// (their volumes add up to more than the tet's) and the tet is coned instead.
PlacedCut cut_kuhn_tet(const LabelVolume& v, const std::array<Sample3, 4>& q) {
  PlacedCut c;
  std::array<uint64_t, 4> key{};
  for (size_t i = 0; i < 4; ++i) c.label[i] = v.at(q[i][0], q[i][1], q[i][2]), key[i] = sample_index(v, q[i]);
  c.split = split_kuhn_tet(c.label, key);
  place(v, q, c);
  if (c.split.pieces.size() == 1 || !v.moved_crossings()) return c;
  const auto& pos = c.pos;
  const double whole = abs_volume6(pos[0], pos[1], pos[2], pos[3]);
  double sum = 0;
  for (const auto& pc : c.split.pieces) sum += abs_volume6(pos[pc.p[0]], pos[pc.p[1]], pos[pc.p[2]], pos[pc.p[3]]);
  if (sum > whole * (1 + 1e-9)) c.split = split_kuhn_tet(c.label, key, true), place(v, q, c), c.coned = true;
  return c;
}

}  // namespace ivmesh
