// How device drivers split a dispatch so that every binding fits one storage-buffer window
// (Context::chunk_bytes(); host/buffer.hpp says why windows).
//  - plan_chunks (the octree, octree_device.cpp): a level's cells in key order, at most max_cells
//    a chunk, and, for kernels that read samples, at most max_planes z planes of samples for the
//    whole chunk (the union of the cells' plane ranges, halos included). Chunks may start at any
//    cell; the kernels take the chunk's first cell as a push constant.
//  - plan_slabs (the filters, preprocess/filters.cpp): z-slabs of a volume's planes whose sample
//    window, with `halo` planes each side, fits max_planes planes.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ivmesh::detail {

struct CellChunk {
  uint32_t begin = 0, end = 0;  // cells [begin, end)
  uint32_t zlo = 0, zhi = 0;    // sample planes [zlo, zhi] the chunk reads (0, 0 without planes)
};

// The z planes [lo, hi] one cell reads.
using PlaneRange = std::function<void(uint32_t cell, uint32_t& lo, uint32_t& hi)>;

// Splits cells [0, n). Without `planes`, fixed chunks of max_cells. A device Error naming `what`
// when max_cells is 0 or one cell alone reads more than max_planes planes (the window is too small
// for even the minimum, e.g. through the max_chunk_bytes test hook).
std::vector<CellChunk> plan_chunks(uint32_t n, uint64_t max_cells, uint64_t max_planes, const PlaneRange& planes,
                                   const std::string& what);

struct PlaneSlab {
  uint32_t z0 = 0, z1 = 0;    // output planes [z0, z1)
  uint32_t zlo = 0, zhi = 0;  // sample planes [zlo, zhi) read: [z0 − halo, z1 + halo) within [0, nz)
};

// Splits planes [0, nz) into equal slabs (the last one shorter) of as many planes as fit with
// their halo in max_planes. A device Error naming `what` when not even one plane does.
std::vector<PlaneSlab> plan_slabs(uint32_t nz, uint32_t halo, uint64_t max_planes, const std::string& what);

}  // namespace ivmesh::detail
