// hermite (DESIGN §4 "Hermite data"): the level-0 octree cells and the crossings on their edges.
// Twin of shaders/hermite.comp, phase 0 (hermite_cells) and phase 1 (hermite); between them runs
// scan of the edge counts, so the slot arrays are sized by the device's own total.
//
// A cell (i, j, k) is given by its Morton key (ref/morton.hpp); corner b = dx | dy<<1 | dz<<2 is
// sample (i+dx, j+dy, k+dz). A corner is in when F ≥ α1 (and, in interval mode, F ≤ α2), like the
// mesher's sample states. A sign-change edge has one end in and one out; its 12 edges are taken in
// kCellEdge order (the order DualContext uses). Per sign-change edge, in that order:
//   t = (α − F_in)/(F_out − F_in), or 0.5 when F_out = F_in or t ∉ [0, 1] (α = α2 when the out end
//       is above α2, else α1); the crossing is exact, F being linear along a voxel edge.
//   pos = corner-relative index coordinates of the crossing (in [0, 1]³).
//   normal = the sample gradients gl, gh at the edge's low and high ends (central differences,
//       one-sided at the volume's edge, divided by the spacing: physical units), blended with
//       weights (1−u)/(el² + τ) and u/(eh² + τ), where u is the crossing's position from the low
//       end, d = (F_high − F_low)/spacing the exact derivative along the edge, el, eh the ends'
//       errors in predicting it and τ = 0.01·d² + 1e-300; then the along-edge component is set to d;
//       normalised; where its length is not > 1e-30, the edge direction from in to out. (Smooth
//       fields: the linear blend. Beside a sharp edge the end whose central difference straddles
//       the ridge is dropped, so the QEF keeps the edge sharp.)
// Arithmetic in double from the float samples: lavapipe and this file (no FMA contraction) agree
// bit for bit on +, −, ×, ÷ and sqrt (IEEE-exact on both).
#pragma once
#include <cstdint>
#include <span>

namespace ivmesh::ref {

// The surfaces and the sample spacing the per-cell kernels work with.
struct FieldParams {
  float alpha1 = 0, alpha2 = 0;
  bool interval = false;
  double spacing[3] = {1, 1, 1};
};

// The 12 edges of a cell as corner pairs (axis a edges first for a = x, y, z).
inline constexpr int kCellEdge[12][2] = {{0, 1}, {4, 5}, {2, 3}, {6, 7}, {0, 2}, {1, 3},
                                         {4, 6}, {5, 7}, {0, 4}, {2, 6}, {1, 5}, {3, 7}};

// In-corner mask of a cell from its codes (bit b: corner b in).
inline uint32_t in_mask(uint32_t code1, uint32_t code2, bool interval) {
  return interval ? (code1 & code2) : code1;
}
// Number of the cell's edges whose ends differ in the in-mask.
// The normal's direction at a crossing on a voxel edge along `axis` (see "normal" above): gl, gh
// the sample gradients at the edge's low and high ends, u the crossing's position from the low
// end, d = (F_high − F_low)/spacing the exact derivative along the edge. Shared by this twin and
// FieldSampler::crossing (shaders/hermite.comp repeats it).
inline void edge_consistent_gradient(const double gl[3], const double gh[3], double u, double d, int axis,
                                     double g[3]) {
  const double tiny = 1e-2 * d * d + 1e-300;
  const double el = gl[axis] - d, eh = gh[axis] - d;
  const double wl = (1.0 - u) / (el * el + tiny), wh = u / (eh * eh + tiny);
  const double ws = wl + wh;
  for (int a = 0; a < 3; ++a) g[a] = (wl * gl[a] + wh * gh[a]) / ws;
  g[axis] = d;
}

inline uint32_t sign_change_edges(uint32_t in) {
  uint32_t n = 0;
  for (const auto& e : kCellEdge) n += ((in >> e[0]) ^ (in >> e[1])) & 1u;
  return n;
}

// Phase 0, per key c: code1[c], code2[c] (interval mode; else 0), fmin[c], fmax[c] exactly as
// ref::classify computes them for that cell, and ecount[c] = sign-change edges of its in-mask.
void hermite_cells(std::span<const float> samples, int64_t nx, int64_t ny, const FieldParams& p,
                   std::span<const uint32_t> keys, std::span<uint32_t> code1, std::span<uint32_t> code2,
                   std::span<float> fmin, std::span<float> fmax, std::span<uint32_t> ecount, int slabs);

// Phase 1: with eoff = exclusive scan of ecount, slots eoff[c] … eoff[c]+ecount[c]−1 get cell c's
// crossings (pos = px,py,pz; unit normal = qx,qy,qz) in edge order.
void hermite(std::span<const float> samples, int64_t nx, int64_t ny, int64_t nz, const FieldParams& p,
             std::span<const uint32_t> keys, std::span<const uint32_t> code1, std::span<const uint32_t> code2,
             std::span<const uint32_t> eoff, std::span<double> px, std::span<double> py, std::span<double> pz,
             std::span<double> qx, std::span<double> qy, std::span<double> qz, int slabs);

}  // namespace ivmesh::ref
