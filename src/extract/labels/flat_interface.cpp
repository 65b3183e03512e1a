#include "extract/labels/flat_interface.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/vec3.hpp"
#include "extract/labels/coarse_cell.hpp"
#include "extract/labels/kuhn_cut.hpp"

namespace ivmesh {

namespace {

using P3 = std::array<int64_t, 3>;

// The forward Kuhn edges from a sample: every offset in {0, 1}³ but 0.
constexpr int kForward[7][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};

class CellTest {
 public:
  CellTest(const LabelVolume& v, int l, const P3& c, uint16_t a, uint16_t b, double tol)
      : v_(v), s_(int64_t(1) << l), lo_{c[0] * s_, c[1] * s_, c[2] * s_}, a_(a), b_(b), tol_(tol) {}

  bool samples_fit() const;
  bool connected(uint16_t label) const;
  bool tet_fits(const CellTet& q) const;

 private:
  size_t index(const P3& p) const { return v_.index(p[0], p[1], p[2]); }
  double d(size_t x) const {
    if (v_.smoothed.empty()) return v_.label[x] == a_ ? 1.0 + v_.bias(x) : -1.0 - v_.bias(x);
    return v_.smoothed[0].value(x, a_) - v_.smoothed[0].value(x, b_);
  }
  bool in_cell(const P3& p) const {
    for (int k = 0; k < 3; ++k)
      if (p[size_t(k)] < lo_[size_t(k)] || p[size_t(k)] > lo_[size_t(k)] + s_) return false;
    return true;
  }

