// scan: exclusive prefix sum of a uint32 array (mod 2^32), multi-level. Twin of ivmesh::ref::scan.
//
// phase 0 (block scan): each workgroup scans a block of 16·WG elements (16 consecutive ones per
//   invocation, few barriers per element; the host's k_scan_items matches), then a
//   Hillis–Steele scan of the invocation sums in shared memory), writes the block-local exclusive
//   scan to `o` and the block's total to sums[block].
// phase 1 (add): o[i] += sums[block of i], where `sums` now holds the scanned block totals.
// The host scans the block sums with the same two phases recursively until one block remains; that
// block's total is the array's total. Integer addition, so the result is independent of scheduling.
// carry: added to every output of phase 0, so an array scanned in windows (each bound as its own
//   descriptor range) continues the previous windows' total; the block sums never include it.
#version 450
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer In { uint a[]; };
layout(std430, binding = 1) buffer Out { uint o[]; };
layout(std430, binding = 2) buffer Sums { uint sums[]; };

layout(push_constant) uniform Params {
  uint n;      // elements at this level
  uint phase;  // 0: block scan, 1: add scanned block sums
  uint carry;  // phase 0: added to every output (the total of the windows before this one)
} p;

const uint ITEMS = 16u;
shared uint s[gl_WorkGroupSize.x];

void main() {
  const uint wg = gl_WorkGroupSize.x;
  const uint block = gl_WorkGroupID.x + gl_WorkGroupID.y * gl_NumWorkGroups.x;
  const uint t = gl_LocalInvocationID.x;
  if (block * (ITEMS * wg) >= p.n) return;  // surplus workgroups of a 2D grid (uniform per group)
  const uint first = block * (ITEMS * wg) + ITEMS * t;
  if (p.phase == 1u) {
    const uint add = sums[block];
    for (uint q = 0u; q < ITEMS; ++q)
      if (first + q < p.n) o[first + q] += add;
    return;
  }
  uint v[ITEMS];
  uint run = 0u;
  for (uint q = 0u; q < ITEMS; ++q) {
    const uint x = first + q < p.n ? a[first + q] : 0u;
    v[q] = run;
    run += x;
  }
  s[t] = run;
  barrier();
  for (uint d = 1u; d < wg; d <<= 1u) {
    const uint y = t >= d ? s[t - d] : 0u;
    barrier();
    s[t] += y;
    barrier();
  }
  const uint before = t > 0u ? s[t - 1u] : 0u;
  for (uint q = 0u; q < ITEMS; ++q)
    if (first + q < p.n) o[first + q] = p.carry + before + v[q];
  if (t == wg - 1u) sums[block] = s[t];
}
