#include "preprocess/ref/bilateral.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "preprocess/ref/exp_neg.hpp"

namespace ivmesh::ref {

std::vector<BilateralTap> bilateral_taps(double sigma_s) {
  const double r = 2 * sigma_s;
  const int32_t ri = int32_t(std::floor(r));
  const float c = float(1.0 / (2 * sigma_s * sigma_s));
  std::vector<BilateralTap> taps;
  for (int32_t dz = -ri; dz <= ri; ++dz)
    for (int32_t dy = -ri; dy <= ri; ++dy)
      for (int32_t dx = -ri; dx <= ri; ++dx) {
        const int32_t d2 = dx * dx + dy * dy + dz * dz;
        if (double(d2) > r * r) continue;
        const float w = exp_neg(float(d2) * c);
        if (w > 0) taps.push_back({dx, dy, dz, w});
      }
  return taps;
}

float bilateral_range_coefficient(double sigma_r) { return float(1.0 / (2 * sigma_r * sigma_r)); }

float bilateral_finish(float sw, float swf) {
  const double r = double(swf) / double(sw);
  return std::fabs(r) < double(kTiny) ? 0.0f : float(r);
}

namespace {

// Adds one tap to a row's sums: x in [xa, xb), q[x + dx] the tap's input sample. Written so
// that the compiler vectorizes it (the shader does the same per sample).
void add_tap(const float* fp, const float* q, int64_t dx, float ws, float rc, int64_t xa, int64_t xb, float* sw, float* swf) {
  for (int64_t x = xa; x < xb; ++x) {
    const float fq = flush_tiny(q[x + dx]);
    const float d = fq - fp[x];
    const float a = flush_tiny(flush_tiny(d * d) * rc);
    const float w = ws * exp_neg(a);
    sw[x] = sw[x] + w;
    swf[x] = flush_tiny(swf[x] + w * fq);
  }
}

}  // namespace

void bilateral(std::span<const float> in, int64_t nx, int64_t ny, int64_t nz, std::span<const BilateralTap> taps,
               float rc, std::span<float> out, int threads) {
  const size_t n = size_t(nx) * size_t(ny) * size_t(nz);
  if (in.size() != n || out.size() != n || taps.empty()) throw internal_error("ref::bilateral: bad arguments");
  const size_t rows = size_t(ny) * size_t(nz);
  parallel_slabs(rows, threads, [&](int, size_t rb, size_t re) {
    const size_t w = static_cast<size_t>(nx);
    std::vector<float> fp(w), sw(w), swf(w);
    for (size_t row = rb; row < re; ++row) {
      const int64_t y = int64_t(row % size_t(ny)), z = int64_t(row / size_t(ny));
      const float* c = in.data() + row * size_t(nx);
      for (int64_t x = 0; x < nx; ++x) fp[size_t(x)] = flush_tiny(c[x]);
      std::fill(sw.begin(), sw.end(), 0.0f);
      std::fill(swf.begin(), swf.end(), 0.0f);
      for (const BilateralTap& t : taps) {
        const int64_t qy = y + t.dy, qz = z + t.dz;
        if (qy < 0 || qy >= ny || qz < 0 || qz >= nz) continue;
        const int64_t xa = std::max<int64_t>(0, -t.dx), xb = std::min<int64_t>(nx, nx - t.dx);
        const float* q = in.data() + size_t(qz * ny + qy) * size_t(nx);
        add_tap(fp.data(), q, t.dx, t.w, rc, xa, xb, sw.data(), swf.data());
      }
      float* o = out.data() + row * size_t(nx);
      for (int64_t x = 0; x < nx; ++x) o[x] = bilateral_finish(sw[size_t(x)], swf[size_t(x)]);
    }
  });
}

}  // namespace ivmesh::ref
