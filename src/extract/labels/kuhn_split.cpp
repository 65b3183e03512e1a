#include "extract/labels/kuhn_split.hpp"

#include <algorithm>

namespace ivmesh {

namespace {

constexpr uint64_t kNone = ~uint64_t(0);

class Splitter {
 public:
  Splitter(const std::array<uint16_t, 4>& label, const std::array<uint64_t, 4>& key, bool coned)
      : label_(label), key_(key), force_cone_(coned) {}

  KuhnSplit run();

 private:
  uint8_t corner(int a) { return add({SplitPoint::corner, {uint8_t(a), 0, 0}}); }
  uint8_t mid(int a, int b) { return add({SplitPoint::edge, {uint8_t(std::min(a, b)), uint8_t(std::max(a, b)), 0}}); }
  uint8_t add(const SplitPoint& p);
  using Order = std::array<uint64_t, 3>;
  // The global order of a point: its corners' keys, sorted (the same in every tet sharing it).
  Order order(uint8_t p) const;
  // Quad q0 q1 q2 q3 (cyclic) as two triangles, split through its smallest vertex.
  std::array<std::array<uint8_t, 3>, 2> quad(const std::array<uint8_t, 4>& q) const;
  void prism(std::array<uint8_t, 3> p, std::array<uint8_t, 3> q, uint16_t l);
  void one_off(int odd);
  void two_two(int a, int b, int c, int d);
  void piece(uint8_t a, uint8_t b, uint8_t c, uint8_t d, uint16_t l) { out_.pieces.push_back({{a, b, c, d}, l}); }
  void coned();
  void face_triangles(int a, int b, int c, uint8_t centre);

