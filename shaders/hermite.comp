// hermite: the level-0 octree cells (phase 0) and the crossings on their sign-change edges
// (phase 1). Twin of ivmesh::ref::hermite_cells and ivmesh::ref::hermite
// (src/octree/ref/hermite.cpp): same definitions, same operation order; see hermite.hpp.
//
// phase 0, per cell key: code1, code2, fmin, fmax (as classify) and ecount (sign-change edges).
// phase 1, with eoff = exclusive scan of ecount (the device's count sizes the slot arrays): the
//   crossing position (corner-relative) and unit normal of each sign-change edge, in edge order.
// Doubles from the float samples; every result is `precise` (no contraction into fused ops), so
// the device and the twin (built with -ffp-contract=off) agree bit for bit.
// Chunked dispatch (octree_device.cpp): every binding is a window of its array. Invocation t
// handles cell first + t of the per-cell windows; samples are read at global index s as element
// s − sample_base of the sample window (the chunk's z planes with one plane of halo below and two
// above, for the gradients); slot e of the Hermite arrays is element e − slot_base.
#version 450
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Samples { float fw[]; };
layout(std430, binding = 1) readonly buffer Keys { uint keys[]; };
layout(std430, binding = 2) buffer Code1 { uint code1[]; };
layout(std430, binding = 3) buffer Code2 { uint code2[]; };
layout(std430, binding = 4) writeonly buffer Fmin { float fmin[]; };
layout(std430, binding = 5) writeonly buffer Fmax { float fmax[]; };
layout(std430, binding = 6) buffer Edges { uint edges[]; };  // phase 0: ecount (out); phase 1: eoff (in)
layout(std430, binding = 7) writeonly buffer Px { double px[]; };
layout(std430, binding = 8) writeonly buffer Py { double py[]; };
layout(std430, binding = 9) writeonly buffer Pz { double pz[]; };
layout(std430, binding = 10) writeonly buffer Qx { double qx[]; };
layout(std430, binding = 11) writeonly buffer Qy { double qy[]; };
layout(std430, binding = 12) writeonly buffer Qz { double qz[]; };

layout(push_constant) uniform Params {
  double sx, sy, sz;  // spacing
  float alpha1, alpha2;
  uint nx, ny, nz;    // samples per axis
  uint n;             // cells
  uint interval;
  uint phase;
  uint first;        // the chunk's first cell in the per-cell windows
  uint sample_base;  // global index of the sample window's first sample
  uint slot_base;    // global index of the slot windows' first slot
} p;

float f_at(uint s) { return fw[s - p.sample_base]; }

const uint E0[12] = uint[12](0u, 4u, 2u, 6u, 0u, 1u, 4u, 5u, 0u, 2u, 1u, 3u);
const uint E1[12] = uint[12](1u, 5u, 3u, 7u, 2u, 3u, 6u, 7u, 4u, 6u, 5u, 7u);

uint compact3(uint v) {
  v &= 0x9249249u;
  v = (v | (v >> 2)) & 0x30C30C3u;
  v = (v | (v >> 4)) & 0x300F00Fu;
  v = (v | (v >> 8)) & 0x30000FFu;
  v = (v | (v >> 16)) & 0x3FFu;
  return v;
}

// Physical gradient component along an axis at sample s (coordinate x of n samples, stride st).
double grad1(uint s, uint st, uint x, uint n, double spacing) {
  const uint lo = x > 0u ? x - 1u : 0u, hi = x + 1u < n ? x + 1u : n - 1u;
  precise double span = double(hi - lo);
  if (!(span > 0.0lf)) return 0.0lf;
  const double fh = double(f_at(s + (hi - x) * st)), fl = double(f_at(s - (x - lo) * st));
  precise double g = (fh - fl) / (span * spacing);
  return g;
}

