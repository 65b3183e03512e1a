#include "octree/ref/error_eq5.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "octree/ref/morton.hpp"

namespace ivmesh::ref {

namespace {
inline double lerp(double a, double b, double t) { return a * (1.0 - t) + b * t; }
}  // namespace

void error_eq5(std::span<const float> f, int64_t nx, int64_t ny, int64_t nz, int level,
               std::span<const uint32_t> keys, std::span<const double> errc, std::span<double> err, int slabs) {
  const size_t n = keys.size();
  if (errc.size() < n || err.size() < n || level < 1) throw internal_error("ref::error_eq5: bad arguments");
  const int64_t s = int64_t(1) << level, h = s / 2;
  const double inv_s = 1.0 / double(s);
  parallel_slabs(n, slabs, [&](int, size_t b, size_t e) {
    for (size_t c = b; c < e; ++c) {
      uint32_t ci, cj, ck;
      morton_decode(keys[c], ci, cj, ck);
      double v[27];
      for (int g = 0; g < 27; ++g) {
        int64_t x = int64_t(ci) * s + (g % 3) * h, y = int64_t(cj) * s + ((g / 3) % 3) * h,
                z = int64_t(ck) * s + (g / 9) * h;
        x = x < nx - 1 ? x : nx - 1;
        y = y < ny - 1 ? y : ny - 1;
        z = z < nz - 1 ? z : nz - 1;
        v[g] = double(f[size_t(x + nx * (y + ny * z))]);
      }
      const double f000 = v[0], f100 = v[2], f010 = v[6], f110 = v[8];
      const double f001 = v[18], f101 = v[20], f011 = v[24], f111 = v[26];
      double E = 0.0;
      for (int g = 0; g < 27; ++g) {
        const int gx = g % 3, gy = (g / 3) % 3, gz = g / 9;
        if (gx != 1 && gy != 1 && gz != 1) continue;
        const double u = 0.5 * gx, w = 0.5 * gz, t = 0.5 * gy;
        const double coarse = lerp(lerp(lerp(f000, f100, u), lerp(f010, f110, u), t),
                                   lerp(lerp(f001, f101, u), lerp(f011, f111, u), t), w);
        const double gxv = lerp(lerp(f100 - f000, f110 - f010, t), lerp(f101 - f001, f111 - f011, t), w) * inv_s;
        const double gyv = lerp(lerp(f010 - f000, f110 - f100, u), lerp(f011 - f001, f111 - f101, u), w) * inv_s;
        const double gzv = lerp(lerp(f001 - f000, f101 - f100, u), lerp(f011 - f010, f111 - f110, u), t) * inv_s;
        const double len = std::sqrt(gxv * gxv + gyv * gyv + gzv * gzv);
        const double den = len > kEq5GradientFloor ? len : kEq5GradientFloor;
        E += std::fabs(v[g] - coarse) / den;
      }
      err[c] = E > errc[c] ? E : errc[c];
    }
  });
}

}  // namespace ivmesh::ref
