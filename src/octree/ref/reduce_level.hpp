// reduce_level (DESIGN §3–4): the cells of level l+1 from the Morton-sorted active cells of level
// l, by a segmented reduction over each run of siblings (≤ 8, contiguous since keys are sorted).
// Twin of shaders/reduce_level.comp: phase 0 (reduce_heads) flags the first child of each parent;
// scan and compact (ref/scan.hpp, ref/compact.hpp) turn the flags into the parents' first-child
// indices `starts`, sized by the device's own count; phase 1 (reduce_level) reduces each run.
//
// Per parent, children in key order:
//   key = child key >> 3.
//   qef: plain sums of the children's sums moved from the child's corner to the parent's
//        (d = octant·child size·spacing): AᵀA' = AᵀA, Aᵀb' = Aᵀb + AᵀA d,
//        bᵀb' = bᵀb + 2 d·Aᵀb + dᵀAᵀA d, mass' = mass + count·d.
//   fmin/fmax: over the children present (selects in child order, as classify).
//   errc: the largest child error (E* of error_eq5), so E* is monotone up the tree.
//   mid1/mid2: the signs of the parent's 3×3×3 lattice points (bit gx + 3gy + 9gz, g ∈ {0,1,2})
//        per surface: the children's corners; points of absent children take the sign of the
//        parent's centre (an absent child is inactive: all its corners, the centre among them,
//        agree). Written child by child, so a point two children disagree on (only outside the
//        data) takes the later child's sign.
//   code1/code2: the 8 corner bits of mid1/mid2 (corner b at g = 2·(b & 1, b>>1 & 1, b>>2 & 1)).
//   safe: bit s−1 set when surface s passes Ju's topology-safety sign test: every edge, face and
//        centre midpoint has the sign of at least one corner of its edge, face or cell.
#pragma once
#include <cstdint>
#include <span>

#include "octree/ref/hermite.hpp"

namespace ivmesh::ref {

// heads[i] = 1 when keys[i] >> 3 differs from keys[i−1] >> 3 (or i = 0), else 0.
void reduce_heads(std::span<const uint32_t> keys, std::span<uint32_t> heads, int slabs);

// Ju's test on a 27-point sign mask (see above).
bool topology_safe(uint32_t mid);

// Children (level l, cells of child_size voxels) → parents (np = starts.size()).
struct LevelIn {
  std::span<const uint32_t> key, code1, code2;
  std::span<const float> fmin, fmax;
  std::span<const double> qef, err;
};
struct LevelOut {
  std::span<uint32_t> key, code1, code2, mid1, mid2, safe;
  std::span<float> fmin, fmax;
  std::span<double> qef, errc;
};
void reduce_level(const LevelIn& in, std::span<const uint32_t> starts, double child_size, const FieldParams& p,
                  const LevelOut& out, int slabs);

}  // namespace ivmesh::ref
