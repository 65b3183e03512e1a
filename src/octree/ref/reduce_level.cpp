#include "octree/ref/reduce_level.hpp"

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "octree/ref/qef_leaf.hpp"

namespace ivmesh::ref {

void reduce_heads(std::span<const uint32_t> keys, std::span<uint32_t> heads, int slabs) {
  const size_t n = keys.size();
  if (heads.size() < n) throw internal_error("ref::reduce_heads: array sizes differ");
  parallel_slabs(n, slabs, [&](int, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) heads[i] = (i == 0 || (keys[i] >> 3) != (keys[i - 1] >> 3)) ? 1u : 0u;
  });
}

bool topology_safe(uint32_t mid) {
  for (uint32_t g = 0; g < 27; ++g) {
    const uint32_t gx = g % 3, gy = (g / 3) % 3, gz = g / 9;
    const uint32_t free_mask = (gx == 1 ? 1u : 0u) | (gy == 1 ? 2u : 0u) | (gz == 1 ? 4u : 0u);
    if (free_mask == 0) continue;  // a corner
    const uint32_t s = (mid >> g) & 1u;
    bool ok = false;
    // The corners of the edge/face/cell whose midpoint g is: each coordinate 1 becomes 0 or 2.
    for (uint32_t c = 0; c < 8; ++c) {
      if ((c & ~free_mask) != 0) continue;
      const uint32_t x = (free_mask & 1u) ? 2u * (c & 1u) : gx, y = (free_mask & 2u) ? 2u * ((c >> 1) & 1u) : gy,
                     z = (free_mask & 4u) ? 2u * ((c >> 2) & 1u) : gz;
      if (((mid >> (x + 3u * y + 9u * z)) & 1u) == s) ok = true;
    }
    if (!ok) return false;
  }
  return true;
}

namespace {

uint32_t corner_code(uint32_t mid) {
  uint32_t code = 0;
  for (uint32_t b = 0; b < 8; ++b) {
    const uint32_t g = 2u * (b & 1u) + 6u * ((b >> 1) & 1u) + 18u * ((b >> 2) & 1u);
    code |= ((mid >> g) & 1u) << b;
  }
  return code;
}

// Sets the 8 corner bits of a child at octant o from its code.
uint32_t place_child(uint32_t mid, uint32_t o, uint32_t code) {
  for (uint32_t b = 0; b < 8; ++b) {
    const uint32_t g = ((o & 1u) + (b & 1u)) + 3u * (((o >> 1) & 1u) + ((b >> 1) & 1u)) +
                       9u * (((o >> 2) & 1u) + ((b >> 2) & 1u));
    mid = (mid & ~(1u << g)) | (((code >> b) & 1u) << g);
  }
  return mid;
}

}  // namespace

void reduce_level(const LevelIn& in, std::span<const uint32_t> starts, double child_size, const FieldParams& p,
                  const LevelOut& out, int slabs) {
  const size_t n = in.key.size(), np = starts.size();
  if (out.key.size() < np || out.qef.size() < np * kQefStride || in.qef.size() < n * kQefStride)
    throw internal_error("ref::reduce_level: array sizes differ");
  const uint32_t all27 = (1u << 27) - 1u;
  parallel_slabs(np, slabs, [&](int, size_t b, size_t e) {
    for (size_t pi = b; pi < e; ++pi) {
      const size_t c0 = starts[pi], c1 = pi + 1 < np ? starts[pi + 1] : n;
      double q[kQefStride] = {};
      float mn = in.fmin[c0], mx = in.fmax[c0];
      double em = in.err[c0];
      const uint32_t o0 = in.key[c0] & 7u;
      uint32_t m1 = ((in.code1[c0] >> (7u - o0)) & 1u) ? all27 : 0u;
      uint32_t m2 = ((in.code2[c0] >> (7u - o0)) & 1u) ? all27 : 0u;
      for (size_t c = c0; c < c1; ++c) {
        const uint32_t o = in.key[c] & 7u;
        const double d[3] = {double(o & 1u) * child_size * p.spacing[0],
                             double((o >> 1) & 1u) * child_size * p.spacing[1],
                             double((o >> 2) & 1u) * child_size * p.spacing[2]};
        const double* s = &in.qef[c * kQefStride];
        const double ad0 = s[0] * d[0] + s[1] * d[1] + s[2] * d[2];
        const double ad1 = s[1] * d[0] + s[3] * d[1] + s[4] * d[2];
        const double ad2 = s[2] * d[0] + s[4] * d[1] + s[5] * d[2];
        const double datb = d[0] * s[6] + d[1] * s[7] + d[2] * s[8];
        const double dad = d[0] * ad0 + d[1] * ad1 + d[2] * ad2;
        for (int k = 0; k < 6; ++k) q[k] += s[k];
        q[6] += s[6] + ad0;
        q[7] += s[7] + ad1;
        q[8] += s[8] + ad2;
        q[9] += s[9] + 2.0 * datb + dad;
        q[10] += s[10] + s[13] * d[0];
        q[11] += s[11] + s[13] * d[1];
        q[12] += s[12] + s[13] * d[2];
        q[13] += s[13];
        mn = in.fmin[c] < mn ? in.fmin[c] : mn;
        mx = in.fmax[c] > mx ? in.fmax[c] : mx;
        em = in.err[c] > em ? in.err[c] : em;
        m1 = place_child(m1, o, in.code1[c]);
        m2 = place_child(m2, o, in.code2[c]);
      }
      if (!p.interval) m2 = 0;
      out.key[pi] = in.key[c0] >> 3;
      out.mid1[pi] = m1;
      out.mid2[pi] = m2;
      out.code1[pi] = corner_code(m1);
      out.code2[pi] = corner_code(m2);
      out.safe[pi] = (topology_safe(m1) ? 1u : 0u) | (p.interval && topology_safe(m2) ? 2u : 0u);
      out.fmin[pi] = mn;
      out.fmax[pi] = mx;
      out.errc[pi] = em;
      for (int k = 0; k < kQefStride; ++k) out.qef[pi * kQefStride + size_t(k)] = q[k];
    }
  });
}

}  // namespace ivmesh::ref
