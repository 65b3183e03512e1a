#include "core/qef.hpp"

#include <algorithm>
#include <cmath>

namespace ivmesh {

void Qef::add(Vec3 p, Vec3 n) {
  ata[0] += n.x * n.x;
  ata[1] += n.x * n.y;
  ata[2] += n.x * n.z;
  ata[3] += n.y * n.y;
  ata[4] += n.y * n.z;
  ata[5] += n.z * n.z;
  const double d = dot(n, p);
  atb[0] += n.x * d;
  atb[1] += n.y * d;
  atb[2] += n.z * d;
  btb += d * d;
  mass[0] += p.x;
  mass[1] += p.y;
  mass[2] += p.z;
  ++count;
}

void Qef::merge(const Qef& o) {
  for (int i = 0; i < 6; ++i) ata[i] += o.ata[i];
  for (int i = 0; i < 3; ++i) atb[i] += o.atb[i], mass[i] += o.mass[i];
  btb += o.btb;
  count += o.count;
}

Vec3 Qef::mass_point() const {
  if (count == 0) return {};
  return {mass[0] / count, mass[1] / count, mass[2] / count};
}

void eigen_sym3(const double s[6], double w[3], double v[3][3]) {
  double a[3][3] = {{s[0], s[1], s[2]}, {s[1], s[3], s[4]}, {s[2], s[4], s[5]}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v[i][j] = i == j ? 1.0 : 0.0;
  for (int sweep = 0; sweep < 12; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    if (off < 1e-30) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (std::abs(a[p][q]) < 1e-300) continue;
        const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), sn = t * c;
        for (int k = 0; k < 3; ++k) {  // a = Jᵀ a J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - sn * akq;
          a[k][q] = sn * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - sn * aqk;
          a[q][k] = sn * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - sn * vkq;
          v[k][q] = sn * vkp + c * vkq;
        }
      }
  }
  for (int i = 0; i < 3; ++i) w[i] = a[i][i];
}

namespace {

// x = c + M⁺ (Aᵀb − M c) over the eigenvalues of M kept by the truncation (M = AᵀA, possibly with
// the rows and columns of fixed coordinates zeroed, so those coordinates stay at c's).
Vec3 solve_about(const double m[6], const double atb[3], Vec3 c, double truncation) {
  double w[3], v[3][3];
  eigen_sym3(m, w, v);
  double smax = 0;  // singular values of A are sqrt of AᵀA's eigenvalues
  for (double e : w) smax = std::max(smax, std::sqrt(std::max(e, 0.0)));
  if (smax <= 0) return c;
  const double r[3] = {atb[0] - (m[0] * c.x + m[1] * c.y + m[2] * c.z), atb[1] - (m[1] * c.x + m[3] * c.y + m[4] * c.z),
                       atb[2] - (m[2] * c.x + m[4] * c.y + m[5] * c.z)};
  Vec3 x = c;
  for (int k = 0; k < 3; ++k) {
    const double sv = std::sqrt(std::max(w[k], 0.0));
    if (sv < truncation * smax) continue;
    const double proj = (v[0][k] * r[0] + v[1][k] * r[1] + v[2][k] * r[2]) / w[k];
    x.x += v[0][k] * proj;
    x.y += v[1][k] * proj;
    x.z += v[2][k] * proj;
  }
  return x;
}

}  // namespace

double Qef::error(Vec3 x) const {
  const double mx[3] = {ata[0] * x.x + ata[1] * x.y + ata[2] * x.z, ata[1] * x.x + ata[3] * x.y + ata[4] * x.z,
                        ata[2] * x.x + ata[4] * x.y + ata[5] * x.z};
  return x.x * mx[0] + x.y * mx[1] + x.z * mx[2] - 2 * (x.x * atb[0] + x.y * atb[1] + x.z * atb[2]) + btb;
}

Vec3 Qef::solve(double truncation) const {
  const Vec3 c = mass_point();
  if (count == 0) return c;
  return solve_about(ata, atb, c, truncation);
}

Vec3 Qef::solve_in_box(Vec3 lo, Vec3 hi, double truncation) const {
  const Vec3 c = mass_point();
  if (count == 0) return c;
  auto inside = [&](Vec3 x) {
    for (int a = 0; a < 3; ++a)
      if (!(x[a] >= lo[a] && x[a] <= hi[a])) return false;
    return true;
  };
  const Vec3 free = solve_about(ata, atb, c, truncation);
  if (inside(free)) return free;
  // The constrained minimum lies on the box's boundary: try every face, edge and corner (each
  // coordinate free, at lo or at hi), the same truncated solve on the free coordinates, and keep
  // the feasible candidate of least error (first in this order on ties).
  Vec3 best = c;
  double best_e = 1e300;
  for (int code = 1; code < 27; ++code) {  // base-3 digit per axis: 0 free, 1 lo, 2 hi
    int d[3] = {code % 3, (code / 3) % 3, code / 9};
    Vec3 x0 = c;
    double m[6] = {ata[0], ata[1], ata[2], ata[3], ata[4], ata[5]};
    double b[3] = {atb[0], atb[1], atb[2]};
    for (int a = 0; a < 3; ++a) {
      if (d[a] == 0) continue;
      x0[a] = d[a] == 1 ? lo[a] : hi[a];
    }
    // Fold the fixed coordinates into the right-hand side, then zero their rows and columns.
    static const int idx[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
    for (int a = 0; a < 3; ++a)
      if (d[a] != 0)
        for (int f = 0; f < 3; ++f)
          if (d[f] == 0) b[f] -= m[idx[f][a]] * x0[a];
    for (int a = 0; a < 3; ++a)
      if (d[a] != 0) {
        for (int f = 0; f < 3; ++f) m[idx[a][f]] = 0;
        b[a] = 0;
      }
    Vec3 x = solve_about(m, b, x0, truncation);
    for (int a = 0; a < 3; ++a)
      if (d[a] != 0) x[a] = x0[a];
    if (!inside(x)) continue;
    const double e = error(x);
    if (e < best_e) best_e = e, best = x;
  }
  return best;
}

}  // namespace ivmesh
