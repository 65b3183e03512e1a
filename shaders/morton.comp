// morton: flags the active cells of a range of Morton codes. Twin of ivmesh::ref::morton_keys
// (src/octree/ref/morton.cpp), which sorts instead: the same increasing key list comes out.
//
// flags[i] = 1 when Morton code base+i decodes to a cell (i, j, k) inside cx·cy·cz whose code1
// (or, in interval mode, code2) is mixed; then scan and compact (phase 1, base) write the codes of
// the flagged ones, so the level-0 list is sorted by key and sized by the device's count.
// Codes are packed 4 per uint32 (byte q of word w = cell 4w + q, row-major), as classify writes them.
// The code arrays are windows covering this range's z planes: cell c is byte c − code_base of the
// binding (code_base a multiple of 4, so words stay whole).
#version 450
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Code1 { uint code1[]; };
layout(std430, binding = 1) readonly buffer Code2 { uint code2[]; };
layout(std430, binding = 2) writeonly buffer Flags { uint flags[]; };

layout(push_constant) uniform Params {
  uint cx, cy, cz;  // cells per axis
  uint base;        // first Morton code of this range
  uint n;           // codes in this range
  uint interval;
  uint code_base;   // first cell of the code windows
} p;

uint compact3(uint v) {
  v &= 0x9249249u;
  v = (v | (v >> 2)) & 0x30C30C3u;
  v = (v | (v >> 4)) & 0x300F00Fu;
  v = (v | (v >> 8)) & 0x30000FFu;
  v = (v | (v >> 16)) & 0x3FFu;
  return v;
}

uint code_at(uint cell, bool second) {
  const uint c = cell - p.code_base;
  const uint w = second ? code2[c >> 2u] : code1[c >> 2u];
  return (w >> (8u * (c & 3u))) & 255u;
}

bool mixed(uint c) { return c != 0u && c != 255u; }

void main() {
  const uint t = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (t >= p.n) return;
  const uint m = p.base + t;
  const uint i = compact3(m), j = compact3(m >> 1u), k = compact3(m >> 2u);
  bool on = false;
  if (i < p.cx && j < p.cy && k < p.cz) {
    const uint c = i + p.cx * (j + p.cy * k);
    on = mixed(code_at(c, false));
    if (p.interval != 0u) on = on || mixed(code_at(c, true));
  }
  flags[t] = on ? 1u : 0u;
}
