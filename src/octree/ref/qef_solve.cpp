#include "octree/ref/qef_solve.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/qef.hpp"
#include "core/parallel.hpp"
#include "octree/ref/qef_leaf.hpp"

namespace ivmesh::ref {

// The solve itself is ivmesh::Qef::solve_in_box (core/qef.cpp, compiled without FMA contraction
// like this file); shaders/qef_solve.comp repeats its steps in the same order.
void qef_solve_one(const double* q, double size, const double sp[3], double out[3]) {
  const double eps = 1e-4 * size;
  double x[3] = {0.0, 0.0, 0.0};
  if (q[13] > 0.0) {
    Qef qef;
    for (int k = 0; k < 6; ++k) qef.ata[k] = q[k];
    for (int a = 0; a < 3; ++a) qef.atb[a] = q[6 + a], qef.mass[a] = q[10 + a];
    qef.btb = q[9];
    qef.count = int(q[13]);
    const Vec3 lo(kCellMargin * size * sp[0], kCellMargin * size * sp[1], kCellMargin * size * sp[2]);
    const Vec3 hi((1.0 - kCellMargin) * size * sp[0], (1.0 - kCellMargin) * size * sp[1],
                  (1.0 - kCellMargin) * size * sp[2]);
    const Vec3 m = qef.solve_in_box(lo, hi, kQefTruncation);
    for (int a = 0; a < 3; ++a) x[a] = m[a] / sp[a];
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
