// classify: per cell, the corner sign codes (one byte per surface) and the min/max of the 8 corner
// samples. Twin of ivmesh::ref::classify (src/octree/ref/classify.cpp), same operation order.
//
// One invocation handles 4 consecutive cells of the slab and writes one uint32 of packed codes
// (cell 4t+q in byte q), so no 8-bit storage feature is needed and no two invocations share a word.
// The sample buffer holds the slab's sample planes (cells' planes + 1): the host splits volumes
// larger than maxStorageBufferRange into z-slabs with one plane of overlap.
// Corner bit b = dx | dy<<1 | dz<<2; code1 bit set iff F >= alpha1, code2 bit set iff F <= alpha2
// (code2 only in interval mode). min/max use the explicit `v < m ? v : m` selects of the twin.
#version 450
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Samples { float f[]; };
layout(std430, binding = 1) writeonly buffer Code1 { uint code1[]; };
layout(std430, binding = 2) writeonly buffer Code2 { uint code2[]; };
layout(std430, binding = 3) writeonly buffer Fmin { float fmin[]; };
layout(std430, binding = 4) writeonly buffer Fmax { float fmax[]; };

layout(push_constant) uniform Params {
  uint nx;        // samples per row
  uint ny;        // rows per plane
  uint ncells;    // cells in this slab: (nx-1)(ny-1)*cell planes
  uint interval;  // 1: also write code2
  float alpha1;
  float alpha2;
} p;

void main() {
  const uint t = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  const uint first = t * 4u;
  if (first >= p.ncells) return;
  const uint cx = p.nx - 1u, cy = p.ny - 1u;
  const uint sx = 1u, sy = p.nx, sz = p.nx * p.ny;
  uint word1 = 0u, word2 = 0u;
  for (uint q = 0u; q < 4u; ++q) {
    const uint c = first + q;
    if (c >= p.ncells) break;
    const uint i = c % cx;
    const uint r = c / cx;
    const uint j = r % cy;
    const uint k = r / cy;
    const uint s = i + p.nx * (j + p.ny * k);
    float v[8];
    v[0] = f[s];
    v[1] = f[s + sx];
    v[2] = f[s + sy];
    v[3] = f[s + sx + sy];
    v[4] = f[s + sz];
    v[5] = f[s + sx + sz];
    v[6] = f[s + sy + sz];
    v[7] = f[s + sx + sy + sz];
    uint c1 = 0u, c2 = 0u;
    float mn = v[0], mx = v[0];
    for (uint b = 0u; b < 8u; ++b) {
      c1 |= (v[b] >= p.alpha1 ? 1u : 0u) << b;
      c2 |= (v[b] <= p.alpha2 ? 1u : 0u) << b;
    }
    for (uint b = 1u; b < 8u; ++b) {
      mn = v[b] < mn ? v[b] : mn;
      mx = v[b] > mx ? v[b] : mx;
    }
    word1 |= c1 << (8u * q);
    word2 |= c2 << (8u * q);
    fmin[c] = mn;
    fmax[c] = mx;
  }
  code1[t] = word1;
  if (p.interval != 0u) code2[t] = word2;
}
