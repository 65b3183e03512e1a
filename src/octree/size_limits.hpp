// The size options' limit on an octree cell (DESIGN §4 "Error and leaf selection"): the largest
// edge, in voxels, that --max-size, the --refine boxes and a --size-field allow over the cell of
// level m at (a, b, c), which covers voxel cells [a·2^m, (a+1)·2^m) (and likewise b, c). Shared by
// the leaf selection and the labels octree, so both read the options the same way.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "octree/leaf_selection.hpp"

namespace ivmesh {

// Throws a usage Error unless the size field (if any) has the volume's dims.
void check_size_field(const SelectionParams& params, const std::array<int64_t, 3>& dims);

class SizeLimits {
 public:
  // voxel_cells: voxel cells per axis (the volume's dims − 1); top: the coarsest level asked about.
  // The size field, if any, must have the volume's grid (select_merge_input checks it).
  SizeLimits(const SelectionParams& params, const std::array<int64_t, 3>& voxel_cells, int top);

  // Whether some cell of level m may exceed a limit (false: skip the level).
  bool limits_level(int m) const;
  double limit(int m, int64_t a, int64_t b, int64_t c) const;
  bool too_big(int m, int64_t a, int64_t b, int64_t c) const { return double(int64_t(1) << m) > limit(m, a, b, c); }

 private:
  struct Grid {
    int64_t d[3];
    size_t at(int64_t a, int64_t b, int64_t c) const { return size_t(a + d[0] * (b + d[1] * c)); }
    size_t size() const { return size_t(d[0] * d[1] * d[2]); }
  };
  void set_field_min();

  const SelectionParams& p_;
  std::vector<Grid> grids_;                    // [m]: cells per axis at level m
  std::vector<std::vector<float>> field_min_;  // [m]: least size-field value over the cell's samples
};

}  // namespace ivmesh