  std::array<uint16_t, 4> label_;
  std::array<uint64_t, 4> key_;
  bool force_cone_;
  KuhnSplit out_;
};

uint8_t Splitter::add(const SplitPoint& p) {
  for (size_t i = 0; i < out_.points.size(); ++i) {
    const auto& q = out_.points[i];
    if (q.kind == p.kind && q.v == p.v && p.kind != SplitPoint::centre) return uint8_t(i);
  }
  out_.points.push_back(p);
  return uint8_t(out_.points.size() - 1);
}

Splitter::Order Splitter::order(uint8_t p) const {
  const SplitPoint& s = out_.points[p];
  const int n = s.kind == SplitPoint::corner ? 1 : s.kind == SplitPoint::edge ? 2 : 3;
  Order o{kNone, kNone, kNone};
  for (int i = 0; i < n; ++i) o[size_t(i)] = key_[s.v[size_t(i)]];
  std::sort(o.begin(), o.begin() + n);
  return o;
}

std::array<std::array<uint8_t, 3>, 2> Splitter::quad(const std::array<uint8_t, 4>& q) const {
  int m = 0;
  for (int i = 1; i < 4; ++i)
    if (order(q[size_t(i)]) < order(q[size_t(m)])) m = i;
  if (m % 2 == 0) return {{{q[0], q[1], q[2]}, {q[0], q[2], q[3]}}};
  return {{{q[0], q[1], q[3]}, {q[1], q[2], q[3]}}};
}

// A prism p0 p1 p2 / q0 q1 q2 (edges pi–qi, quads pi pj qj qi) as three tets whose quad diagonals
// are those of quad(): start from its smallest vertex, cut off one tet, split the pyramid left.
void Splitter::prism(std::array<uint8_t, 3> p, std::array<uint8_t, 3> q, uint16_t l) {
  int m = 0;
  const uint8_t all[6] = {p[0], p[1], p[2], q[0], q[1], q[2]};
  for (int i = 1; i < 6; ++i)
    if (order(all[i]) < order(all[m])) m = i;
  if (m >= 3) std::swap(p, q), m -= 3;
  p = {p[size_t(m)], p[size_t((m + 1) % 3)], p[size_t((m + 2) % 3)]};
  q = {q[size_t(m)], q[size_t((m + 1) % 3)], q[size_t((m + 2) % 3)]};
  piece(p[0], q[0], q[1], q[2], l);
  const auto t = quad({p[1], p[2], q[2], q[1]});
  piece(p[0], t[0][0], t[0][1], t[0][2], l);
  piece(p[0], t[1][0], t[1][1], t[1][2], l);
}

// Labels 3+1: the odd corner's tet cut at its edges' midpoints, the rest a prism.
void Splitter::one_off(int d) {
  int o[3], n = 0;
  for (int i = 0; i < 4; ++i)
    if (i != d) o[n++] = i;
  const uint8_t m0 = mid(d, o[0]), m1 = mid(d, o[1]), m2 = mid(d, o[2]);
  piece(corner(d), m0, m1, m2, label_[size_t(d)]);
  prism({corner(o[0]), corner(o[1]), corner(o[2])}, {m0, m1, m2}, label_[size_t(o[0])]);
}

// Labels 2+2 (a, b against c, d): two prisms on the quad of the four mixed edges' midpoints.
void Splitter::two_two(int a, int b, int c, int d) {
  const uint8_t ac = mid(a, c), ad = mid(a, d), bc = mid(b, c), bd = mid(b, d);
  prism({corner(a), ac, ad}, {corner(b), bc, bd}, label_[size_t(a)]);
  prism({corner(c), ac, bc}, {corner(d), ad, bd}, label_[size_t(c)]);
}

// The face rule on face (a, b, c), each sub-triangle coned to `centre` with its corner's label.
// One label: the triangle; two: the odd corner's triangle at the midpoints and the quad left (as
// the prisms cut it); three: six triangles around the centroid.
void Splitter::face_triangles(int a, int b, int c, uint8_t centre) {
  const int f[3] = {a, b, c};
  const uint16_t la = label_[size_t(a)], lb = label_[size_t(b)], lc = label_[size_t(c)];
  if (la == lb && lb == lc) return piece(corner(a), corner(b), corner(c), centre, la);
  if (la != lb && lb != lc && la != lc) {
    const uint8_t fc = add({SplitPoint::face, {uint8_t(std::min({a, b, c})), uint8_t(a + b + c - std::min({a, b, c}) - std::max({a, b, c})), uint8_t(std::max({a, b, c}))}});
    for (int i = 0; i < 3; ++i) {
      const int u = f[i], w = f[(i + 1) % 3];
      const uint8_t m = mid(u, w);
      piece(corner(u), m, fc, centre, label_[size_t(u)]);
      piece(m, corner(w), fc, centre, label_[size_t(w)]);
    }
    return;
  }
  const int odd = la == lb ? c : la == lc ? b : a;
  int x = -1, y = -1;
  for (int i = 0; i < 3; ++i)
    if (f[i] != odd) (x < 0 ? x : y) = f[i];
  const uint8_t mx = mid(odd, x), my = mid(odd, y);
  piece(corner(odd), mx, my, centre, label_[size_t(odd)]);
  for (const auto& t : quad({corner(x), corner(y), my, mx})) piece(t[0], t[1], t[2], centre, label_[size_t(x)]);
}

void Splitter::coned() {
  const uint8_t centre = add({SplitPoint::centre, {0, 0, 0}});
  face_triangles(0, 1, 2, centre);
  face_triangles(0, 1, 3, centre);
  face_triangles(0, 2, 3, centre);
  face_triangles(1, 2, 3, centre);
}

KuhnSplit Splitter::run() {
  for (int i = 0; i < 4; ++i) corner(i);
  int distinct = 0, same0 = 0;
  for (int i = 0; i < 4; ++i) {
    bool seen = false;
    for (int j = 0; j < i; ++j) seen = seen || label_[size_t(j)] == label_[size_t(i)];
    distinct += seen ? 0 : 1;
    same0 += i > 0 && label_[size_t(i)] == label_[0];
  }
  if (distinct == 1) {
    piece(0, 1, 2, 3, label_[0]);
  } else if (distinct > 2 || force_cone_) {
    coned();
  } else if (same0 == 0) {
    one_off(0);
  } else if (same0 == 2) {
    for (int i = 1; i < 4; ++i)
      if (label_[size_t(i)] != label_[0]) one_off(i);
  } else {
    int b = 1;
    while (label_[size_t(b)] != label_[0]) ++b;
    int o[2], n = 0;
    for (int i = 1; i < 4; ++i)
      if (i != b) o[n++] = i;
    two_two(0, b, o[0], o[1]);
  }
  return std::move(out_);
}

}  // namespace

KuhnSplit split_kuhn_tet(const std::array<uint16_t, 4>& label, const std::array<uint64_t, 4>& key, bool coned) {
  return Splitter(label, key, coned).run();
}

}  // namespace ivmesh
