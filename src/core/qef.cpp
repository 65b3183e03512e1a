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

Vec3 Qef::solve(double truncation) const {
  const Vec3 c = mass_point();
  if (count == 0) return c;
  double w[3], v[3][3];
  eigen_sym3(ata, w, v);
  // Singular values of A are sqrt of AᵀA's eigenvalues.
  double smax = 0;
  for (double e : w) smax = std::max(smax, std::sqrt(std::max(e, 0.0)));
  if (smax <= 0) return c;
  // r = Aᵀb − AᵀA c, x = c + V diag(1/w) Vᵀ r over the kept eigenvalues.
  const double r[3] = {atb[0] - (ata[0] * c.x + ata[1] * c.y + ata[2] * c.z),
                       atb[1] - (ata[1] * c.x + ata[3] * c.y + ata[4] * c.z),
                       atb[2] - (ata[2] * c.x + ata[4] * c.y + ata[5] * c.z)};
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

}  // namespace ivmesh
