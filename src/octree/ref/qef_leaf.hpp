// qef_leaf (DESIGN §4 "QEF"): per level-0 cell, the QEF sums of its Hermite data. Twin of
// shaders/qef_leaf.comp.
//
// Layout: kQefStride doubles per cell, qef[kQefStride·c + q] with q =
//   0..5 AᵀA (xx xy xz yy yz zz), 6..8 Aᵀb, 9 bᵀb, 10..12 mass-point sum, 13 count,
// points relative to the cell's own lowest corner and scaled by the spacing (physical units, as
// the normals are), so the sums carry no cancellation from large coordinates. Per slot, in slot
// order: d = (nx·px + ny·py) + nz·pz, then each sum += its product.
#pragma once
#include <cstdint>
#include <span>

#include "octree/ref/hermite.hpp"

namespace ivmesh::ref {

inline constexpr int kQefStride = 14;

// Cell c sums slots eoff[c] … eoff[c]+ecount[c]−1 of the Hermite arrays (ref::hermite).
void qef_leaf(std::span<const uint32_t> eoff, std::span<const uint32_t> ecount, std::span<const double> px,
              std::span<const double> py, std::span<const double> pz, std::span<const double> qx,
              std::span<const double> qy, std::span<const double> qz, const FieldParams& p, std::span<double> qef,
              int slabs);

}  // namespace ivmesh::ref
