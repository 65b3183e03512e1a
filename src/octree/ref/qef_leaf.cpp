#include "octree/ref/qef_leaf.hpp"

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace ivmesh::ref {

void qef_leaf(std::span<const uint32_t> eoff, std::span<const uint32_t> ecount, std::span<const double> px,
              std::span<const double> py, std::span<const double> pz, std::span<const double> qx,
              std::span<const double> qy, std::span<const double> qz, const FieldParams& p, std::span<double> qef,
              int slabs) {
  const size_t n = eoff.size();
  if (ecount.size() < n || qef.size() < n * kQefStride) throw internal_error("ref::qef_leaf: array sizes differ");
  const double sx = p.spacing[0], sy = p.spacing[1], sz = p.spacing[2];
  parallel_slabs(n, slabs, [&](int, size_t b, size_t e) {
    for (size_t c = b; c < e; ++c) {
      double q[kQefStride] = {};
      const size_t s0 = eoff[c], s1 = s0 + ecount[c];
      if (s1 > px.size()) throw internal_error("ref::qef_leaf: slot arrays too short");
      for (size_t s = s0; s < s1; ++s) {
        const double x = px[s] * sx, y = py[s] * sy, z = pz[s] * sz;
        const double nx = qx[s], ny = qy[s], nz = qz[s];
        q[0] += nx * nx;
        q[1] += nx * ny;
        q[2] += nx * nz;
        q[3] += ny * ny;
        q[4] += ny * nz;
        q[5] += nz * nz;
        const double d = nx * x + ny * y + nz * z;
        q[6] += nx * d;
        q[7] += ny * d;
        q[8] += nz * d;
        q[9] += d * d;
        q[10] += x;
        q[11] += y;
        q[12] += z;
        q[13] += 1.0;
      }
      for (int k = 0; k < kQefStride; ++k) qef[c * kQefStride + size_t(k)] = q[k];
    }
  });
}

}  // namespace ivmesh::ref
