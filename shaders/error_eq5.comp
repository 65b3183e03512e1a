// error_eq5: the paper's Eq. 5 per cell of level l ≥ 1, made monotone with the children's errors.
// Twin of ivmesh::ref::error_eq5 (src/octree/ref/error_eq5.cpp; definitions in error_eq5.hpp):
// the same 27 samples, the same lerp chains and midpoint order, `precise` doubles.
//
// The samples are a view of the volume at the level's stride h = 2^(l−1) (decimate.comp): view
// sample v is the volume sample at min(v·h, n−1) per axis, so the twin's lattice point
// min(c·2^l + g·h, n−1) is view sample min(2c + g, m−1) (m samples per axis in the view); at level
// 1 the view is the volume itself. Why a view: a level-l cell spans 2^l + 1 sample planes, more
// than one storage-buffer window holds at the top levels of a big volume, but only 3 view planes.
// Chunked: invocation t handles cell first + t of the per-cell windows; view sample s is element
// s − sample_base of the sample window (the chunk's view z planes).
#version 450
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Samples { float f[]; };
layout(std430, binding = 1) readonly buffer Keys { uint keys[]; };
layout(std430, binding = 2) readonly buffer Errc { double errc[]; };
layout(std430, binding = 3) writeonly buffer Err { double err[]; };

layout(push_constant) uniform Params {
  uint nx, ny, nz;   // samples per axis of the view
  uint n;
  uint level;
  uint first;        // the chunk's first cell in the per-cell windows
  uint sample_base;  // index in the view of the sample window's first sample
} p;

uint compact3(uint v) {
  v &= 0x9249249u;
  v = (v | (v >> 2)) & 0x30C30C3u;
  v = (v | (v >> 4)) & 0x300F00Fu;
  v = (v | (v >> 8)) & 0x30000FFu;
  v = (v | (v >> 16)) & 0x3FFu;
  return v;
}

double lerp(double a, double b, double t) {
  precise double r = a * (1.0lf - t) + b * t;
  return r;
}

void main() {
  const uint t = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (t >= p.n) return;
  const uint c = p.first + t;
  const uint key = keys[c];
  const uint s = 1u << p.level;
  const uint ci = compact3(key), cj = compact3(key >> 1u), ck = compact3(key >> 2u);
  double v[27];
  for (uint g = 0u; g < 27u; ++g) {
    const uint x = min(2u * ci + g % 3u, p.nx - 1u);
    const uint y = min(2u * cj + (g / 3u) % 3u, p.ny - 1u);
    const uint z = min(2u * ck + g / 9u, p.nz - 1u);
    v[g] = double(f[x + p.nx * (y + p.ny * z) - p.sample_base]);
  }
  const double inv_s = 1.0lf / double(s);
  const double f000 = v[0], f100 = v[2], f010 = v[6], f110 = v[8];
  const double f001 = v[18], f101 = v[20], f011 = v[24], f111 = v[26];
  precise double E = 0.0lf;
  for (uint g = 0u; g < 27u; ++g) {
    const uint gx = g % 3u, gy = (g / 3u) % 3u, gz = g / 9u;
    if (gx != 1u && gy != 1u && gz != 1u) continue;
    const double u = 0.5lf * double(gx), w = 0.5lf * double(gz), t = 0.5lf * double(gy);
    const double coarse = lerp(lerp(lerp(f000, f100, u), lerp(f010, f110, u), t),
                               lerp(lerp(f001, f101, u), lerp(f011, f111, u), t), w);
    precise double d100 = f100 - f000, d110 = f110 - f010, d101 = f101 - f001, d111 = f111 - f011;
    precise double e010 = f010 - f000, e110 = f110 - f100, e011 = f011 - f001, e111 = f111 - f101;
    precise double h001 = f001 - f000, h101 = f101 - f100, h011 = f011 - f010, h111 = f111 - f110;
    precise double gxv = lerp(lerp(d100, d110, t), lerp(d101, d111, t), w) * inv_s;
    precise double gyv = lerp(lerp(e010, e110, u), lerp(e011, e111, u), w) * inv_s;
    precise double gzv = lerp(lerp(h001, h101, u), lerp(h011, h111, u), t) * inv_s;
    precise double len = sqrt(gxv * gxv + gyv * gyv + gzv * gzv);
    const double den = len > 1e-6lf ? len : 1e-6lf;
    precise double term = abs(v[g] - coarse) / den;
    E += term;
  }
  err[c] = E > errc[c] ? E : errc[c];
}
