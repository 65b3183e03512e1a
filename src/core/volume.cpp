#include "core/volume.hpp"

namespace ivmesh {

double Volume::transform_determinant() const {
  const Mat3& d = direction;
  const double det = d[0][0] * (d[1][1] * d[2][2] - d[1][2] * d[2][1]) -
                     d[0][1] * (d[1][0] * d[2][2] - d[1][2] * d[2][0]) +
                     d[0][2] * (d[1][0] * d[2][1] - d[1][1] * d[2][0]);
  return det * spacing[0] * spacing[1] * spacing[2];
}

Volume make_volume(int64_t nx, int64_t ny, int64_t nz) {
  Volume v;
  v.dims = {nx, ny, nz};
  v.data.assign(v.size(), 0.0f);
  return v;
}

}  // namespace ivmesh
