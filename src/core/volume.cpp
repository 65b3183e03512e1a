#include "core/volume.hpp"

#include <cmath>

#include "core/error.hpp"

namespace ivmesh {

double Volume::transform_determinant() const {
  const Mat3& d = direction;
  const double det = d[0][0] * (d[1][1] * d[2][2] - d[1][2] * d[2][1]) -
                     d[0][1] * (d[1][0] * d[2][2] - d[1][2] * d[2][0]) +
                     d[0][2] * (d[1][0] * d[2][1] - d[1][1] * d[2][0]);
  return det * spacing[0] * spacing[1] * spacing[2];
}

Mat3 Volume::index_matrix() const {
  double a[3][3];  // direction · diag(spacing)
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a[r][c] = direction[size_t(r)][size_t(c)] * spacing[size_t(c)];
  const double det = transform_determinant();
  if (!(std::fabs(det) > 0) || !std::isfinite(det)) throw input_error("the volume's direction·spacing matrix is singular");
  Mat3 inv;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv[size_t(r)][size_t(c)] = (a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1]) / det;
    }
  return inv;
}

Volume make_volume(int64_t nx, int64_t ny, int64_t nz) {
  Volume v;
  v.dims = {nx, ny, nz};
  v.data.assign(v.size(), 0.0f);
  return v;
}

}  // namespace ivmesh
