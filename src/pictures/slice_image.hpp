// The grey picture of one voxel plane of a volume: the samples of plane index[axis] = k, windowed
// to the volume's robust range (its 1st to 99th percentile, over the whole volume, so the three
// orthogonal slices of one volume share one window) and mapped to 0..255.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/volume.hpp"

namespace ivmesh {

struct GreySlice {
  int64_t nu = 0, nv = 0;      // samples along the in-plane axes (pictures/plane_cut.hpp's u, v)
  std::vector<uint8_t> value;  // nu * nv, u fastest
  float lo = 0, hi = 0;        // the window
};

// The 1st and 99th percentiles of the volume's finite samples (of at most ~1 M evenly strided
// ones, which is plenty for a display window).
std::array<float, 2> robust_range(const Volume& volume);

// Plane k (0 <= k < dims[axis]) of `volume`, windowed to `window`.
GreySlice grey_slice(const Volume& volume, int axis, int64_t k, std::array<float, 2> window);

}  // namespace ivmesh
