#include "pictures/slice_image.hpp"

#include <algorithm>
#include <cmath>

#include "pictures/plane_cut.hpp"

namespace ivmesh {

std::array<float, 2> robust_range(const Volume& volume) {
  const auto p = sample_percentiles(volume, 0.01, 0.99, size_t(1) << 20);
  const float lo = float(p[0]), hi = float(p[1]);
  return {lo, hi > lo ? hi : lo + 1};
}

GreySlice grey_slice(const Volume& volume, int axis, int64_t k, std::array<float, 2> window) {
  const auto uv = in_plane_axes(axis);
  GreySlice g;
  g.nu = volume.dims[size_t(uv[0])];
  g.nv = volume.dims[size_t(uv[1])];
  g.lo = window[0];
  g.hi = window[1];
  g.value.resize(size_t(g.nu * g.nv));
  const double scale = 255.0 / double(g.hi - g.lo);
  for (int64_t b = 0; b < g.nv; ++b)
    for (int64_t a = 0; a < g.nu; ++a) {
      int64_t ijk[3];
      ijk[axis] = k;
      ijk[uv[0]] = a;
      ijk[uv[1]] = b;
      const float f = volume.at(ijk[0], ijk[1], ijk[2]);
      const double t = std::isfinite(f) ? (double(f) - g.lo) * scale : 0.0;
      g.value[size_t(a + g.nu * b)] = uint8_t(std::lround(std::clamp(t, 0.0, 255.0)));
    }
  return g;
}

}  // namespace ivmesh
