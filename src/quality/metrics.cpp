#include "quality/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace ivmesh {
namespace {

constexpr double kPi = 3.14159265358979323846;

double signed_pow23(double v) { return v >= 0 ? std::cbrt(v * v) : -std::cbrt(v * v); }

}  // namespace

double tet_signed_volume(Vec3 a, Vec3 b, Vec3 c, Vec3 d) { return orient6(a, b, c, d) / 6.0; }

double tet_edge_ratio(Vec3 a, Vec3 b, Vec3 c, Vec3 d) { return tet_quality(a, b, c, d).edge_ratio; }
double tet_joe_liu(Vec3 a, Vec3 b, Vec3 c, Vec3 d) { return tet_quality(a, b, c, d).joe_liu; }
double tet_radius_ratio(Vec3 a, Vec3 b, Vec3 c, Vec3 d) { return tet_quality(a, b, c, d).radius_ratio; }
std::array<double, 2> tet_dihedral_range(Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  const TetQuality q = tet_quality(a, b, c, d);
  return {q.min_dihedral, q.max_dihedral};
}

TetQuality tet_quality(Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  TetQuality q;
  const Vec3 u = b - a, v = c - a, w = d - a, bc = c - b, bd = d - b, cd = d - c;
  const double l2[6] = {norm2(u), norm2(v), norm2(w), norm2(bc), norm2(bd), norm2(cd)};
  double lmin2 = l2[0], lmax2 = l2[0], lsum2 = 0;
  for (double x : l2) {
    lmin2 = std::min(lmin2, x);
    lmax2 = std::max(lmax2, x);
    lsum2 += x;
  }
  // Face normals, all pointing into the tet for positive orientation (all out when inverted):
  // n[i] is the normal of the face opposite vertex i. Every pair of faces meets at one edge, and
  // the interior dihedral there is the angle θ with cos θ = −n_i·n_j / (|n_i||n_j|), whatever the
  // orientation.
  const Vec3 n[4] = {-1.0 * cross(bc, bd), cross(v, w), cross(w, u), cross(u, v)};
  double len[4];
  for (int i = 0; i < 4; ++i) len[i] = norm(n[i]);
  double cmin = 2, cmax = -2;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const double l = len[i] * len[j];
      const double cs = l > 0 ? std::clamp(-dot(n[i], n[j]) / l, -1.0, 1.0) : 1.0;
      cmin = std::min(cmin, cs);
      cmax = std::max(cmax, cs);
    }
  const double v6 = dot(n[3], w);
  q.volume = v6 / 6.0;
  q.max_edge = std::sqrt(lmax2);
  q.edge_ratio = lmin2 > 0 ? std::sqrt(lmax2 / lmin2) : std::numeric_limits<double>::infinity();
  q.joe_liu = lsum2 > 0 ? 12.0 * signed_pow23(3.0 * q.volume) / lsum2 : 0.0;
  q.min_dihedral = std::acos(cmax) * 180.0 / kPi;
  q.max_dihedral = std::acos(cmin) * 180.0 / kPi;
  // r_in = 3|V| / area; r_circ = |l_u² (v×w) + l_v² (w×u) + l_w² (u×v)| / (2 |det(u, v, w)|).
  const double area = 0.5 * (len[0] + len[1] + len[2] + len[3]);
  const Vec3 num = l2[0] * n[1] + l2[1] * n[2] + l2[2] * n[3];
  const double av6 = std::fabs(v6);
  if (av6 > 0 && area > 0) {
    const double r_in = 3.0 * (av6 / 6.0) / area;
    const double r_circ = norm(num) / (2.0 * av6);
    const double rr = r_circ > 0 ? 3.0 * r_in / r_circ : 0.0;
    q.radius_ratio = v6 < 0 ? -rr : rr;
  }
  return q;
}

double hex_corner_jacobian(const std::array<Vec3, 8>& p, int i) {
  const Vec3 o = p[size_t(i)];
  return dot(cross(p[size_t(kHexCornerNeighbors[i][0])] - o, p[size_t(kHexCornerNeighbors[i][1])] - o),
             p[size_t(kHexCornerNeighbors[i][2])] - o);
}

double hex_scaled_jacobian(const std::array<Vec3, 8>& p) { return hex_quality(p).scaled_jacobian; }
double hex_volume(const std::array<Vec3, 8>& p) { return hex_quality(p).volume; }

HexQuality hex_quality(const std::array<Vec3, 8>& p) {
  HexQuality q;
  q.scaled_jacobian = std::numeric_limits<double>::infinity();
  q.min_corner_det = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 8; ++i) {
    const Vec3 o = p[size_t(i)];
    const Vec3 e1 = p[size_t(kHexCornerNeighbors[i][0])] - o, e2 = p[size_t(kHexCornerNeighbors[i][1])] - o,
               e3 = p[size_t(kHexCornerNeighbors[i][2])] - o;
    const double det = dot(cross(e1, e2), e3);
    const double l = norm(e1) * norm(e2) * norm(e3);
    const double sj = l > 0 ? det / l : 0.0;
    q.scaled_jacobian = std::min(q.scaled_jacobian, sj);
    q.min_corner_det = std::min(q.min_corner_det, det);
  }
  double lmin2 = std::numeric_limits<double>::infinity(), lmax2 = 0;
  for (const auto& e : kHexEdges) {
    const double l2 = norm2(p[size_t(e[1])] - p[size_t(e[0])]);
    lmin2 = std::min(lmin2, l2);
    lmax2 = std::max(lmax2, l2);
  }
  q.max_edge = std::sqrt(lmax2);
  q.edge_ratio = lmin2 > 0 ? std::sqrt(lmax2 / lmin2) : std::numeric_limits<double>::infinity();
  // Trilinear map x(r,s,t) over [0,1]³ with corner (r,s,t) ∈ {0,1}³ at VTK index:
  // bottom (t=0): (0,0)→0, (1,0)→1, (1,1)→2, (0,1)→3; top (t=1) the same +4.
  static constexpr int idx[2][2][2] = {{{0, 4}, {3, 7}}, {{1, 5}, {2, 6}}};  // [r][s][t]
  const double g[2] = {0.5 - 0.5 / std::sqrt(3.0), 0.5 + 0.5 / std::sqrt(3.0)};
  double vol = 0;
  for (double r : g)
    for (double s : g)
      for (double t : g) {
        Vec3 dr, ds, dt;
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b) {
            const double wst = (a ? s : 1 - s) * (b ? t : 1 - t);
            dr = dr + wst * (p[size_t(idx[1][a][b])] - p[size_t(idx[0][a][b])]);
            const double wrt = (a ? r : 1 - r) * (b ? t : 1 - t);
            ds = ds + wrt * (p[size_t(idx[a][1][b])] - p[size_t(idx[a][0][b])]);
            const double wrs = (a ? r : 1 - r) * (b ? s : 1 - s);
            dt = dt + wrs * (p[size_t(idx[a][b][1])] - p[size_t(idx[a][b][0])]);
          }
        vol += dot(cross(dr, ds), dt);
      }
  q.volume = vol / 8.0;
  return q;
}

}  // namespace ivmesh
