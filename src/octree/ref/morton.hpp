// morton (DESIGN §3): the level-0 octree cells, i.e. the active voxel cells, sorted by Morton key.
// Twin of shaders/morton.comp (flags over a range of Morton codes; then scan and compact, as for
// the row-major list in compact.hpp, write the codes of the flagged ones).
//
// Key of cell (i, j, k) at level l: the Morton code of (i, j, k) >> l, x in bit 0, y in bit 1, z in
// bit 2 of each triple, 10 bits per axis (cells per axis ≤ 1024; the backend refuses larger
// volumes for the octree). The 8 children of a parent are the keys parent·8 + octant, so a sorted
// level lists siblings contiguously and a segmented reduction (reduce_level) replaces atomics.
//
// The shader enumerates Morton codes in order and keeps the active ones; this twin sorts the
// row-major active list by key instead (the same array, far fewer operations on a CPU).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

namespace ivmesh::ref {

inline uint32_t morton_spread(uint32_t v) {  // 10 bits → every third bit
  v &= 0x3FFu;
  v = (v | (v << 16)) & 0x30000FFu;
  v = (v | (v << 8)) & 0x300F00Fu;
  v = (v | (v << 4)) & 0x30C30C3u;
  v = (v | (v << 2)) & 0x9249249u;
  return v;
}
inline uint32_t morton_compact(uint32_t v) {
  v &= 0x9249249u;
  v = (v | (v >> 2)) & 0x30C30C3u;
  v = (v | (v >> 4)) & 0x300F00Fu;
  v = (v | (v >> 8)) & 0x30000FFu;
  v = (v | (v >> 16)) & 0x3FFu;
  return v;
}
inline uint32_t morton_key(uint32_t i, uint32_t j, uint32_t k) {
  return morton_spread(i) | (morton_spread(j) << 1) | (morton_spread(k) << 2);
}
inline void morton_decode(uint32_t key, uint32_t& i, uint32_t& j, uint32_t& k) {
  i = morton_compact(key);
  j = morton_compact(key >> 1);
  k = morton_compact(key >> 2);
}

constexpr uint32_t kMortonMaxCells = 1024;  // cells per axis with 10-bit Morton coordinates

// Levels of the octree over cx·cy·cz voxel cells: the smallest L with 2^L ≥ max(cx, cy, cz).
int octree_levels(int64_t cx, int64_t cy, int64_t cz);

// Keys of the active cells (ref::is_active of code1/code2, row-major dense arrays over cx·cy·cz
// cells as classify writes them), increasing. Slabs of z planes in parallel, merged in order.
std::vector<uint32_t> morton_keys(std::span<const uint8_t> code1, std::span<const uint8_t> code2, bool interval,
                                  int64_t cx, int64_t cy, int64_t cz, int slabs);

// The same keys straight from the samples (F ≥ α1, and F ≤ α2 in interval mode, per corner, as
// classify), row by row without dense code arrays: what the CPU path runs when nobody asks for
// the dense classify output (allocating and zero-filling 150 MB at 257³ costs more than the work).
struct ClassifyParams;
std::vector<uint32_t> morton_keys_from_samples(std::span<const float> samples, int64_t nx, int64_t ny, int64_t nz,
                                               const ClassifyParams& params, int slabs);

}  // namespace ivmesh::ref
