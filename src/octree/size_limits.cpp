#include "octree/size_limits.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace ivmesh {

void check_size_field(const SelectionParams& params, const std::array<int64_t, 3>& dims) {
  if (!params.size_field) return;
  for (int a = 0; a < 3; ++a)
    if (params.size_field->dims[size_t(a)] != dims[size_t(a)]) throw usage_error("--size-field: its grid must match the volume's dims");
}

SizeLimits::SizeLimits(const SelectionParams& params, const std::array<int64_t, 3>& voxel_cells, int top) : p_(params) {
  for (int m = 0; m <= top; ++m) {
    Grid g;
    for (int a = 0; a < 3; ++a) g.d[a] = (voxel_cells[size_t(a)] + (int64_t(1) << m) - 1) >> m;
    grids_.push_back(g);
  }
  if (p_.size_field) set_field_min();
}

bool SizeLimits::limits_level(int m) const {
  return !p_.refine.empty() || p_.size_field || (p_.max_size > 0 && double(int64_t(1) << m) > p_.max_size);
}

double SizeLimits::limit(int m, int64_t a, int64_t b, int64_t c) const {
  double limit = p_.max_size > 0 ? p_.max_size : 1e300;
  const double s = double(int64_t(1) << m);
  const Vec3 lo(double(a) * s, double(b) * s, double(c) * s), hi = lo + Vec3(s, s, s);
  for (const RefineBox& r : p_.refine)
    if (lo.x < r.hi.x && r.lo.x < hi.x && lo.y < r.hi.y && r.lo.y < hi.y && lo.z < r.hi.z && r.lo.z < hi.z)
      limit = std::min(limit, r.size);
  if (!field_min_.empty()) limit = std::min(limit, double(field_min_[size_t(m)][grids_[size_t(m)].at(a, b, c)]));
  return limit;
}

// Least size-field value over each cell's samples, level by level.
void SizeLimits::set_field_min() {
  const Volume& f = *p_.size_field;
  const Grid& g0 = grids_[0];
  field_min_.assign(grids_.size(), {});
  field_min_[0].resize(g0.size());
  for (int64_t k = 0; k < g0.d[2]; ++k)
    for (int64_t j = 0; j < g0.d[1]; ++j)
      for (int64_t i = 0; i < g0.d[0]; ++i) {
        float v = 1e30f;
        for (int q = 0; q < 8; ++q)
          v = std::min(v, f.data[size_t((i + (q & 1)) + f.dims[0] * ((j + ((q >> 1) & 1)) + f.dims[1] * (k + (q >> 2))))]);
        field_min_[0][g0.at(i, j, k)] = v;
      }
  for (size_t m = 1; m < grids_.size(); ++m) {
    const Grid &g = grids_[m], &gc = grids_[m - 1];
    field_min_[m].assign(g.size(), 1e30f);
    for (int64_t c = 0; c < gc.d[2]; ++c)
      for (int64_t b = 0; b < gc.d[1]; ++b)
        for (int64_t a = 0; a < gc.d[0]; ++a) {
          float& v = field_min_[m][g.at(a >> 1, b >> 1, c >> 1)];
          v = std::min(v, field_min_[m - 1][gc.at(a, b, c)]);
        }
  }
}

}  // namespace ivmesh
