// bilateral: the bilateral filter of a volume. Twin of ivmesh::ref::bilateral
// (src/preprocess/ref/bilateral.cpp; what and why in bilateral.hpp): the taps in table order, the
// same float weights from exp_neg (exp_neg.glsl), flushes and sums, the division in double.
// Chunked in z-slabs: invocation t makes output sample first + t; sample s of the volume is
// element s − in_base of the input window (the slab's planes and their halo), output sample s
// element s − out_base of the output window.
#version 450
#extension GL_GOOGLE_include_directive : require
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer In { float f[]; };
layout(std430, binding = 1) readonly buffer Taps { int taps[]; };  // dx, dy, dz, weight bits
layout(std430, binding = 2) writeonly buffer Out { float o[]; };

layout(push_constant) uniform Params {
  uint nx, ny, nz;
  uint n;      // output samples in this slab
  uint first;  // the slab's first output sample
  uint in_base, out_base;
  float rc;    // 1 / (2 sigma_r^2)
  uint ntaps;
} p;

#include "exp_neg.glsl"

void main() {
  const uint t = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (t >= p.n) return;
  const uint s = p.first + t;
  const int x = int(s % p.nx), y = int((s / p.nx) % p.ny), z = int(s / (p.nx * p.ny));
  const float fp = flush_tiny(f[s - p.in_base]);
  precise float sw = 0.0, swf = 0.0;
  for (uint i = 0u; i < p.ntaps; ++i) {
    const int qx = x + taps[4u * i], qy = y + taps[4u * i + 1u], qz = z + taps[4u * i + 2u];
    if (qx < 0 || qx >= int(p.nx) || qy < 0 || qy >= int(p.ny) || qz < 0 || qz >= int(p.nz)) continue;
    const float fq = flush_tiny(f[uint(qx) + p.nx * (uint(qy) + p.ny * uint(qz)) - p.in_base]);
    precise float d = fq - fp;
    precise float d2 = d * d;
    precise float a = flush_tiny(d2) * p.rc;
    precise float w = intBitsToFloat(taps[4u * i + 3u]) * exp_neg(flush_tiny(a));
    sw = sw + w;
    precise float acc = swf + w * fq;
    swf = flush_tiny(acc);
  }
  precise double r = double(swf) / double(sw);
  o[s - p.out_base] = abs(r) < double(kTiny) ? 0.0 : float(r);
}
