// decimate: the sample view of the next octree level for error_eq5, a pure copy (no arithmetic):
//   out(i, j, k) = in(min(2i, mx−1), min(2j, my−1), min(2k, mz−1))
// with in an mx·my·mz view and out (mx/2+1)·(my/2+1)·(mz/2+1). Starting from the volume (the
// view of level 1, stride 1), view l holds the sample at min(v·2^(l−1), n−1) per axis: the lattice
// error_eq5 reads at level l (see error_eq5.comp). Twin of ivmesh::ref::decimate
// (src/octree/ref/decimate.cpp).
// Chunked over output z planes: invocation t writes output first + t (global index) as element
// first + t − out_base of the output window; input sample s is element s − in_base of its window.
#version 450
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer In { float fin[]; };
layout(std430, binding = 1) writeonly buffer Out { float fout[]; };

layout(push_constant) uniform Params {
  uint mx, my, mz;  // input view samples per axis
  uint ox, oy;      // output view samples per row, rows per plane
  uint n;           // outputs in this chunk
  uint first;       // global index of the chunk's first output
  uint in_base;     // global index of the input window's first sample
  uint out_base;    // global index of the output window's first sample
} p;

void main() {
  const uint t = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (t >= p.n) return;
  const uint o = p.first + t;
  const uint i = o % p.ox, r = o / p.ox, j = r % p.oy, k = r / p.oy;
  const uint x = min(2u * i, p.mx - 1u), y = min(2u * j, p.my - 1u), z = min(2u * k, p.mz - 1u);
  fout[o - p.out_base] = fin[x + p.mx * (y + p.my * z) - p.in_base];
}
