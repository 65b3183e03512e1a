#include "octree/device_chunks.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace ivmesh::detail {

std::vector<CellChunk> plan_chunks(uint32_t n, uint64_t max_cells, uint64_t max_planes, const PlaneRange& planes,
                                   const std::string& what) {
  if (n == 0) return {};
  if (max_cells == 0)
    throw device_error("vulkan: one storage-buffer window holds no whole cell of " + what + "; use --backend cpu");
  std::vector<CellChunk> chunks;
  if (!planes) {
    for (uint64_t b = 0; b < n; b += max_cells) chunks.push_back({uint32_t(b), uint32_t(std::min<uint64_t>(n, b + max_cells)), 0, 0});
    return chunks;
  }
  // Greedy in key order: a Morton-sorted run stays in a few aligned sub-cubes, so its planes
  // grow slowly and chunks are long; a cell that would widen the run past the window starts anew.
  CellChunk cur;
  bool open = false;
  for (uint32_t c = 0; c < n; ++c) {
    uint32_t lo, hi;
    planes(c, lo, hi);
    if (uint64_t(hi - lo) + 1 > max_planes)
      throw device_error("vulkan: " + what + " reads " + std::to_string(hi - lo + 1) +
                         " sample planes for one cell, more than one storage-buffer window holds (" +
                         std::to_string(max_planes) + "); use --backend cpu");
    if (open) {
      const uint32_t nlo = std::min(cur.zlo, lo), nhi = std::max(cur.zhi, hi);
      if (uint64_t(nhi - nlo) + 1 <= max_planes && c - cur.begin < max_cells) {
        cur.zlo = nlo, cur.zhi = nhi, cur.end = c + 1;
        continue;
      }
      chunks.push_back(cur);
    }
    cur = {c, c + 1, lo, hi};
    open = true;
  }
  if (open) chunks.push_back(cur);
  return chunks;
}

}  // namespace ivmesh::detail
