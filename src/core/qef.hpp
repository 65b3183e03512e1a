// Quadratic error function of dual contouring (DESIGN §4): minimise Σ (nᵢ·(x − pᵢ))². Stores AᵀA (6),
// Aᵀb (3), bᵀb, the mass-point sum and the count, with points relative to the cell's own corner to
// avoid cancellation. Solved around the mass point with a Jacobi eigen-decomposition, truncating
// singular values below `truncation · σmax` (keeps sharp edges/corners, stable on flat regions).
#pragma once
#include "core/vec3.hpp"

namespace ivmesh {

struct Qef {
  double ata[6] = {0, 0, 0, 0, 0, 0};  // xx xy xz yy yz zz
  double atb[3] = {0, 0, 0};
  double btb = 0;
  double mass[3] = {0, 0, 0};
  int count = 0;

  void add(Vec3 p, Vec3 n);
  void merge(const Qef& o);
  Vec3 mass_point() const;
  // Minimiser (relative coordinates, like the points added).
  Vec3 solve(double truncation = 0.1) const;
  // The minimiser constrained to the box [lo, hi] (DESIGN §4: "replaced by the cell-constrained
  // one"): the free minimiser when inside, else the best over the box's faces, edges and corners.
  Vec3 solve_in_box(Vec3 lo, Vec3 hi, double truncation = 0.1) const;
  // Σ (nᵢ·(x − pᵢ))² at x.
  double error(Vec3 x) const;
};

// Symmetric 3×3 eigen-decomposition by cyclic Jacobi: a = V diag(w) Vᵀ, columns of V eigenvectors.
void eigen_sym3(const double a[6], double w[3], double v[3][3]);

}  // namespace ivmesh
