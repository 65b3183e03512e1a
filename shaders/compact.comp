// compact: the increasing list of flagged cell indices. Twin of ivmesh::ref::active_flags (phase 0)
// and ivmesh::ref::compact (phase 1).
//
// phase 0 (flags): flags[i] = 1 if cell i is active (its code1 is mixed, or in interval mode its
//   code2 is mixed; "mixed" = neither 0 nor 255), else 0. Codes are packed 4 per uint32.
// phase 1 (write): with offsets = exclusive scan of flags, out[offsets[i]] = base + i for every
//   flagged i. The output size is the scan total, read back from the device before this phase.
//   The output may be a window of a larger array: element offsets[i] − out_base of the binding.
// Indices are uint32: enough for volumes of up to 2^32-1 cells (about 1625^3 samples).
#version 450
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Code1 { uint code1[]; };
layout(std430, binding = 1) readonly buffer Code2 { uint code2[]; };
layout(std430, binding = 2) buffer Flags { uint flags[]; };
layout(std430, binding = 3) readonly buffer Offsets { uint offsets[]; };
layout(std430, binding = 4) writeonly buffer Out { uint outv[]; };

layout(push_constant) uniform Params {
  uint n;         // cells in this slab
  uint base;      // global index of the slab's first cell
  uint interval;  // 1: code2 counts too
  uint phase;     // 0: flags, 1: write
  uint out_base;  // phase 1: the array index of the output window's first element
} p;

bool mixed(uint c) { return c != 0u && c != 255u; }

void main() {
  const uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (i >= p.n) return;
  if (p.phase == 0u) {
    const uint shift = 8u * (i & 3u);
    const uint c1 = (code1[i >> 2u] >> shift) & 255u;
    bool on = mixed(c1);
    if (p.interval != 0u) on = on || mixed((code2[i >> 2u] >> shift) & 255u);
    flags[i] = on ? 1u : 0u;
  } else if (flags[i] != 0u) {
    outv[offsets[i] - p.out_base] = p.base + i;
  }
}
