#include "octree/sampler.hpp"

#include <algorithm>
#include <cmath>

#include "core/field.hpp"
#include "octree/ref/hermite.hpp"

namespace ivmesh {

FieldSampler::FieldSampler(const Volume& volume, const RegionSpec& region) : vol_(volume), spec_(region) {
  centre_ = {0.5 * double(vol_.dims[0] - 1), 0.5 * double(vol_.dims[1] - 1), 0.5 * double(vol_.dims[2] - 1)};
  void_state_ = (spec_.mode == MeshMode::exterior && spec_.outer == OuterKind::box) ? st_outer : st_void;
  const int64_t ex = ext(0), ey = ext(1), ez = ext(2);
  sample_state_.assign(size_t(ex * ey * ez), void_state_);
  for (int64_t k = 0; k < vol_.dims[2]; ++k)
    for (int64_t j = 0; j < vol_.dims[1]; ++j) {
      uint8_t* row = &sample_state_[size_t(1 + ex * ((j + 1) + ey * (k + 1)))];
      const float* src = &vol_.data[vol_.index(0, j, k)];
      for (int64_t i = 0; i < vol_.dims[0]; ++i) {
        uint8_t s = state_of_value(src[i]);
        if (s == st_in && spec_.mode == MeshMode::exterior && spec_.outer == OuterKind::sphere &&
            outside_sphere(Vec3(double(i), double(j), double(k))))
          s = st_outer;
        row[i] = s;
      }
    }
}

uint8_t FieldSampler::state_of_value(double f) const {
  switch (spec_.mode) {
    case MeshMode::interior:
    case MeshMode::surface:
      return (spec_.below ? f <= spec_.iso1 : f >= spec_.iso1) ? st_in : st_out1;
    case MeshMode::interval:
      return f < spec_.iso1 ? st_out1 : (f > spec_.iso2 ? st_out2 : st_in);
    case MeshMode::exterior:
      return (spec_.below ? f <= spec_.iso1 : f >= spec_.iso1) ? st_out1 : st_in;
    case MeshMode::labels:  // meshed by extract/labels/, never sampled
      break;
  }
  return st_out1;
}

bool FieldSampler::outside_sphere(Vec3 p) const {
  double d2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = (p[a] - centre_[a]) * vol_.spacing[a];
    d2 += d * d;
  }
  return d2 > spec_.sphere_radius * spec_.sphere_radius;
}

uint8_t FieldSampler::state_at_index(Vec3 p) const {
  // On the cap plane counts as beyond it: no in point lies on the cap, so the tets near it are not
  // coned from a point in the plane of the minimisers of the cells it cuts.
  for (int a = 0; a < 3; ++a)
    if (p[a] <= -0.5 || p[a] >= double(vol_.dims[a]) - 0.5) return void_state_;
  if (spec_.mode == MeshMode::exterior && spec_.outer == OuterKind::sphere && outside_sphere(p)) return st_outer;
  const uint8_t s = state_of_value(trilinear_value(vol_, p));
  return s;
}

uint8_t FieldSampler::state(const LPoint& p) const {
  if (((p.x | p.y | p.z) & (kVoxel - 1)) == 0) {
    const int64_t i = p.x >> kDepth, j = p.y >> kDepth, k = p.z >> kDepth;
    return sample_state_[size_t(i + ext(0) * (j + ext(1) * k))];
  }
  return state_at_index(lattice_to_index(p));
}

bool FieldSampler::sample_edge(const LPoint& in, const LPoint& out) const {
  if (((in.x | in.y | in.z | out.x | out.y | out.z) & (kVoxel - 1)) != 0) return false;
  for (int a = 0; a < 3; ++a) {
    const int32_t lo = std::min(in[a], out[a]) >> kDepth, hi = std::max(in[a], out[a]) >> kDepth;
    if (lo < 1 || hi > vol_.dims[a]) return false;  // extended index 1..dims: real samples
  }
  return true;
}

