// qef_solve (DESIGN §4 "QEF"): per cell, the minimiser of its QEF sums (ref/qef_leaf.hpp layout).
// Twin of shaders/qef_solve.comp; also what the mesher places for regular voxel cells, on both
// backends, so `mesh --backend vulkan` and `--backend cpu` write the same file.
//
// Around the mass point x̄ = mass/count: x = x̄ + Σ_k v_k (v_kᵀ r)/w_k with r = Aᵀb − AᵀA x̄, over the
// eigenpairs (w_k, v_k) of AᵀA (cyclic Jacobi, at most 12 sweeps, stop when the off-diagonal
// square sum < 1e-30) whose singular value √w_k ≥ 0.1·σmax (truncation: keeps sharp features,
// stable on flat parts). A minimiser outside the cell shrunk by kCellMargin·size on every side is
// replaced by the constrained one (DESIGN §4): the same solve on each face, edge and corner of that
// box over its free coordinates, the feasible candidate of least QEF error (first in base-3 order
// on ties). Margin: minimisers of neighbouring cells pressed onto their shared face or edge make
// slivers no move inside the cells repairs. Then back to index units (÷ spacing), clamped to
// [ε, size − ε]³ with ε = 1e-4·size. count = 0 gives ε in every coordinate.
// Output: x, y, z relative to the cell's lowest corner, voxel index units. Doubles throughout.
#pragma once
#include <cstdint>
#include <span>

#include "octree/ref/hermite.hpp"

namespace ivmesh::ref {

inline constexpr double kQefTruncation = 0.1;
inline constexpr double kCellMargin = 0.05;  // same as DualContext's general-path minimiser

// One cell (the shader's body, shared by the array version and by tests).
void qef_solve_one(const double* q, double size, const double spacing[3], double out[3]);

// Cells of edge `size` voxels (2^level).
void qef_solve(std::span<const double> qef, double size, const FieldParams& p, std::span<double> x,
               std::span<double> y, std::span<double> z, int slabs);

}  // namespace ivmesh::ref
