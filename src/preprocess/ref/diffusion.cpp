#include "preprocess/ref/diffusion.hpp"

#include <vector>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "preprocess/ref/exp_neg.hpp"

namespace ivmesh::ref {

float diffusion_coefficient(double k) { return float(1.0 / (k * k)); }

namespace {

// Adds the flux from the neighbours r[x + shift] to s over x in [xa, xb).
void add_flux(const float* u, const float* r, int64_t shift, float c, int64_t xa, int64_t xb, float* s) {
  for (int64_t x = xa; x < xb; ++x) {
    const float d = flush_tiny(flush_tiny(r[x + shift]) - u[x]);
    const float g = exp_neg(flush_tiny(flush_tiny(d * d) * c));
    s[x] = flush_tiny(s[x] + g * d);
  }
}

}  // namespace

void diffusion_step(std::span<const float> in, int64_t nx, int64_t ny, int64_t nz, float c, std::span<float> out,
                    int threads) {
  const size_t n = size_t(nx) * size_t(ny) * size_t(nz);
  if (in.size() != n || out.size() != n) throw internal_error("ref::diffusion_step: bad arguments");
  const size_t rows = size_t(ny) * size_t(nz), plane = size_t(nx) * size_t(ny);
  parallel_slabs(rows, threads, [&](int, size_t rb, size_t re) {
    const size_t w = static_cast<size_t>(nx);
    std::vector<float> u(w), s(w);
    for (size_t row = rb; row < re; ++row) {
      const int64_t y = int64_t(row % size_t(ny)), z = int64_t(row / size_t(ny));
      const float* r = in.data() + row * size_t(nx);
      for (int64_t x = 0; x < nx; ++x) u[size_t(x)] = flush_tiny(r[x]), s[size_t(x)] = 0.0f;
      add_flux(u.data(), r, -1, c, 1, nx, s.data());
      add_flux(u.data(), r, 1, c, 0, nx - 1, s.data());
      if (y > 0) add_flux(u.data(), r, -nx, c, 0, nx, s.data());
      if (y + 1 < ny) add_flux(u.data(), r, nx, c, 0, nx, s.data());
      if (z > 0) add_flux(u.data(), r, -int64_t(plane), c, 0, nx, s.data());
      if (z + 1 < nz) add_flux(u.data(), r, int64_t(plane), c, 0, nx, s.data());
      float* o = out.data() + row * size_t(nx);
      for (int64_t x = 0; x < nx; ++x) o[x] = flush_tiny(u[size_t(x)] + s[size_t(x)] * kDiffusionStep);
    }
  });
}

}  // namespace ivmesh::ref
