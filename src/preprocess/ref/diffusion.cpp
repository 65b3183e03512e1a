#include "preprocess/ref/diffusion.hpp"

#include <utility>
#include <vector>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "preprocess/ref/exp_neg.hpp"

namespace ivmesh::ref {

float diffusion_coefficient(double k) { return float(1.0 / (k * k)); }

namespace {

// flux[x] = g(d)·d, d = flush(b[x] − a[x]): the flow into sample a from its neighbour b, over x in
// [0, n). The flow the other way is exactly −flux (a − b = −(b − a) in floating point, and g
// depends on d² only), so each face is evaluated once; the shader evaluates it from both sides
// and gets the same bits.
void face_flux(const float* a, const float* b, float c, int64_t n, float* flux) {
  for (int64_t x = 0; x < n; ++x) {
    const float d = flush_tiny(flush_tiny(b[x]) - flush_tiny(a[x]));
    const float g = exp_neg(flush_tiny(flush_tiny(d * d) * c));
    flux[x] = g * d;
  }
}

// s = flush(s + sign·f) over x in [0, n): one neighbour's term, in the kernel's order.
void add_term(const float* f, float sign, int64_t n, float* s) {
  for (int64_t x = 0; x < n; ++x) s[x] = flush_tiny(s[x] + sign * f[x]);
}

// Output planes [zb, ze): per row the fluxes of its 6 faces (−x, +x from one x-face array, −y and
// −z from the previous row and plane's +y and +z, recomputed at the slab's first plane), summed
// in the order −x, +x, −y, +y, −z, +z.
void diffuse_planes(const float* in, int64_t nx, int64_t ny, int64_t nz, float c, int64_t zb, int64_t ze, float* out) {
  const size_t w = static_cast<size_t>(nx), plane = w * static_cast<size_t>(ny);
  std::vector<float> zdown(plane), zup(plane), xf(w), ydown(w), yup(w), s(w), u(w);
  if (zb > 0)  // the flow into plane zb from zb − 1
    for (int64_t y = 0; y < ny; ++y)
      face_flux(in + size_t(zb) * plane + size_t(y) * w, in + size_t(zb - 1) * plane + size_t(y) * w, c, nx,
                zdown.data() + size_t(y) * w);
  for (int64_t z = zb; z < ze; ++z) {
    const float* p = in + size_t(z) * plane;
    for (int64_t y = 0; y < ny; ++y) {
      const float* r = p + size_t(y) * w;
      for (int64_t x = 0; x < nx; ++x) s[size_t(x)] = 0.0f, u[size_t(x)] = flush_tiny(r[x]);
      face_flux(r, r + 1, c, nx - 1, xf.data());  // xf[x]: the flow into x from x + 1
      add_term(xf.data(), -1.0f, nx - 1, s.data() + 1);  // −x: into x + 1 from x is −xf[x]
      add_term(xf.data(), 1.0f, nx - 1, s.data());
      if (y > 0) add_term(ydown.data(), -1.0f, nx, s.data());
      if (y + 1 < ny) {
        face_flux(r, r + w, c, nx, yup.data());
        add_term(yup.data(), 1.0f, nx, s.data());
      }
      std::swap(ydown, yup);
      const size_t row = size_t(y) * w;
      if (z > 0) add_term(zdown.data() + row, z == zb ? 1.0f : -1.0f, nx, s.data());
      if (z + 1 < nz) {
        face_flux(r, r + plane, c, nx, zup.data() + row);
        add_term(zup.data() + row, 1.0f, nx, s.data());
      }
      float* o = out + size_t(z) * plane + row;
      for (int64_t x = 0; x < nx; ++x) o[x] = flush_tiny(u[size_t(x)] + s[size_t(x)] * kDiffusionStep);
    }
    std::swap(zdown, zup);
  }
}

}  // namespace

void diffusion_step(std::span<const float> in, int64_t nx, int64_t ny, int64_t nz, float c, std::span<float> out,
                    int threads) {
  const size_t n = size_t(nx) * size_t(ny) * size_t(nz);
  if (in.size() != n || out.size() != n) throw internal_error("ref::diffusion_step: bad arguments");
  parallel_slabs(size_t(nz), threads, [&](int, size_t zb, size_t ze) {
    if (zb < ze) diffuse_planes(in.data(), nx, ny, nz, c, int64_t(zb), int64_t(ze), out.data());
  });
}

}  // namespace ivmesh::ref
