#include "core/volume.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace ivmesh {

std::array<double, 2> sample_percentiles(const Volume& v, double lo, double hi, size_t max_samples) {
  const size_t n = v.data.size(), stride = std::max<size_t>(1, n / std::max<size_t>(1, max_samples));
  std::vector<float> s;
  s.reserve(n / stride + 1);
  for (size_t i = 0; i < n; i += stride)
    if (std::isfinite(v.data[i])) s.push_back(v.data[i]);
  if (s.empty()) return {0, 0};
  auto at = [&](double q) {
    auto it = s.begin() + std::ptrdiff_t(std::llround(q * double(s.size() - 1)));
    std::nth_element(s.begin(), it, s.end());
    return double(*it);
  };
  const double a = at(lo);
  return {a, at(hi)};
}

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
