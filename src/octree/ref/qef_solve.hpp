// qef_solve (DESIGN §4 "QEF"): per cell, the minimiser of its QEF sums (ref/qef_leaf.hpp layout).
// Twin of shaders/qef_solve.comp; also what the mesher places for regular voxel cells, on both
// backends, so `mesh --backend vulkan` and `--backend cpu` write the same file.
//
// Around the mass point x̄ = mass/count: x = x̄ + Σ_k v_k (v_kᵀ r)/w_k with r = Aᵀb − AᵀA x̄, over the
// eigenpairs (w_k, v_k) of AᵀA (cyclic Jacobi, at most 12 sweeps, stop when the off-diagonal
// square sum < 1e-30) whose singular value √w_k ≥ 0.1·σmax (truncation: keeps sharp features,
// stable on flat parts). Then back to index units (÷ spacing); a minimiser outside the cell
// [0, size]³ is replaced by the mass point, and the result is clamped to [ε, size − ε]³ with
// ε = 1e-4·size so no element degenerates onto a cell face. count = 0 gives ε in every coordinate.
// Output: x, y, z relative to the cell's lowest corner, voxel index units. Doubles throughout.
#pragma once
#include <cstdint>
#include <span>

#include "octree/ref/hermite.hpp"

namespace ivmesh::ref {

inline constexpr double kQefTruncation = 0.1;

// One cell (the shader's body, shared by the array version and by tests).
void qef_solve_one(const double* q, double size, const double spacing[3], double out[3]);

// Cells of edge `size` voxels (2^level).
void qef_solve(std::span<const double> qef, double size, const FieldParams& p, std::span<double> x,
               std::span<double> y, std::span<double> z, int slabs);

}  // namespace ivmesh::ref
