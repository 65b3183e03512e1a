// error_eq5 (paper Eq. 5, DESIGN §4): per cell of level l ≥ 1, the feature-sensitive error
//   E = Σ over the 19 midpoints (12 edge, 6 face, 1 centre) of |f_fine − f_coarse| / max(|∇f_coarse|, ε)
// where f_fine is the sample at the midpoint (the level l−1 lattice), f_coarse and ∇f_coarse the
// trilinear interpolant of the cell's 8 corner samples and its gradient there, in index units
// (per voxel), so E is in voxels; ε = 1e-6. Lattice points beyond the data (cells sticking out of
// the volume) read the nearest sample. The result is made monotone: err = max(E, errc) with errc
// the largest child error from reduce_level. Twin of shaders/error_eq5.comp; doubles from the
// float samples, the midpoints in bit order g = gx + 3gy + 9gz.
#pragma once
#include <cstdint>
#include <span>

namespace ivmesh::ref {

inline constexpr double kEq5GradientFloor = 1e-6;

void error_eq5(std::span<const float> samples, int64_t nx, int64_t ny, int64_t nz, int level,
               std::span<const uint32_t> keys, std::span<const double> errc, std::span<double> err, int slabs);

}  // namespace ivmesh::ref
