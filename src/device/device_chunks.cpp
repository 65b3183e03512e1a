#include "device/device_chunks.hpp"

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

namespace ivmesh::detail {

std::vector<PlaneSlab> plan_slabs(uint32_t nz, uint32_t halo, uint64_t max_planes, const std::string& what) {
  if (max_planes < 2 * uint64_t(halo) + 1)
    throw device_error("vulkan: one storage-buffer window holds " + std::to_string(max_planes) + " sample planes, fewer than the " +
                       std::to_string(2 * uint64_t(halo) + 1) + " that " + what + " reads for one; use --backend cpu");
  const uint64_t per = max_planes - 2 * uint64_t(halo);
  std::vector<PlaneSlab> slabs;
  for (uint64_t z0 = 0; z0 < nz; z0 += per) {
    PlaneSlab s;
    s.z0 = uint32_t(z0);
    s.z1 = uint32_t(std::min<uint64_t>(nz, z0 + per));
    s.zlo = s.z0 >= halo ? s.z0 - halo : 0;
    s.zhi = uint32_t(std::min<uint64_t>(nz, uint64_t(s.z1) + halo));
    slabs.push_back(s);
  }
  return slabs;
}

}  // namespace ivmesh::detail
