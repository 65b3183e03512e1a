// reduce_level: level l+1 from the Morton-sorted cells of level l, a segmented reduction over
// each run of siblings. Twin of ivmesh::ref::reduce_heads (phase 0) and ivmesh::ref::reduce_level
// (phase 1) in src/octree/ref/reduce_level.cpp; definitions in reduce_level.hpp.
// phase 0: heads[i] = first child of its parent. Between the phases the host runs scan and
//   compact over the heads, so `starts` (the parents' first children) is sized on the device.
// phase 1: one invocation per parent reduces its children in key order (no atomics).
// Chunked dispatch (octree_device.cpp): every binding is a window of its array.
//   phase 0: invocation t writes heads[t]; its child is in_key[first + t], where the key window
//     starts `first` elements before the chunk (0 for the first chunk, else enough to see the
//     previous child).
//   phase 1: invocation t reduces parent first + t of the parent windows (starts included, which
//     reaches one parent past the chunk when there is one); starts holds global child indices,
//     child c is element c − child_base of the child windows, and n is the global index one past
//     the chunk's last child.
#version 450
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer InKey { uint in_key[]; };
layout(std430, binding = 1) readonly buffer InCode1 { uint in_code1[]; };
layout(std430, binding = 2) readonly buffer InCode2 { uint in_code2[]; };
layout(std430, binding = 3) readonly buffer InFmin { float in_fmin[]; };
layout(std430, binding = 4) readonly buffer InFmax { float in_fmax[]; };
layout(std430, binding = 5) readonly buffer InQef { double in_qef[]; };
layout(std430, binding = 6) readonly buffer InErr { double in_err[]; };
layout(std430, binding = 7) buffer Starts { uint starts[]; };  // phase 0: heads (out)
layout(std430, binding = 8) writeonly buffer OutKey { uint out_key[]; };
layout(std430, binding = 9) writeonly buffer OutCode1 { uint out_code1[]; };
layout(std430, binding = 10) writeonly buffer OutCode2 { uint out_code2[]; };
layout(std430, binding = 11) writeonly buffer OutMid1 { uint out_mid1[]; };
layout(std430, binding = 12) writeonly buffer OutMid2 { uint out_mid2[]; };
layout(std430, binding = 13) writeonly buffer OutSafe { uint out_safe[]; };
layout(std430, binding = 14) writeonly buffer OutFmin { float out_fmin[]; };
layout(std430, binding = 15) writeonly buffer OutFmax { float out_fmax[]; };
layout(std430, binding = 16) writeonly buffer OutQef { double out_qef[]; };
layout(std430, binding = 17) writeonly buffer OutErrc { double out_errc[]; };

layout(push_constant) uniform Params {
  double sx, sy, sz;
  double child_size;  // voxels
  uint n;             // children
  uint np;            // parents (phase 1)
  uint interval;
  uint phase;
  uint first;       // see above
  uint child_base;  // phase 1: global index of the child windows' first child
} p;

bool topology_safe(uint mid) {
  for (uint g = 0u; g < 27u; ++g) {
    const uint gx = g % 3u, gy = (g / 3u) % 3u, gz = g / 9u;
    const uint free_mask = (gx == 1u ? 1u : 0u) | (gy == 1u ? 2u : 0u) | (gz == 1u ? 4u : 0u);
    if (free_mask == 0u) continue;
    const uint s = (mid >> g) & 1u;
    bool ok = false;
    for (uint c = 0u; c < 8u; ++c) {
      if ((c & ~free_mask) != 0u) continue;
      const uint x = (free_mask & 1u) != 0u ? 2u * (c & 1u) : gx;
      const uint y = (free_mask & 2u) != 0u ? 2u * ((c >> 1u) & 1u) : gy;
      const uint z = (free_mask & 4u) != 0u ? 2u * ((c >> 2u) & 1u) : gz;
      if (((mid >> (x + 3u * y + 9u * z)) & 1u) == s) ok = true;
    }
    if (!ok) return false;
  }
  return true;
}

