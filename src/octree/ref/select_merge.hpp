// select_merge: leaf selection's bottom-up merge (paper §6, DESIGN §4 "Error and leaf selection").
// Twin of shaders/select_merge.comp: same inputs, bytes and rule order, compared byte for byte.
//
// Dense per-level grids over the volume's nv[0]·nv[1]·nv[2] cells: level m has
// ceil(nv / 2^m) cells per axis, cell (a, b, c) at index a + d0 (b + d1 c), edge s = 2^m voxels.
// One byte per cell:
//   bits 0–4  the states of the cell's samples (bit 1 << PointState)
//   bit 5     kSelCornerIn: the cell's corner q = (a&1) | (b&1)<<1 | (c&1)<<2 is st_in. That is
//             the corner it shares with its parent, which is the parent's corner q: so a parent
//             gathers its 8 corners from its children and phase 1 never reads samples.
//   bit 7     kSelBlocked: the cell does not merge, nor does any cell above it
// phase 0, level 0: from the 8 corner bytes of the extended sample states (FieldSampler).
// phase 1, level m ≥ 1: from the 8 child bytes and the cell's flags byte.
// On the device the bytes are packed 4 to a word (GLSL has no 8-bit stores): one invocation
// writes one word, its 4 cells in turn, so no atomics, and the arrays compare with memcmp. Why
// bytes and not a word per cell (which would carry all 8 corner bits): level 0 has one cell per
// voxel, and four times its bytes doubled the CPU path's select time on the 257³ phantom.
//
// The flags byte (host inputs, leaf_selection.cpp: the error measure, its QEF residual, iso offset
// and fine-vertex deviation in double, and the size limits stay on the host):
//   kSelSafe1 / kSelSafe2  Ju's topology-safety bit of surface 1 / 2 (reduce_level's safe)
//   kSelErrOk              the cell's error is within the tolerance
//   kSelTooBig             the cell is larger than --max-size, a --refine box or the size field allow
// The rules themselves are level0_rule and merge_rule, one definition each.
#pragma once
#include <array>
#include <cstdint>
#include <span>

namespace ivmesh::ref {

inline constexpr uint32_t kSelBlocked = 0x80, kSelCornerIn = 0x20;
inline constexpr uint32_t kSelSafe1 = 1, kSelSafe2 = 2, kSelErrOk = 4, kSelTooBig = 8;
// The PointState values the shader hard-codes (core/region.hpp; checked in select_merge.cpp).
inline constexpr uint32_t kSelIn = 0, kSelOut1 = 1, kSelOut2 = 2;

struct SelectParams {
  std::array<uint32_t, 8> manifold{};  // bit i of word i/32 (i = corner-in mask): one disk
  uint32_t nv[3] = {0, 0, 0};          // the volume's cells per axis
  uint32_t out1_surface = 1;           // the octree surface (1 or 2) of st_out1
};

// Cells per axis of level m's grid.
inline uint32_t select_cells(uint32_t nv, int m) { return uint32_t((uint64_t(nv) + (uint64_t(1) << m) - 1) >> m); }

// The rules. `states` without kSelBlocked unless a child was blocked; `in` the corner-in bits;
// `rim`: the cell touches the volume's outer cell layer. They return the state bits and kSelBlocked.
uint32_t level0_rule(uint32_t states, uint32_t in, const SelectParams& p);
uint32_t merge_rule(uint32_t states, uint32_t in, uint32_t flags, bool rim, bool below_min, const SelectParams& p);

// Phase 0: out[c] for every level-0 cell; `states` has (nv+3) per axis bytes (x fastest).
void select_level0(std::span<const uint8_t> states, const SelectParams& p, std::span<uint8_t> out, int slabs);
// Phase 1: level m's words from level m−1's; `flags` one byte per level-m cell; below_min: 2^m
// is at most --min-size (a boundary cell merges whatever its error).
void select_merge(std::span<const uint8_t> child, std::span<const uint8_t> flags, int m, bool below_min,
                  const SelectParams& p, std::span<uint8_t> out, int slabs);

}  // namespace ivmesh::ref
