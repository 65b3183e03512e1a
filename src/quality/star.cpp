#include "quality/star.hpp"

namespace ivmesh {

std::vector<size_t> items_around(const Stars& stars, const std::vector<uint32_t>& verts) {
  std::vector<size_t> around;
  for (uint32_t v : verts) around.insert(around.end(), stars.begin(v), stars.end(v));
  sort_unique(around);
  return around;
}

}  // namespace ivmesh
