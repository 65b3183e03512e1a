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

// Index of M[i][j] in the 6 stored entries (xx xy xz yy yz zz).
constexpr int kSym[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};

// x = c + Σ_k v_k (v_kᵀ r)/w_k, r = b − M c, over the kept eigenpairs of M (the shader's
// solve_about). Rows and columns of coordinates held fixed are zero in M and b.
void solve_about(const double m6[6], const double b[3], const double c[3], double x[3]) {
  double w[3], v[3][3];
  jacobi3(m6, w, v);
  double smax = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double sv = std::sqrt(w[k] > 0.0 ? w[k] : 0.0);
    smax = sv > smax ? sv : smax;
  }
  for (int a = 0; a < 3; ++a) x[a] = c[a];
  if (!(smax > 0.0)) return;
  const double r[3] = {b[0] - (m6[0] * c[0] + m6[1] * c[1] + m6[2] * c[2]),
                       b[1] - (m6[1] * c[0] + m6[3] * c[1] + m6[4] * c[2]),
                       b[2] - (m6[2] * c[0] + m6[4] * c[1] + m6[5] * c[2])};
  for (int k = 0; k < 3; ++k) {
    const double sv = std::sqrt(w[k] > 0.0 ? w[k] : 0.0);
    if (sv < kQefTruncation * smax) continue;
    const double proj = (v[0][k] * r[0] + v[1][k] * r[1] + v[2][k] * r[2]) / w[k];
    for (int a = 0; a < 3; ++a) x[a] = x[a] + v[a][k] * proj;
  }
}

// Σ (nᵢ·(x − pᵢ))² = xᵀMx − 2xᵀb + bᵀb.
double qef_error(const double* q, const double x[3]) {
  const double mx0 = q[0] * x[0] + q[1] * x[1] + q[2] * x[2];
  const double mx1 = q[1] * x[0] + q[3] * x[1] + q[4] * x[2];
  const double mx2 = q[2] * x[0] + q[4] * x[1] + q[5] * x[2];
  const double quad = x[0] * mx0 + x[1] * mx1 + x[2] * mx2;
  const double lin = x[0] * q[6] + x[1] * q[7] + x[2] * q[8];
  return quad - 2.0 * lin + q[9];
}

}  // namespace

void qef_solve_one(const double* q, double size, const double sp[3], double out[3]) {
  const double eps = 1e-4 * size;
  const double cnt = q[13];
  double x[3] = {0.0, 0.0, 0.0};
  if (cnt > 0.0) {
    double m[3];
    for (int a = 0; a < 3; ++a) m[a] = q[10 + a] / cnt;
    // The box the minimiser is held to, in the QEF's spacing-scaled coordinates.
    double lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = kCellMargin * size * sp[a];
      hi[a] = (1.0 - kCellMargin) * size * sp[a];
    }
    solve_about(q, q + 6, m, x);
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && x[a] >= lo[a] && x[a] <= hi[a];
    if (!inside) {
      // On the box's boundary: every face, edge and corner (base-3 digit per axis: free, lo, hi),
      // the same solve over the free coordinates, the feasible one of least error (first on ties).
      double best[3] = {m[0], m[1], m[2]};
      double best_e = 1e300;
      for (int code = 1; code < 27; ++code) {
        const int d[3] = {code % 3, (code / 3) % 3, code / 9};
        double x0[3], mm[6], bb[3];
        for (int a = 0; a < 3; ++a) x0[a] = d[a] == 0 ? m[a] : (d[a] == 1 ? lo[a] : hi[a]);
        for (int k = 0; k < 6; ++k) mm[k] = q[k];
        for (int a = 0; a < 3; ++a) bb[a] = q[6 + a];
        for (int a = 0; a < 3; ++a) {
          if (d[a] == 0) continue;
          for (int f = 0; f < 3; ++f)
            if (d[f] == 0) bb[f] = bb[f] - mm[kSym[f][a]] * x0[a];
        }
        for (int a = 0; a < 3; ++a) {
          if (d[a] == 0) continue;
          for (int f = 0; f < 3; ++f) mm[kSym[a][f]] = 0.0;
          bb[a] = 0.0;
        }
        double xc[3];
        solve_about(mm, bb, x0, xc);
        bool ok = true;
        for (int a = 0; a < 3; ++a) {
          if (d[a] != 0) xc[a] = x0[a];
          ok = ok && xc[a] >= lo[a] && xc[a] <= hi[a];
        }
        if (!ok) continue;
        const double e = qef_error(q, xc);
        if (e < best_e) {
          best_e = e;
          for (int a = 0; a < 3; ++a) best[a] = xc[a];
        }
      }
      for (int a = 0; a < 3; ++a) x[a] = best[a];
    }
    for (int a = 0; a < 3; ++a) x[a] = x[a] / sp[a];
  }
  for (int a = 0; a < 3; ++a) {
    const double l = eps, h = size - eps;
    double c = x[a] < l ? l : x[a];
    c = c > h ? h : c;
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
