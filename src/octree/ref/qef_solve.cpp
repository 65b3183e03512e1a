#include "octree/ref/qef_solve.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "octree/ref/qef_leaf.hpp"

namespace ivmesh::ref {

namespace {

// Cyclic Jacobi: a = V diag(w) Vᵀ (columns of V eigenvectors). Same steps as shaders/qef_solve.comp.
void jacobi3(const double* s, double w[3], double v[3][3]) {
  double a[3][3] = {{s[0], s[1], s[2]}, {s[1], s[3], s[4]}, {s[2], s[4], s[5]}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v[i][j] = i == j ? 1.0 : 0.0;
  for (int sweep = 0; sweep < 12; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    if (off < 1e-30) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (std::fabs(a[p][q]) < 1e-300) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t = (theta >= 0.0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), sn = t * c;
        for (int k = 0; k < 3; ++k) {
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

}  // namespace

void qef_solve_one(const double* q, double size, const double sp[3], double out[3]) {
  const double eps = 1e-4 * size;
  const double cnt = q[13];
  double x[3] = {0.0, 0.0, 0.0};
  bool inside = false;
  double m[3] = {0.0, 0.0, 0.0};
  if (cnt > 0.0) {
    for (int a = 0; a < 3; ++a) m[a] = q[10 + a] / cnt;
    double w[3], v[3][3];
    jacobi3(q, w, v);
    double smax = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double sv = std::sqrt(w[k] > 0.0 ? w[k] : 0.0);
      smax = sv > smax ? sv : smax;
    }
    for (int a = 0; a < 3; ++a) x[a] = m[a];
    if (smax > 0.0) {
      const double r[3] = {q[6] - (q[0] * m[0] + q[1] * m[1] + q[2] * m[2]),
                           q[7] - (q[1] * m[0] + q[3] * m[1] + q[4] * m[2]),
                           q[8] - (q[2] * m[0] + q[4] * m[1] + q[5] * m[2])};
      for (int k = 0; k < 3; ++k) {
        const double sv = std::sqrt(w[k] > 0.0 ? w[k] : 0.0);
        if (sv < kQefTruncation * smax) continue;
        const double proj = (v[0][k] * r[0] + v[1][k] * r[1] + v[2][k] * r[2]) / w[k];
        for (int a = 0; a < 3; ++a) x[a] = x[a] + v[a][k] * proj;
      }
    }
    inside = true;
    for (int a = 0; a < 3; ++a) {
      x[a] = x[a] / sp[a];
      inside = inside && x[a] >= 0.0 && x[a] <= size;
    }
    if (!inside)
      for (int a = 0; a < 3; ++a) x[a] = m[a] / sp[a];
  }
  for (int a = 0; a < 3; ++a) {
    const double lo = eps, hi = size - eps;
    double c = x[a] < lo ? lo : x[a];
    c = c > hi ? hi : c;
    out[a] = c;
  }
}

void qef_solve(std::span<const double> qef, double size, const FieldParams& p, std::span<double> x,
               std::span<double> y, std::span<double> z, int slabs) {
  const size_t n = qef.size() / kQefStride;
  if (x.size() < n || y.size() < n || z.size() < n) throw internal_error("ref::qef_solve: array sizes differ");
  parallel_slabs(n, slabs, [&](int, size_t b, size_t e) {
    for (size_t c = b; c < e; ++c) {
      double o[3];
      qef_solve_one(&qef[c * kQefStride], size, p.spacing, o);
      x[c] = o[0], y[c] = o[1], z[c] = o[2];
    }
  });
}

}  // namespace ivmesh::ref
