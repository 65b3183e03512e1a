#include "quality/objective.hpp"

#include <algorithm>
#include <cmath>

#include "quality/metrics.hpp"
#include "quality/star.hpp"

namespace ivmesh {
namespace {

constexpr double kRegularSine = 0.94280904158206336;  // sin(acos(1/3)) = 2√2/3

}  // namespace

Frame::Frame(const Volume& vol) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[r][c] = vol.direction[size_t(r)][size_t(c)] * vol.spacing[size_t(c)];
  sign = vol.transform_determinant() < 0 ? -1.0 : 1.0;
}

namespace {

// tet_objective, and when ratio2 is given the tet's squared edge ratio there.
double objective(const Frame& f, Vec3 a, Vec3 b, Vec3 c, Vec3 d, double* ratio2) {
  a = f.apply(a), b = f.apply(b), c = f.apply(c), d = f.apply(d);
  const Vec3 ab = b - a, ac = c - a, ad = d - a, bc = c - b, bd = d - b, cd = d - c;
  const double v6 = f.sign * dot(cross(ab, ac), ad);
  // Twice the face areas, face i opposite vertex i; the edge (i, j) lies on the faces k, l ≠ i, j,
  // and its dihedral sine is v6 · |e| / (|n_k| |n_l|).
  const double n0 = norm(cross(bc, bd)), n1 = norm(cross(ac, ad)), n2 = norm(cross(ab, ad)), n3 = norm(cross(ab, ac));
  const double l[6] = {norm2(ab), norm2(ac), norm2(ad), norm2(bc), norm2(bd), norm2(cd)};
  const double s[6] = {std::sqrt(l[0]) / (n2 * n3), std::sqrt(l[1]) / (n1 * n3), std::sqrt(l[2]) / (n1 * n2),
                       std::sqrt(l[3]) / (n0 * n3), std::sqrt(l[4]) / (n0 * n2), std::sqrt(l[5]) / (n0 * n1)};
  const double sum = l[0] + l[1] + l[2] + l[3] + l[4] + l[5];
  const double lo = *std::min_element(l, l + 6), hi = *std::max_element(l, l + 6);
  if (ratio2) *ratio2 = lo > 0 ? hi / lo : 1e300;  // as tet_edge_ratio2
  if (!(n0 * n1 * n2 * n3 > 0) || !(sum > 0)) return v6 > 0 ? 0.0 : std::min(v6, 0.0);
  const double min_sine = v6 * *std::min_element(s, s + 6) / kRegularSine;
  if (v6 <= 0) return std::max(-1.0, min_sine);
  // Joe-Liu 12 (3V)^{2/3} / Σl² (3V = v6/2), its cube root taken only when it is the smaller.
  const double jl_cubed = 1728.0 * 0.25 * v6 * v6 / (sum * sum * sum);
  const double q = min_sine * min_sine * min_sine <= jl_cubed ? min_sine : std::cbrt(jl_cubed);
  if (!(f.ratio_weight > 0)) return q;
  return std::min(q, f.ratio_weight * std::sqrt(lo / hi));
}

}  // namespace

double tet_objective(const Frame& f, Vec3 a, Vec3 b, Vec3 c, Vec3 d) { return objective(f, a, b, c, d, nullptr); }

double tet_objective(const Frame& f, const Mesh& m, size_t t) {
  const uint32_t* q = &m.tets[4 * t];
  return objective(f, vpos(m, q[0]), vpos(m, q[1]), vpos(m, q[2]), vpos(m, q[3]), nullptr);
}

double tet_objective(const Frame& f, const Mesh& m, size_t t, double& ratio2) {
  const uint32_t* q = &m.tets[4 * t];
  return objective(f, vpos(m, q[0]), vpos(m, q[1]), vpos(m, q[2]), vpos(m, q[3]), &ratio2);
}

double hex_corner_quality(const std::array<Vec3, 8>& p, double sign) {
  double q = 1e300;
  for (int i = 0; i < 8; ++i) {
    const Vec3 o = p[size_t(i)], e1 = p[size_t(kHexCornerNeighbors[i][0])] - o,
               e2 = p[size_t(kHexCornerNeighbors[i][1])] - o, e3 = p[size_t(kHexCornerNeighbors[i][2])] - o;
    const double l = std::sqrt(norm2(e1) * norm2(e2) * norm2(e3));
    q = std::min(q, l > 0 ? sign * dot(cross(e1, e2), e3) / l : 0.0);
  }
  return q;
}

double hex_objective(const std::array<Vec3, 8>& p, double sign) {
  const double q = hex_corner_quality(p, sign);
  // The central tets (1, 3, 4, 6) and (0, 5, 2, 7) of the two 5-tet splits, scaled to 1 for the cube.
  double central = 1e300;
  for (const auto& t : {std::array<int, 4>{1, 3, 4, 6}, std::array<int, 4>{0, 5, 2, 7}}) {
    const Vec3 o = p[size_t(t[0])], e1 = p[size_t(t[1])] - o, e2 = p[size_t(t[2])] - o, e3 = p[size_t(t[3])] - o;
    const double l = std::sqrt(norm2(e1) * norm2(e2) * norm2(e3));
    central = std::min(central, l > 0 ? sign * dot(cross(e1, e2), e3) / l * std::sqrt(2.0) : 0.0);
  }
  // An inverted corner ranks below everything else (below −1), so no move trades a corner for a
  // central tet.
  if (q <= 0) return q - 1;
  return central > 0 ? q : std::max(central, -1.0);
}

double hex_objective(const Frame& f, const Mesh& m, size_t h) {
  std::array<Vec3, 8> p;
  for (int i = 0; i < 8; ++i) p[size_t(i)] = f.apply(vpos(m, m.hexes[8 * h + size_t(i)]));
  return hex_objective(p, f.sign);
}

double tet_edge_ratio2(const Frame& f, const Mesh& m, size_t t) {
  const uint32_t* q = &m.tets[4 * t];
  return tet_edge_ratio2(f, vpos(m, q[0]), vpos(m, q[1]), vpos(m, q[2]), vpos(m, q[3]));
}

double tet_edge_ratio2(const Frame& f, Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  const Vec3 p[4] = {f.apply(a), f.apply(b), f.apply(c), f.apply(d)};
  double lo = 1e300, hi = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const double l = norm2(p[j] - p[i]);
      lo = std::min(lo, l), hi = std::max(hi, l);
    }
  return lo > 0 ? hi / lo : 1e300;
}

}  // namespace ivmesh
