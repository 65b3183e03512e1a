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

namespace {

// Sorted per-slab key lists → one sorted list.
std::vector<uint32_t> merge_parts(std::vector<std::vector<uint32_t>>& parts) {
  std::vector<uint32_t> keys;
  size_t total = 0;
  for (const auto& p : parts) total += p.size();
  keys.reserve(total);
  for (auto& p : parts) {
    const size_t mid = keys.size();
    keys.insert(keys.end(), p.begin(), p.end());
    std::inplace_merge(keys.begin(), keys.begin() + std::ptrdiff_t(mid), keys.end());
    std::vector<uint32_t>().swap(p);
  }
  return keys;
}

}  // namespace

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
  return merge_parts(parts);
}


std::vector<uint32_t> morton_keys_from_samples(std::span<const float> f, int64_t nx, int64_t ny, int64_t nz,
                                               const ClassifyParams& p, int slabs) {
  const int64_t cx = nx - 1, cy = ny - 1, cz = nz - 1;
  if (cx > kMortonMaxCells || cy > kMortonMaxCells || cz > kMortonMaxCells)
    throw resource_error("octree: more than 1024 cells along an axis (10-bit Morton keys)");
  if (cx < 1 || cy < 1 || cz < 1) return {};
  if (f.size() < size_t(nx) * size_t(ny) * size_t(nz)) throw internal_error("ref::morton_keys_from_samples: short samples");
  if (slabs < 1) slabs = 1;
  std::vector<std::vector<uint32_t>> parts(static_cast<size_t>(slabs));
  const size_t sy = size_t(nx), sz = size_t(nx) * size_t(ny);
  const float a1 = p.alpha1, a2 = p.alpha2;
  parallel_slabs(size_t(cz), slabs, [&](int s, size_t k0, size_t k1) {
    auto& out = parts[size_t(s)];
    std::vector<uint8_t> c1(static_cast<size_t>(cx)), c2(static_cast<size_t>(cx));
    for (size_t k = k0; k < k1; ++k)
      for (int64_t j = 0; j < cy; ++j) {
        const float* r00 = f.data() + size_t(j) * sy + k * sz;
        const float *r10 = r00 + sy, *r01 = r00 + sz, *r11 = r00 + sy + sz;
        for (int64_t i = 0; i < cx; ++i)  // flat, vectorised: the codes of one row
          c1[size_t(i)] = uint8_t((r00[i] >= a1) | (r00[i + 1] >= a1) << 1 | (r10[i] >= a1) << 2 | (r10[i + 1] >= a1) << 3 |
                                  (r01[i] >= a1) << 4 | (r01[i + 1] >= a1) << 5 | (r11[i] >= a1) << 6 |
                                  (r11[i + 1] >= a1) << 7);
        if (p.interval)
          for (int64_t i = 0; i < cx; ++i)
            c2[size_t(i)] = uint8_t((r00[i] <= a2) | (r00[i + 1] <= a2) << 1 | (r10[i] <= a2) << 2 |
                                    (r10[i + 1] <= a2) << 3 | (r01[i] <= a2) << 4 | (r01[i + 1] <= a2) << 5 |
                                    (r11[i] <= a2) << 6 | (r11[i + 1] <= a2) << 7);
        const uint32_t jk = (morton_spread(uint32_t(j)) << 1) | (morton_spread(uint32_t(k)) << 2);
        for (int64_t i = 0; i < cx; ++i)
          if (is_active(c1[size_t(i)], c2[size_t(i)], p.interval)) out.push_back(morton_spread(uint32_t(i)) | jk);
      }
    std::sort(out.begin(), out.end());
  });
  return merge_parts(parts);
}

}  // namespace ivmesh::ref
