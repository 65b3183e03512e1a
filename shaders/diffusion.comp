// diffusion: one explicit Perona–Malik step. Twin of ivmesh::ref::diffusion_step
// (src/preprocess/ref/diffusion.cpp; what and why in diffusion.hpp): the neighbours in the order
// −x, +x, −y, +y, −z, +z, the conductance from exp_neg (exp_neg.glsl), the same flushes, float
// arithmetic. Chunked in z-slabs as bilateral.comp (halo 1).
#version 450
#extension GL_GOOGLE_include_directive : require
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer In { float f[]; };
layout(std430, binding = 1) writeonly buffer Out { float o[]; };

layout(push_constant) uniform Params {
  uint nx, ny, nz;
  uint n;      // output samples in this slab
  uint first;  // the slab's first output sample
  uint in_base, out_base;
  float c;     // 1 / K^2
} p;

#include "exp_neg.glsl"

const float kDiffusionStep = 0.142857149;

float flux(float u, uint q, float s) {
  precise float d = flush_tiny(f[q - p.in_base]) - u;
  d = flush_tiny(d);
  precise float d2 = d * d;
  precise float a = flush_tiny(d2) * p.c;
  precise float g = exp_neg(flush_tiny(a));
  precise float r = s + g * d;
  return flush_tiny(r);
}

void main() {
  const uint t = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (t >= p.n) return;
  const uint s = p.first + t;
  const uint x = s % p.nx, y = (s / p.nx) % p.ny, z = s / (p.nx * p.ny), plane = p.nx * p.ny;
  const float u = flush_tiny(f[s - p.in_base]);
  float acc = 0.0;
  if (x > 0u) acc = flux(u, s - 1u, acc);
  if (x + 1u < p.nx) acc = flux(u, s + 1u, acc);
  if (y > 0u) acc = flux(u, s - p.nx, acc);
  if (y + 1u < p.ny) acc = flux(u, s + p.nx, acc);
  if (z > 0u) acc = flux(u, s - plane, acc);
  if (z + 1u < p.nz) acc = flux(u, s + plane, acc);
  precise float r = u + acc * kDiffusionStep;
  o[s - p.out_base] = flush_tiny(r);
}