uint corner_code(uint mid) {
  uint code = 0u;
  for (uint b = 0u; b < 8u; ++b) {
    const uint g = 2u * (b & 1u) + 6u * ((b >> 1u) & 1u) + 18u * ((b >> 2u) & 1u);
    code |= ((mid >> g) & 1u) << b;
  }
  return code;
}

uint place_child(uint mid, uint o, uint code) {
  for (uint b = 0u; b < 8u; ++b) {
    const uint g = ((o & 1u) + (b & 1u)) + 3u * (((o >> 1u) & 1u) + ((b >> 1u) & 1u)) +
                   9u * (((o >> 2u) & 1u) + ((b >> 2u) & 1u));
    mid = (mid & ~(1u << g)) | (((code >> b) & 1u) << g);
  }
  return mid;
}

void main() {
  const uint t = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (p.phase == 0u) {
    if (t >= p.n) return;
    const uint i = p.first + t;  // 0 only for the array's first child
    starts[t] = (i == 0u || (in_key[i] >> 3u) != (in_key[i - 1u] >> 3u)) ? 1u : 0u;
    return;
  }
  if (t >= p.np) return;
  const uint pi = p.first + t;
  const uint c0 = starts[pi] - p.child_base, c1 = (t + 1u < p.np ? starts[pi + 1u] : p.n) - p.child_base;
  precise double q[14];
  for (uint k = 0u; k < 14u; ++k) q[k] = 0.0lf;
  float mn = in_fmin[c0], mx = in_fmax[c0];
  double em = in_err[c0];
  const uint all27 = (1u << 27u) - 1u;
  const uint o0 = in_key[c0] & 7u;
  uint m1 = ((in_code1[c0] >> (7u - o0)) & 1u) != 0u ? all27 : 0u;
  uint m2 = ((in_code2[c0] >> (7u - o0)) & 1u) != 0u ? all27 : 0u;
  for (uint c = c0; c < c1; ++c) {
    const uint o = in_key[c] & 7u;
    precise double d[3] = double[3](double(o & 1u) * p.child_size * p.sx, double((o >> 1u) & 1u) * p.child_size * p.sy,
                                    double((o >> 2u) & 1u) * p.child_size * p.sz);
    double s[14];
    for (uint k = 0u; k < 14u; ++k) s[k] = in_qef[14u * c + k];
    precise double ad0 = s[0] * d[0] + s[1] * d[1] + s[2] * d[2];
    precise double ad1 = s[1] * d[0] + s[3] * d[1] + s[4] * d[2];
    precise double ad2 = s[2] * d[0] + s[4] * d[1] + s[5] * d[2];
    precise double datb = d[0] * s[6] + d[1] * s[7] + d[2] * s[8];
    precise double dad = d[0] * ad0 + d[1] * ad1 + d[2] * ad2;
    for (uint k = 0u; k < 6u; ++k) q[k] += s[k];
    q[6] += s[6] + ad0;
    q[7] += s[7] + ad1;
    q[8] += s[8] + ad2;
    q[9] += s[9] + 2.0lf * datb + dad;
    q[10] += s[10] + s[13] * d[0];
    q[11] += s[11] + s[13] * d[1];
    q[12] += s[12] + s[13] * d[2];
    q[13] += s[13];
    mn = in_fmin[c] < mn ? in_fmin[c] : mn;
    mx = in_fmax[c] > mx ? in_fmax[c] : mx;
    em = in_err[c] > em ? in_err[c] : em;
    m1 = place_child(m1, o, in_code1[c]);
    m2 = place_child(m2, o, in_code2[c]);
  }
  const bool interval = p.interval != 0u;
  if (!interval) m2 = 0u;
  out_key[pi] = in_key[c0] >> 3u;
  out_mid1[pi] = m1;
  out_mid2[pi] = m2;
  out_code1[pi] = corner_code(m1);
  out_code2[pi] = corner_code(m2);
  out_safe[pi] = (topology_safe(m1) ? 1u : 0u) | (interval && topology_safe(m2) ? 2u : 0u);
  out_fmin[pi] = mn;
  out_fmax[pi] = mx;
  out_errc[pi] = em;
  for (uint k = 0u; k < 14u; ++k) out_qef[14u * pi + k] = q[k];
}
