// classify (DESIGN §3): per cell, the corner sign code of each surface and the min/max of its 8
// corner samples. Twin of shaders/classify.comp: same inputs, outputs and operation order, so the
// two are compared element by element; also the production path without a GPU.
//
// Volume nx·ny·nz samples, x fastest. Cell (i,j,k), 0 ≤ i < nx−1 etc., has index
// c = i + (nx−1)(j + (ny−1)k) and corners (i+dx, j+dy, k+dz) with corner bit b = dx | dy<<1 | dz<<2.
//   code1[c] bit b set iff F(corner b) ≥ alpha1
//   code2[c] bit b set iff F(corner b) ≤ alpha2   (interval mode only; otherwise not touched)
//   fmin[c], fmax[c]: m = F(corner 0), then m = v < m ? v : m (resp. v > m) for corners 1..7.
// No arithmetic on samples, so results are exact; the fixed select order also fixes which zero
// (+0 or −0) a min/max returns.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>

namespace ivmesh::ref {

struct ClassifyParams {
  float alpha1 = 0;      // code1: F ≥ alpha1
  float alpha2 = 0;      // code2: F ≤ alpha2 (interval mode)
  bool interval = false;
};

// Cells of a volume with sample dims nx, ny, nz (0 when any dim < 2).
inline size_t cell_count(int64_t nx, int64_t ny, int64_t nz) {
  if (nx < 2 || ny < 2 || nz < 2) return 0;
  return size_t(nx - 1) * size_t(ny - 1) * size_t(nz - 1);
}

// A code with some corners in and some out: the surface crosses the cell.
inline bool mixed(uint8_t code) { return code != 0 && code != 255; }
// Active: the cell holds a piece of some surface (code1 mixed, or in interval mode code2 mixed).
inline bool is_active(uint8_t code1, uint8_t code2, bool interval) {
  return mixed(code1) || (interval && mixed(code2));
}
// Interior: all 8 corners are in (F ≥ alpha1, and in interval mode also F ≤ alpha2).
inline bool is_interior(uint8_t code1, uint8_t code2, bool interval) {
  return code1 == 255 && (!interval || code2 == 255);
}

// Classifies all cells. samples has nx·ny·nz values; code1, fmin, fmax have cell_count() entries,
// code2 too in interval mode (it may be empty otherwise). Rows of cells are split into `slabs`
// contiguous parts run in parallel; the output does not depend on `slabs`.
void classify(std::span<const float> samples, int64_t nx, int64_t ny, int64_t nz, const ClassifyParams& params,
              std::span<uint8_t> code1, std::span<uint8_t> code2, std::span<float> fmin, std::span<float> fmax,
              int slabs);

}  // namespace ivmesh::ref