void main() {
  const uint t = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (t >= p.n) return;
  const uint c = p.first + t;
  const uint key = keys[c];
  const uint ci[3] = uint[3](compact3(key), compact3(key >> 1u), compact3(key >> 2u));
  const uint st[3] = uint[3](1u, p.nx, p.nx * p.ny);
  const uint dims[3] = uint[3](p.nx, p.ny, p.nz);
  const double sp[3] = double[3](p.sx, p.sy, p.sz);
  const uint s0 = ci[0] + st[1] * ci[1] + st[2] * ci[2];
  const bool interval = p.interval != 0u;
  if (p.phase == 0u) {
    float v[8];
    for (uint q = 0u; q < 8u; ++q) v[q] = f_at(s0 + (q & 1u) * st[0] + ((q >> 1u) & 1u) * st[1] + ((q >> 2u) & 1u) * st[2]);
    uint c1 = 0u, c2 = 0u;
    float mn = v[0], mx = v[0];
    for (uint q = 0u; q < 8u; ++q) {
      c1 |= (v[q] >= p.alpha1 ? 1u : 0u) << q;
      c2 |= (v[q] <= p.alpha2 ? 1u : 0u) << q;
    }
    for (uint q = 1u; q < 8u; ++q) {
      mn = v[q] < mn ? v[q] : mn;
      mx = v[q] > mx ? v[q] : mx;
    }
    if (!interval) c2 = 0u;
    code1[c] = c1;
    code2[c] = c2;
    fmin[c] = mn;
    fmax[c] = mx;
    const uint in_ = interval ? (c1 & c2) : c1;
    uint cnt = 0u;
    for (uint e = 0u; e < 12u; ++e) cnt += ((in_ >> E0[e]) ^ (in_ >> E1[e])) & 1u;
    edges[c] = cnt;
    return;
  }
  const uint cd1 = code1[c];
  const uint in_ = interval ? (cd1 & code2[c]) : cd1;
  uint slot = edges[c] - p.slot_base;
  const double a1 = double(p.alpha1), a2 = double(p.alpha2);
  for (uint e = 0u; e < 12u; ++e) {
    const uint e0 = E0[e], e1 = E1[e];
    const bool in0 = ((in_ >> e0) & 1u) != 0u, in1 = ((in_ >> e1) & 1u) != 0u;
    if (in0 == in1) continue;
    const uint axis = e / 4u;
    const uint cout_ = in0 ? e1 : e0;
    const uint sl = s0 + (e0 & 1u) * st[0] + ((e0 >> 1u) & 1u) * st[1] + ((e0 >> 2u) & 1u) * st[2];
    const uint sh = sl + st[axis];
    const double flo = double(f_at(sl)), fhi = double(f_at(sh));
    const double fa = in0 ? flo : fhi, fb = in0 ? fhi : flo;
    const double alpha = (interval && ((cd1 >> cout_) & 1u) != 0u) ? a2 : a1;
    precise double t = fb != fa ? (alpha - fa) / (fb - fa) : 0.5lf;
    if (!(t >= 0.0lf && t <= 1.0lf)) t = 0.5lf;
    const double uin = in0 ? 0.0lf : 1.0lf, uout = in0 ? 1.0lf : 0.0lf;
    precise double u = uin + t * (uout - uin);
    double pos[3] = double[3](double(e0 & 1u), double((e0 >> 1u) & 1u), double((e0 >> 2u) & 1u));
    pos[axis] = u;
    const uint lo[3] = uint[3](ci[0] + (e0 & 1u), ci[1] + ((e0 >> 1u) & 1u), ci[2] + ((e0 >> 2u) & 1u));
    // Edge-consistent blend of the two ends' gradients (twin: ref::hermite).
    precise double gl[3], gh[3], g[3];
    for (uint a = 0u; a < 3u; ++a) {
      gl[a] = grad1(sl, st[a], lo[a], dims[a], sp[a]);
      const uint xh = lo[a] + (a == axis ? 1u : 0u);
      gh[a] = grad1(sh, st[a], xh, dims[a], sp[a]);
    }
    precise double d = (fhi - flo) / sp[axis];
    precise double tiny = 1e-2lf * d * d + 1e-300lf;
    precise double el = gl[axis] - d, eh = gh[axis] - d;
    precise double wl = (1.0lf - u) / (el * el + tiny), wh = u / (eh * eh + tiny);
    precise double ws = wl + wh;
    for (uint a = 0u; a < 3u; ++a) g[a] = (wl * gl[a] + wh * gh[a]) / ws;
    g[axis] = d;
    precise double len = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    precise double nrm[3];
    if (!(len > 1e-30lf)) {
      nrm[0] = 0.0lf;
      nrm[1] = 0.0lf;
      nrm[2] = 0.0lf;
      nrm[axis] = uout > uin ? 1.0lf : -1.0lf;
    } else {
      precise double inv = 1.0lf / len;
      for (uint a = 0u; a < 3u; ++a) nrm[a] = g[a] * inv;
    }
    px[slot] = pos[0];
    py[slot] = pos[1];
    pz[slot] = pos[2];
    qx[slot] = nrm[0];
    qy[slot] = nrm[1];
    qz[slot] = nrm[2];
    ++slot;
  }
}
