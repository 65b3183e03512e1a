// qef_leaf: per level-0 cell, the QEF sums of its Hermite slots. Twin of ivmesh::ref::qef_leaf
// (src/octree/ref/qef_leaf.cpp; layout in qef_leaf.hpp: 14 doubles a cell, points relative to the
// cell's corner and scaled by the spacing). `precise`: no fused operations, as in the twin.
// Chunked: invocation t handles cell first + t of the per-cell windows; slot e (eoff holds global
// slots) is element e − slot_base of the slot windows.
#version 450
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Eoff { uint eoff[]; };
layout(std430, binding = 1) readonly buffer Ecount { uint ecount[]; };
layout(std430, binding = 2) readonly buffer Px { double px[]; };
layout(std430, binding = 3) readonly buffer Py { double py[]; };
layout(std430, binding = 4) readonly buffer Pz { double pz[]; };
layout(std430, binding = 5) readonly buffer Qx { double qx[]; };
layout(std430, binding = 6) readonly buffer Qy { double qy[]; };
layout(std430, binding = 7) readonly buffer Qz { double qz[]; };
layout(std430, binding = 8) writeonly buffer Qef { double qef[]; };

layout(push_constant) uniform Params {
  double sx, sy, sz;
  uint n;
  uint first;      // the chunk's first cell in the per-cell windows
  uint slot_base;  // global index of the slot windows' first slot
} p;

void main() {
  const uint t = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (t >= p.n) return;
  const uint c = p.first + t;
  precise double q[14];
  for (uint k = 0u; k < 14u; ++k) q[k] = 0.0lf;
  const uint s0 = eoff[c] - p.slot_base, s1 = s0 + ecount[c];
  for (uint s = s0; s < s1; ++s) {
    precise double x = px[s] * p.sx, y = py[s] * p.sy, z = pz[s] * p.sz;
    const double nx = qx[s], ny = qy[s], nz = qz[s];
    q[0] += nx * nx;
    q[1] += nx * ny;
    q[2] += nx * nz;
    q[3] += ny * ny;
    q[4] += ny * nz;
    q[5] += nz * nz;
    precise double d = nx * x + ny * y + nz * z;
    q[6] += nx * d;
    q[7] += ny * d;
    q[8] += nz * d;
    q[9] += d * d;
    q[10] += x;
    q[11] += y;
    q[12] += z;
    q[13] += 1.0lf;
  }
  for (uint k = 0u; k < 14u; ++k) qef[14u * c + k] = q[k];
}
