#include "core/field.hpp"

#include <algorithm>
#include <cmath>

namespace ivmesh {
namespace {

struct CellCoords {
  int64_t i, j, k;
  double fx, fy, fz;
};

// The cell holding p and p's fractional position in it (p clamped into the volume).
CellCoords locate(const Volume& v, Vec3 p) {
  CellCoords c{};
  int64_t* idx[3] = {&c.i, &c.j, &c.k};
  double* frac[3] = {&c.fx, &c.fy, &c.fz};
  for (int a = 0; a < 3; ++a) {
    const double hi = double(v.dims[a] - 1);
    double q = std::clamp(p[a], 0.0, hi);
    int64_t base = v.dims[a] > 1 ? std::min<int64_t>(int64_t(std::floor(q)), v.dims[a] - 2) : 0;
    *idx[a] = base;
    *frac[a] = v.dims[a] > 1 ? q - double(base) : 0.0;
  }
  return c;
}

template <class Get>
auto trilerp(const Volume& v, const CellCoords& c, Get get) {
  const int64_t i1 = std::min(c.i + 1, v.dims[0] - 1), j1 = std::min(c.j + 1, v.dims[1] - 1),
                k1 = std::min(c.k + 1, v.dims[2] - 1);
  auto l = [](auto a, auto b, double t) { return a * (1 - t) + b * t; };
  auto c00 = l(get(c.i, c.j, c.k), get(i1, c.j, c.k), c.fx);
  auto c10 = l(get(c.i, j1, c.k), get(i1, j1, c.k), c.fx);
  auto c01 = l(get(c.i, c.j, k1), get(i1, c.j, k1), c.fx);
  auto c11 = l(get(c.i, j1, k1), get(i1, j1, k1), c.fx);
  return l(l(c00, c10, c.fy), l(c01, c11, c.fy), c.fz);
}

}  // namespace

double trilinear_value(const Volume& v, Vec3 p) {
  const CellCoords c = locate(v, p);
  return trilerp(v, c, [&](int64_t i, int64_t j, int64_t k) { return double(v.at(i, j, k)); });
}

Vec3 sample_gradient(const Volume& v, int64_t i, int64_t j, int64_t k) {
  const int64_t idx[3] = {i, j, k};
  Vec3 g;
  for (int a = 0; a < 3; ++a) {
    int64_t lo[3] = {i, j, k}, hi[3] = {i, j, k};
    lo[a] = std::max<int64_t>(idx[a] - 1, 0);
    hi[a] = std::min<int64_t>(idx[a] + 1, v.dims[a] - 1);
    const double span = double(hi[a] - lo[a]);
    g[a] = span > 0 ? (double(v.at(hi[0], hi[1], hi[2])) - double(v.at(lo[0], lo[1], lo[2]))) /
                          (span * v.spacing[a])
                    : 0.0;
  }
  return g;
}

Vec3 trilinear_gradient(const Volume& v, Vec3 p) {
  const CellCoords c = locate(v, p);
  return trilerp(v, c, [&](int64_t i, int64_t j, int64_t k) { return sample_gradient(v, i, j, k); });
}

Vec3 interpolant_gradient_index(const Volume& v, Vec3 p) {
  const CellCoords c = locate(v, p);
  const int64_t i1 = std::min(c.i + 1, v.dims[0] - 1), j1 = std::min(c.j + 1, v.dims[1] - 1),
                k1 = std::min(c.k + 1, v.dims[2] - 1);
  double f[2][2][2];
  const int64_t I[2] = {c.i, i1}, J[2] = {c.j, j1}, K[2] = {c.k, k1};
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int d = 0; d < 2; ++d) f[a][b][d] = v.at(I[a], J[b], K[d]);
  const double x = c.fx, y = c.fy, z = c.fz;
  Vec3 g;
  for (int b = 0; b < 2; ++b)
    for (int d = 0; d < 2; ++d) {
      const double wy = b ? y : 1 - y, wz = d ? z : 1 - z;
      g.x += (f[1][b][d] - f[0][b][d]) * wy * wz;
    }
  for (int a = 0; a < 2; ++a)
    for (int d = 0; d < 2; ++d) {
      const double wx = a ? x : 1 - x, wz = d ? z : 1 - z;
      g.y += (f[a][1][d] - f[a][0][d]) * wx * wz;
    }
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      const double wx = a ? x : 1 - x, wy = b ? y : 1 - y;
      g.z += (f[a][b][1] - f[a][b][0]) * wx * wy;
    }
  return g;
}

}  // namespace ivmesh
