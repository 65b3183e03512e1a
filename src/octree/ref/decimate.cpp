#include "octree/ref/decimate.hpp"

#include <algorithm>

namespace ivmesh::ref {

std::vector<float> decimate(std::span<const float> in, const std::array<int64_t, 3>& m,
                            std::array<int64_t, 3>& o) {
  for (int a = 0; a < 3; ++a) o[a] = decimated_samples(m[a]);
  std::vector<float> out(size_t(o[0] * o[1] * o[2]));
  size_t at = 0;
  for (int64_t k = 0; k < o[2]; ++k)
    for (int64_t j = 0; j < o[1]; ++j)
      for (int64_t i = 0; i < o[0]; ++i) {
        const int64_t x = std::min(2 * i, m[0] - 1), y = std::min(2 * j, m[1] - 1), z = std::min(2 * k, m[2] - 1);
        out[at++] = in[size_t(x + m[0] * (y + m[1] * z))];
      }
  return out;
}

}  // namespace ivmesh::ref
