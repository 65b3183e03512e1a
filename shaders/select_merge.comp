// select_merge: leaf selection's bottom-up merge, one byte per cell of a level's dense grid,
// packed 4 to a word. Twin of ivmesh::ref::select_level0 (phase 0) and ivmesh::ref::select_merge
// (phase 1) in src/octree/ref/select_merge.cpp; the bytes, flags and rules are defined in
// select_merge.hpp.
// phase 0: level 0 from the extended sample-state bytes.
// phase 1: level m from the child level's bytes and one flags byte per cell.
// Byte arrays are read 4 to a word, little-endian. Chunked dispatch (select_device.cpp) over
// ranges of output words: invocation t writes word first + t (global index; cells 4w … 4w+3 that
// are below `cells`) as element first + t − out_base of the output window; input byte e (global)
// is byte e − in_base of its window, flags byte g is g − flag_base of its window.
#version 450
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer In { uint win[]; };
layout(std430, binding = 1) readonly buffer Flags { uint wflags[]; };
layout(std430, binding = 2) writeonly buffer Out { uint wout[]; };

layout(push_constant) uniform Params {
  uint manifold[8];   // bit i of word i/32: corner-in mask i gives one disk
  uint nvx, nvy, nvz;  // the volume's cells per axis
  uint dx, dy;         // this level's cells per row, rows per plane
  uint cx, cy;         // phase 0: extended samples per row, rows per plane; phase 1: the child grid's
  uint s;              // cell edge 2^m, voxels
  uint phase, out1_surface, below_min;
  uint cells;  // this level's cells
  uint n, first, in_base, flag_base, out_base;
} p;

const uint kSelBlocked = 0x80u, kSelCornerIn = 0x20u;
const uint kSelSafe1 = 1u, kSelSafe2 = 2u, kSelErrOk = 4u, kSelTooBig = 8u;
const uint kSelIn = 0u, kSelOut1 = 1u, kSelOut2 = 2u;  // PointState (core/region.hpp)

bool single_state(uint states) { return states != 0u && (states & (states - 1u)) == 0u; }

bool manifold(uint in_) { return ((p.manifold[in_ >> 5u] >> (in_ & 31u)) & 1u) != 0u; }

uint level0_rule(uint states, uint in_) {
  if (single_state(states)) return states;
  const uint outs = states & ~(1u << kSelIn);
  const bool one_surface = outs == (1u << kSelOut1) || outs == (1u << kSelOut2);
  return one_surface && manifold(in_) ? states : (states | kSelBlocked);
}

uint merge_rule(uint states, uint in_, uint flags, bool rim, bool below_min) {
  if ((states & kSelBlocked) != 0u) return kSelBlocked;
  const bool one_state = single_state(states);
  if (one_state && (states & (1u << kSelIn)) == 0u) return states;
  if ((flags & kSelTooBig) != 0u) return states | kSelBlocked;
  if (one_state) return states;
  if (rim) return states | kSelBlocked;
  const uint outs = states & ~(1u << kSelIn);
  uint surface = 0u;
  if (outs == (1u << kSelOut1)) surface = p.out1_surface;
  if (outs == (1u << kSelOut2)) surface = 2u;
  if (surface == 0u) return states | kSelBlocked;
  if ((flags & (surface == 1u ? kSelSafe1 : kSelSafe2)) == 0u) return states | kSelBlocked;
  if (!manifold(in_)) return states | kSelBlocked;
  return (flags & kSelErrOk) != 0u || below_min ? states : (states | kSelBlocked);
}

uint byte_at(uint e) { return (win[e >> 2u] >> (8u * (e & 3u))) & 0xFFu; }
uint flag_at(uint e) { return (wflags[e >> 2u] >> (8u * (e & 3u))) & 0xFFu; }

uint corner_bit(uint in_, uint a, uint b, uint c) {
  return ((in_ >> ((a & 1u) | ((b & 1u) << 1u) | ((c & 1u) << 2u))) & 1u) != 0u ? kSelCornerIn : 0u;
}

uint level0_cell(uint i, uint j, uint k) {
  uint st = 0u, in_ = 0u;
  for (uint q = 0u; q < 8u; ++q) {
    const uint x = i + 1u + (q & 1u), y = j + 1u + ((q >> 1u) & 1u), z = k + 1u + (q >> 2u);
    const uint s = byte_at(x + p.cx * (y + p.cy * z) - p.in_base);
    st |= 1u << s;
    in_ |= uint(s == kSelIn) << q;
  }
  return level0_rule(st, in_) | corner_bit(in_, i, j, k);
}

uint merge_cell(uint a, uint b, uint c, uint flags) {
  if ((a + 1u) * p.s > p.nvx || (b + 1u) * p.s > p.nvy || (c + 1u) * p.s > p.nvz) return kSelBlocked;
  uint st = 0u, in_ = 0u;
  for (uint q = 0u; q < 8u; ++q) {
    const uint x = 2u * a + (q & 1u), y = 2u * b + ((q >> 1u) & 1u), z = 2u * c + (q >> 2u);
    const uint w = byte_at(x + p.cx * (y + p.cy * z) - p.in_base);
    st |= w & (kSelBlocked | 0x1Fu);
    in_ |= ((w & kSelCornerIn) != 0u ? 1u : 0u) << q;
  }
  const bool rim = a == 0u || b == 0u || c == 0u || (a + 1u) * p.s == p.nvx || (b + 1u) * p.s == p.nvy ||
                   (c + 1u) * p.s == p.nvz;
  return merge_rule(st, in_, flags, rim, p.below_min != 0u) | corner_bit(in_, a, b, c);
}

void main() {
  const uint t = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (t >= p.n) return;
  const uint w = p.first + t;
  uint word = 0u;
  for (uint e = 0u; e < 4u && 4u * w + e < p.cells; ++e) {
    const uint g = 4u * w + e;
    const uint a = g % p.dx, r = g / p.dx, b = r % p.dy, c = r / p.dy;
    const uint v = p.phase == 0u ? level0_cell(a, b, c) : merge_cell(a, b, c, flag_at(g - p.flag_base));
    word |= v << (8u * e);
  }
  wout[w - p.out_base] = word;
}
