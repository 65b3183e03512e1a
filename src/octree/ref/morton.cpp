#include "octree/ref/morton.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "octree/ref/classify.hpp"

namespace ivmesh::ref {

int octree_levels(int64_t cx, int64_t cy, int64_t cz) {
  const int64_t m = std::max({cx, cy, cz, int64_t(1)});
  int l = 0;
  while ((int64_t(1) << l) < m) ++l;
  return l;
}

std::vector<uint32_t> morton_keys(std::span<const uint8_t> code1, std::span<const uint8_t> code2, bool interval,
                                  int64_t cx, int64_t cy, int64_t cz, int slabs) {
  const size_t cells = size_t(cx) * size_t(cy) * size_t(cz);
  if (cx > kMortonMaxCells || cy > kMortonMaxCells || cz > kMortonMaxCells)
    throw resource_error("octree: more than 1024 cells along an axis (10-bit Morton keys)");
  if (code1.size() < cells || (interval && code2.size() < cells))
    throw internal_error("ref::morton_keys: code arrays shorter than the cells");
  if (slabs < 1) slabs = 1;
  std::vector<std::vector<uint32_t>> parts(static_cast<size_t>(slabs));
  parallel_slabs(size_t(cz), slabs, [&](int s, size_t k0, size_t k1) {
    auto& out = parts[size_t(s)];
    for (size_t k = k0; k < k1; ++k)
      for (int64_t j = 0; j < cy; ++j) {
        const size_t row = size_t(cx) * (size_t(j) + size_t(cy) * k);
        const uint32_t jk = (morton_spread(uint32_t(j)) << 1) | (morton_spread(uint32_t(k)) << 2);
        for (int64_t i = 0; i < cx; ++i)
          if (is_active(code1[row + size_t(i)], interval ? code2[row + size_t(i)] : 0, interval))
            out.push_back(morton_spread(uint32_t(i)) | jk);
      }
    std::sort(out.begin(), out.end());
  });
  // Slabs of z overlap in Morton order: merge the sorted parts.
  std::vector<uint32_t> keys;
  for (auto& p : parts) {
    const size_t mid = keys.size();
    keys.insert(keys.end(), p.begin(), p.end());
    std::inplace_merge(keys.begin(), keys.begin() + std::ptrdiff_t(mid), keys.end());
    std::vector<uint32_t>().swap(p);
  }
  return keys;
}

}  // namespace ivmesh::ref