// The normal at a crossing on a voxel edge: ref::edge_consistent_gradient over the sample
// gradients of the edge's low and high ends. On smooth fields this is the linear blend of DESIGN
// §4; next to a sharp edge or corner the central difference of the end on the feature's ridge
// straddles the feature and is dropped, so the QEF recovers the sharp feature instead of the
// interpolant's rounded one.
Vec3 FieldSampler::edge_gradient(Vec3 a, Vec3 b, int axis, double t, double fa, double fb) const {
  auto sample = [&](Vec3 p) {
    return sample_gradient(vol_, int64_t(std::lround(p.x)), int64_t(std::lround(p.y)), int64_t(std::lround(p.z)));
  };
  const bool up = b[axis] > a[axis];  // the in end a is the low end
  const Vec3 glo = sample(up ? a : b), ghi = sample(up ? b : a);
  const double flo = up ? fa : fb, fhi = up ? fb : fa;
  const double gl[3] = {glo.x, glo.y, glo.z}, gh[3] = {ghi.x, ghi.y, ghi.z};
  double g[3];
  ref::edge_consistent_gradient(gl, gh, up ? t : 1 - t, (fhi - flo) / vol_.spacing[axis], axis, g);
  return {g[0], g[1], g[2]};
}

double FieldSampler::value(const LPoint& p) const { return trilinear_value(vol_, lattice_to_index(p)); }

Hermite FieldSampler::crossing(const LPoint& in, const LPoint& out, uint8_t out_state) const {
  const uint8_t tag = out_state;
  const Vec3 a = lattice_to_index(in), b = lattice_to_index(out);
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (in[k] != out[k]) axis = k;
  Hermite h{};
  h.tag = tag;
  if (tag == st_void || (tag == st_outer && void_state_ == st_outer && state_at_index(b) == void_state_ &&
                         (b[axis] <= -0.5 || b[axis] >= double(vol_.dims[axis]) - 0.5))) {
    // The cap: the plane half a voxel beyond the last sample (kept a hair inside the edge when the
    // out end lies on it, so the crossing never coincides with an end).
    const double plane = b[axis] < a[axis] ? -0.5 : double(vol_.dims[axis]) - 0.5;
    double t = (plane - a[axis]) / (b[axis] - a[axis]);
    t = std::clamp(t, 1e-3, 1 - 1e-3);
    h.pos = a + t * (b - a);
    h.normal = Vec3();
    h.normal[axis] = b[axis] > a[axis] ? 1.0 : -1.0;
    return h;
  }
  if (tag == st_outer) {
    // Exact root of |S(p − c)| = r along the edge (S = spacing), clamped away from the ends.
    Vec3 da, db;
    for (int k = 0; k < 3; ++k) {
      da[k] = (a[k] - centre_[k]) * vol_.spacing[k];
      db[k] = (b[k] - centre_[k]) * vol_.spacing[k];
    }
    const Vec3 d = db - da;
    const double qa = dot(d, d), qb = 2 * dot(da, d), qc = dot(da, da) - spec_.sphere_radius * spec_.sphere_radius;
    const double disc = std::max(qb * qb - 4 * qa * qc, 0.0);
    double t = (-qb + std::sqrt(disc)) / (2 * qa);
    t = std::clamp(t, 1e-3, 1 - 1e-3);
    h.pos = a + t * (b - a);
    Vec3 n = da + t * d;
    const double len = norm(n);
    h.normal = len > 0 ? (1.0 / len) * n : Vec3(0, 0, 1);
    return h;
  }
  // An isosurface: F is linear along a lattice edge inside a voxel, so the root is exact.
  const double alpha = tag == st_out2 ? spec_.iso2 : spec_.iso1;
  const double fa = value(in), fb = value(out);
  double t = (fb != fa) ? (alpha - fa) / (fb - fa) : 0.5;
  if (!(t >= 0 && t <= 1)) t = 0.5;  // an overridden (tie-broken) end: no root between the values
  h.pos = a + t * (b - a);
  Vec3 g = sample_edge(in, out) ? edge_gradient(a, b, axis, t, fa, fb)
                                : trilinear_gradient(vol_, h.pos);  // physical units (1/spacing)
  double len = norm(g);
  if (!(len > 1e-30)) {  // flat: the edge direction from in to out
    g = Vec3();
    g[axis] = b[axis] > a[axis] ? 1.0 : -1.0;
    len = 1;
  }
  h.normal = (1.0 / len) * g;
  return h;
}

}  // namespace ivmesh