  const LabelVolume& v_;
  int64_t s_;
  P3 lo_;
  uint16_t a_, b_;
  double tol_;
};

// Every sample's indicator difference has its label's sign.
bool CellTest::samples_fit() const {
  for (int64_t k = 0; k <= s_; ++k)
    for (int64_t j = 0; j <= s_; ++j)
      for (int64_t i = 0; i <= s_; ++i) {
        const size_t x = index({lo_[0] + i, lo_[1] + j, lo_[2] + k});
        if ((v_.label[x] == a_) != (d(x) > 0)) return false;
      }
  return true;
}

bool CellTest::connected(uint16_t label) const {
  const int64_t n = s_ + 1;
  std::vector<uint8_t> seen(size_t(n * n * n), 0);
  const auto local = [&](const P3& p) { return size_t((p[0] - lo_[0]) + n * ((p[1] - lo_[1]) + n * (p[2] - lo_[2]))); };
  std::vector<P3> stack;
  size_t total = 0, reached = 0;
  for (int64_t k = 0; k <= s_; ++k)
    for (int64_t j = 0; j <= s_; ++j)
      for (int64_t i = 0; i <= s_; ++i) {
        const P3 p{lo_[0] + i, lo_[1] + j, lo_[2] + k};
        if (v_.label[index(p)] != label) continue;
        ++total;
        if (stack.empty() && reached == 0) stack.push_back(p), seen[local(p)] = 1, reached = 1;
      }
  while (!stack.empty()) {
    const P3 p = stack.back();
    stack.pop_back();
    for (const auto& o : kForward)
      for (int sign : {1, -1}) {
        const P3 q{p[0] + sign * o[0], p[1] + sign * o[1], p[2] + sign * o[2]};
        if (!in_cell(q) || seen[local(q)] || v_.label[index(q)] != label) continue;
        seen[local(q)] = 1, ++reached, stack.push_back(q);
      }
  }
  return reached == total;
}

// The samples and fine cut points inside coarse tet q against its linear d_c.
bool CellTest::tet_fits(const CellTet& q) const {
  Vec3 x[4];
  double dv[4];
  for (int i = 0; i < 4; ++i) x[i] = Vec3(double(q[size_t(i)][0]), double(q[size_t(i)][1]), double(q[size_t(i)][2])), dv[i] = d(index(q[size_t(i)]));
  const Vec3 e1 = x[1] - x[0], e2 = x[2] - x[0], e3 = x[3] - x[0];
  const Vec3 n1 = cross(e2, e3), n2 = cross(e3, e1), n3 = cross(e1, e2);
  const double det = dot(e1, n1);
  const Vec3 grad = ((dv[1] - dv[0]) * n1 + (dv[2] - dv[0]) * n2 + (dv[3] - dv[0]) * n3) * (1 / det);
  const double g = norm(grad);
  // d_c at p, or NaN when p is outside the tet.
  const auto at = [&](const Vec3& p) {
    const Vec3 r = p - x[0];
    const double l1 = dot(r, n1) / det, l2 = dot(r, n2) / det, l3 = dot(r, n3) / det, l0 = 1 - l1 - l2 - l3;
    constexpr double eps = -1e-9;
    if (l0 < eps || l1 < eps || l2 < eps || l3 < eps) return std::nan("");
    return l0 * dv[0] + l1 * dv[1] + l2 * dv[2] + l3 * dv[3];
  };
  P3 bmin = q[0], bmax = q[0];
  for (const auto& p : q)
    for (int k = 0; k < 3; ++k) bmin[size_t(k)] = std::min(bmin[size_t(k)], p[size_t(k)]), bmax[size_t(k)] = std::max(bmax[size_t(k)], p[size_t(k)]);
  for (int k = 0; k < 3; ++k) bmin[size_t(k)] = std::max(bmin[size_t(k)] - 1, lo_[size_t(k)]);  // edges from below reach in
  for (int64_t k = bmin[2]; k <= bmax[2]; ++k)
    for (int64_t j = bmin[1]; j <= bmax[1]; ++j)
      for (int64_t i = bmin[0]; i <= bmax[0]; ++i) {
        const P3 u{i, j, k};
        const size_t xu = index(u);
        const double du = at(Vec3(double(i), double(j), double(k)));
        if (du == du && (v_.label[xu] == a_ ? du < 0 : du > 0)) return false;  // the sample on the wrong side
        if (std::isinf(tol_)) continue;  // --min-size: no distance bound, the side test alone
        for (const auto& o : kForward) {
          const P3 w{i + o[0], j + o[1], k + o[2]};
          if (!in_cell(w) || v_.label[index(w)] == v_.label[xu]) continue;
          const double t = v_.crossing(xu, index(w));
          const double dc = at(Vec3(i + t * o[0], j + t * o[1], k + t * o[2]));
          if (dc == dc && !(std::abs(dc) <= tol_ * g)) return false;
        }
      }
  return true;
}

}  // namespace

bool two_label_samples_fit(const LabelVolume& v, int l, const std::array<int64_t, 3>& c, uint16_t a, uint16_t b) {
  const CellTest t(v, l, c, a, b, 0);
  return t.samples_fit() && t.connected(a) && t.connected(b);
}

bool coarse_cut_within(const LabelVolume& v, const LabelOctree* tree, int l, const std::array<int64_t, 3>& c, uint16_t a,
                       uint16_t b, double tol) {
  const CellTest t(v, l, c, a, b, tol);
  bool fits = true;
  for_each_coarse_tet(tree, l, c, [&](const CellTet& q) { fits = fits && t.tet_fits(q); });
  return fits;
}

}  // namespace ivmesh

namespace ivmesh {

namespace {

double label_volume(const LabelVolume& v, const std::array<Sample3, 4>& q, uint16_t a) {
  const PlacedCut cut = cut_kuhn_tet(v, q);
  double vol = 0;
  for (const auto& pc : cut.split.pieces)
    if (pc.label == a) vol += abs_volume6(cut.pos[pc.p[0]], cut.pos[pc.p[1]], cut.pos[pc.p[2]], cut.pos[pc.p[3]]) / 6;
  return vol;
}

}  // namespace

double coarse_volume_change(const LabelVolume& v, const LabelOctree& tree, int l, const std::array<int64_t, 3>& c, uint16_t a) {
  double change = 0;
  for_each_coarse_tet(&tree, l, c, [&](const CellTet& q) { change += label_volume(v, q, a); });
  const int64_t s = int64_t(1) << l;
  for (int64_t k = 0; k < s; ++k)
    for (int64_t j = 0; j < s; ++j)
      for (int64_t i = 0; i < s; ++i)
        for (const auto& q : kuhn_tets({c[0] * s + i, c[1] * s + j, c[2] * s + k})) change -= label_volume(v, q, a);
  return change;
}

}  // namespace ivmesh
