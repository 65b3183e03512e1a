#include "octree/ref/select_merge.hpp"

#include <algorithm>
#include <vector>

#include "core/parallel.hpp"
#include "core/region.hpp"

namespace ivmesh::ref {

static_assert(kSelIn == st_in && kSelOut1 == st_out1 && kSelOut2 == st_out2, "shaders/select_merge.comp's states");

namespace {

// One state bit set (no kSelBlocked): every sample of the cell has that state.
bool single_state(uint32_t states) { return states != 0u && (states & (states - 1u)) == 0u; }

bool manifold(uint32_t in, const SelectParams& p) { return ((p.manifold[in >> 5u] >> (in & 31u)) & 1u) != 0u; }

}  // namespace

uint32_t level0_rule(uint32_t states, uint32_t in, const SelectParams& p) {
  if (single_state(states)) return states;
  const uint32_t outs = states & ~(1u << kSelIn);
  const bool one_surface = outs == (1u << kSelOut1) || outs == (1u << kSelOut2);
  return one_surface && manifold(in, p) ? states : (states | kSelBlocked);
}

uint32_t merge_rule(uint32_t states, uint32_t in, uint32_t flags, bool rim, bool below_min, const SelectParams& p) {
  if ((states & kSelBlocked) != 0u) return kSelBlocked;
  const bool one_state = single_state(states);
  if (one_state && (states & (1u << kSelIn)) == 0u) return states;  // empty: no elements, no limit
  if ((flags & kSelTooBig) != 0u) return states | kSelBlocked;
  if (one_state) return states;
  // Boundary cells on the volume's outer cell layer stay small: there the surface meets the cap
  // (tag 4) and the voxel cells' minimisers keep the rim on the clamped field's isosurface.
  if (rim) return states | kSelBlocked;
  // One surface only: no outer or volume-edge boundary, not both surfaces.
  const uint32_t outs = states & ~(1u << kSelIn);
  uint32_t surface = 0u;
  if (outs == (1u << kSelOut1)) surface = p.out1_surface;
  if (outs == (1u << kSelOut2)) surface = 2u;
  if (surface == 0u) return states | kSelBlocked;
  if ((flags & (surface == 1u ? kSelSafe1 : kSelSafe2)) == 0u) return states | kSelBlocked;
  if (!manifold(in, p)) return states | kSelBlocked;
  return (flags & kSelErrOk) != 0u || below_min ? states : (states | kSelBlocked);
}

namespace {

// The cell's own corner bit: corner (a&1, b&1, c&1) of its in-mask.
uint32_t corner_bit(uint32_t in, uint32_t a, uint32_t b, uint32_t c) {
  return ((in >> ((a & 1u) | ((b & 1u) << 1u) | ((c & 1u) << 2u))) & 1u) != 0u ? kSelCornerIn : 0u;
}

// Level-m cell (a, b, c): its 8 children (2a+dx, 2b+dy, 2c+dz) in the child grid of cx·cy·…
// cells; off[q] is child q's offset from child 0 (the offsets spare the CPU 16 multiplications a
// cell; the shader computes each index).
uint8_t merge_cell(const uint8_t* child, uint64_t cx, uint64_t cxy, const uint64_t off[8], uint32_t a, uint32_t b,
                   uint32_t c, uint32_t s, uint8_t flags, bool below_min, const SelectParams& p) {
  if ((a + 1u) * uint64_t(s) > p.nv[0] || (b + 1u) * uint64_t(s) > p.nv[1] || (c + 1u) * uint64_t(s) > p.nv[2])
    return uint8_t(kSelBlocked);  // not inside the volume's cells
  const uint8_t* child0 = &child[2u * a + cx * (2u * b) + cxy * (2u * c)];
  uint32_t st = 0u, in = 0u;
  for (uint32_t q = 0u; q < 8u; ++q) {
    const uint32_t w = child0[off[q]];
    st |= w & (kSelBlocked | 0x1Fu);
    in |= ((w & kSelCornerIn) != 0u ? 1u : 0u) << q;  // corner q of the cell is child q's own corner
  }
  const bool rim = a == 0u || b == 0u || c == 0u || (a + 1u) * s == p.nv[0] || (b + 1u) * s == p.nv[1] ||
                   (c + 1u) * s == p.nv[2];
  return uint8_t(merge_rule(st, in, flags, rim, below_min, p) | corner_bit(in, a, b, c));
}

}  // namespace

// Level-0 cell (i, j, k): the states of its 8 corners, at extended samples (i+1+dx, j+1+dy,
// k+1+dz), corner q = dx + 2dy + 4dz. Each row's four sample rows are folded into per-column codes
// first, and a cell is its two columns' codes: the shader reads each cell's eight corners; the same
// states, bits and rule, at a quarter of the CPU's reads.
void select_level0(std::span<const uint8_t> states, const SelectParams& p, std::span<uint8_t> out, int slabs) {
  const uint64_t ex = p.nv[0] + 3u, exy = ex * (p.nv[1] + 3u);
  parallel_slabs(p.nv[2], slabs, [&](int, size_t kb, size_t ke) {
    const uint32_t nx = p.nv[0], ny = p.nv[1];
    std::vector<uint8_t> col_states(nx + 1u), col_in(nx + 1u);
    for (uint32_t k = uint32_t(kb); k < uint32_t(ke); ++k)
      for (uint32_t j = 0; j < ny; ++j) {
        const uint8_t* r = &states[1 + ex * (j + 1) + exy * (k + 1)];  // corner 0 of cell (0, j, k)
        const uint8_t *r10 = r + ex, *r01 = r + exy, *r11 = r + ex + exy;
        // Column x: its corners (dy, dz) are corner bits 2dy + 4dz of the cells on its two sides.
        for (uint32_t x = 0; x <= nx; ++x) {
          col_states[x] = uint8_t((1u << r[x]) | (1u << r10[x]) | (1u << r01[x]) | (1u << r11[x]));
          col_in[x] = uint8_t(uint32_t(r[x] == kSelIn) | uint32_t(r10[x] == kSelIn) << 2u |
                              uint32_t(r01[x] == kSelIn) << 4u | uint32_t(r11[x] == kSelIn) << 6u);
        }
        uint8_t* row = &out[nx * (j + uint64_t(ny) * k)];
        for (uint32_t i = 0; i < nx; ++i) {
          const uint32_t st = uint32_t(col_states[i] | col_states[i + 1u]);
          const uint32_t in = uint32_t(col_in[i]) | uint32_t(col_in[i + 1u]) << 1u;
          row[i] = uint8_t(level0_rule(st, in, p) | corner_bit(in, i, j, k));
        }
      }
  });
}

void select_merge(std::span<const uint8_t> child, std::span<const uint8_t> flags, int m, bool below_min,
                  const SelectParams& p, std::span<uint8_t> out, int slabs) {
  const uint32_t dx = select_cells(p.nv[0], m), dy = select_cells(p.nv[1], m), dz = select_cells(p.nv[2], m);
  const uint64_t cx = select_cells(p.nv[0], m - 1), cxy = cx * select_cells(p.nv[1], m - 1);
  uint64_t off[8];
  for (uint32_t q = 0u; q < 8u; ++q) off[q] = (q & 1u) + cx * ((q >> 1u) & 1u) + cxy * (q >> 2u);
  const uint32_t s = 1u << m;
  parallel_slabs(dz, slabs, [&](int, size_t cb, size_t ce) {
    for (uint32_t c = uint32_t(cb); c < uint32_t(ce); ++c)
      for (uint32_t b = 0; b < dy; ++b)
        for (uint32_t a = 0; a < dx; ++a) {
          const size_t g = a + dx * (b + uint64_t(dy) * c);
          out[g] = merge_cell(child.data(), cx, cxy, off, a, b, c, s, flags[g], below_min, p);
        }
  });
}

}  // namespace ivmesh::ref
