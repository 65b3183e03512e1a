#include "octree/ref/hermite.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "octree/ref/morton.hpp"

namespace ivmesh::ref {

void hermite_cells(std::span<const float> f, int64_t nx, int64_t ny, const FieldParams& p,
                   std::span<const uint32_t> keys, std::span<uint32_t> code1, std::span<uint32_t> code2,
                   std::span<float> fmin, std::span<float> fmax, std::span<uint32_t> ecount, int slabs) {
  const size_t n = keys.size();
  if (code1.size() < n || code2.size() < n || fmin.size() < n || fmax.size() < n || ecount.size() < n)
    throw internal_error("ref::hermite_cells: array sizes differ");
  const size_t sy = size_t(nx), sz = size_t(nx) * size_t(ny);
  const size_t off[8] = {0, 1, sy, sy + 1, sz, sz + 1, sz + sy, sz + sy + 1};
  parallel_slabs(n, slabs, [&](int, size_t b, size_t e) {
    for (size_t c = b; c < e; ++c) {
      uint32_t i, j, k;
      morton_decode(keys[c], i, j, k);
      const size_t s = i + sy * j + sz * k;
      float v[8];
      for (int q = 0; q < 8; ++q) v[q] = f[s + off[q]];
      uint32_t c1 = 0, c2 = 0;
      float mn = v[0], mx = v[0];
      for (uint32_t q = 0; q < 8; ++q) {
        c1 |= (v[q] >= p.alpha1 ? 1u : 0u) << q;
        c2 |= (v[q] <= p.alpha2 ? 1u : 0u) << q;
      }
      for (int q = 1; q < 8; ++q) {
        mn = v[q] < mn ? v[q] : mn;
        mx = v[q] > mx ? v[q] : mx;
      }
      if (!p.interval) c2 = 0;
      code1[c] = c1;
      code2[c] = c2;
      fmin[c] = mn;
      fmax[c] = mx;
      ecount[c] = sign_change_edges(in_mask(c1, c2, p.interval));
    }
  });
}

namespace {

// Physical-units gradient component along axis a at sample index s (coordinate x of n samples).
inline double grad1(const float* f, size_t s, size_t stride, int64_t x, int64_t n, double spacing) {
  const int64_t lo = x > 0 ? x - 1 : 0, hi = x + 1 < n ? x + 1 : n - 1;
  const double span = double(hi - lo);
  if (!(span > 0)) return 0.0;
  const double fh = double(f[s + size_t(hi - x) * stride]), fl = double(f[s - size_t(x - lo) * stride]);
  return (fh - fl) / (span * spacing);
}

}  // namespace

void hermite(std::span<const float> fs, int64_t nx, int64_t ny, int64_t nz, const FieldParams& p,
             std::span<const uint32_t> keys, std::span<const uint32_t> code1, std::span<const uint32_t> code2,
             std::span<const uint32_t> eoff, std::span<double> px, std::span<double> py, std::span<double> pz,
             std::span<double> qx, std::span<double> qy, std::span<double> qz, int slabs) {
  const size_t n = keys.size();
  if (code1.size() < n || code2.size() < n || eoff.size() < n) throw internal_error("ref::hermite: array sizes differ");
  const float* f = fs.data();
  const size_t st[3] = {1, size_t(nx), size_t(nx) * size_t(ny)};
  const int64_t dims[3] = {nx, ny, nz};
  const double a1 = double(p.alpha1), a2 = double(p.alpha2);
  parallel_slabs(n, slabs, [&](int, size_t b, size_t e) {
    for (size_t c = b; c < e; ++c) {
      uint32_t ci[3];
      morton_decode(keys[c], ci[0], ci[1], ci[2]);
      const size_t s0 = ci[0] + st[1] * ci[1] + st[2] * ci[2];
      const uint32_t in = in_mask(code1[c], code2[c], p.interval);
      size_t slot = eoff[c];
      for (int ed = 0; ed < 12; ++ed) {
        const uint32_t e0 = uint32_t(kCellEdge[ed][0]), e1 = uint32_t(kCellEdge[ed][1]);
        const bool in0 = ((in >> e0) & 1u) != 0, in1 = ((in >> e1) & 1u) != 0;
        if (in0 == in1) continue;
        if (slot >= px.size()) throw internal_error("ref::hermite: slot arrays too short");
        const int axis = ed / 4;
        const uint32_t cout = in0 ? e1 : e0;
        const size_t sl = s0 + (e0 & 1u) * st[0] + ((e0 >> 1) & 1u) * st[1] + ((e0 >> 2) & 1u) * st[2];
        const size_t sh = sl + st[axis];
        const double flo = double(f[sl]), fhi = double(f[sh]);
        const double fa = in0 ? flo : fhi, fb = in0 ? fhi : flo;
        const double alpha = (p.interval && ((code1[c] >> cout) & 1u) != 0) ? a2 : a1;
        double t = fb != fa ? (alpha - fa) / (fb - fa) : 0.5;
        if (!(t >= 0.0 && t <= 1.0)) t = 0.5;
        const double uin = in0 ? 0.0 : 1.0, uout = in0 ? 1.0 : 0.0;
        const double u = uin + t * (uout - uin);
        double pos[3] = {double(e0 & 1u), double((e0 >> 1) & 1u), double((e0 >> 2) & 1u)};
        pos[axis] = u;
        // The sample gradients at the edge's two ends, each weighted by its share of the crossing
        // and by how well it predicts the exact derivative along the edge, which replaces the
        // along-edge component (FieldSampler::edge_gradient: keeps sharp edges sharp).
        uint32_t lo[3] = {ci[0] + (e0 & 1u), ci[1] + ((e0 >> 1) & 1u), ci[2] + ((e0 >> 2) & 1u)};
        double gl[3], gh[3], g[3];
        for (int a = 0; a < 3; ++a) {
          gl[a] = grad1(f, sl, st[a], int64_t(lo[a]), dims[a], p.spacing[a]);
          const int64_t xh = int64_t(lo[a]) + (a == axis ? 1 : 0);
          gh[a] = grad1(f, sh, st[a], xh, dims[a], p.spacing[a]);
        }
        edge_consistent_gradient(gl, gh, u, (fhi - flo) / p.spacing[axis], axis, g);
        const double len = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        double nrm[3];
        if (!(len > 1e-30)) {
          nrm[0] = nrm[1] = nrm[2] = 0.0;
          nrm[axis] = uout > uin ? 1.0 : -1.0;
        } else {
          const double inv = 1.0 / len;
          for (int a = 0; a < 3; ++a) nrm[a] = g[a] * inv;
        }
        px[slot] = pos[0], py[slot] = pos[1], pz[slot] = pos[2];
        qx[slot] = nrm[0], qy[slot] = nrm[1], qz[slot] = nrm[2];
        ++slot;
      }
    }
  });
}

}  // namespace ivmesh::ref
