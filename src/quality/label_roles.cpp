#include "quality/label_roles.hpp"

#include <cmath>
#include <limits>

#include "quality/star.hpp"

namespace ivmesh {
namespace {

// Each vertex's label pair (A << 32 | B), -1 without one, -2 with two or more.
std::vector<int64_t> vertex_pairs(const Mesh& m) {
  std::vector<int64_t> pair(m.num_vertices(), -1);
  for (size_t f = 0; f < m.num_tris(); ++f) {
    const int64_t key = int64_t(m.tri_labels[2 * f]) << 32 | int64_t(uint32_t(m.tri_labels[2 * f + 1]));
    for (int k = 0; k < 3; ++k) {
      int64_t& p = pair[m.tris[3 * f + size_t(k)]];
      p = p == -1 || p == key ? key : -2;
    }
  }
  return pair;
}

bool on_box(const Mesh& m, const Volume& vol, uint32_t v) {
  const Vec3 p = vpos(m, v);
  for (int a = 0; a < 3; ++a)
    if (p[a] <= 0 || p[a] >= double(vol.dims[size_t(a)] - 1)) return true;
  return false;
}

// The direction of the crease through v when its triangles lie in exactly two planes through it
// (a voxel step's or chamfer's edge: moving along it keeps every triangle in its plane); zero
// otherwise.
Vec3 crease_direction(const Mesh& m, const Stars& tris, uint32_t v) {
  std::vector<Vec3> planes;
  for (const uint32_t* f = tris.begin(v); f != tris.end(v); ++f) {
    const Vec3 n = tri_normal(m, *f);
    if (!(norm(n) > 0)) return {};
    const Vec3 u = (1.0 / norm(n)) * n;
    bool known = false;
    for (const Vec3& q : planes) known = known || norm2(u - q) <= 1e-18;
    if (!known) planes.push_back(u);
    if (planes.size() > 2) return {};
    for (int k = 0; k < 3; ++k)
      if (std::abs(dot(vpos(m, m.tris[3 * size_t(*f) + size_t(k)]) - vpos(m, v), u)) > 1e-9) return {};
  }
  if (planes.size() != 2) return {};
  const Vec3 d = cross(planes[0], planes[1]);
  return norm(d) > 1e-6 ? (1.0 / norm(d)) * d : Vec3{};
}

// How v may slide on its one interface: the unit normal of its plane and the bound, or a zero
// normal when it stays (a crease, a fan that is no disk's worth of consistently turned faces).
std::pair<Vec3, double> slide_plane(const Mesh& m, const Stars& tris, uint32_t v, bool curved) {
  Vec3 sum;
  for (const uint32_t* f = tris.begin(v); f != tris.end(v); ++f) sum = sum + tri_normal(m, *f);
  if (!(norm(sum) > 0)) return {{}, 0};
  const Vec3 n = (1.0 / norm(sum)) * sum;
  bool flat = true;
  double cos_min = 1;  // of the largest angle between a triangle's normal and n
  for (const uint32_t* f = tris.begin(v); f != tris.end(v); ++f) {
    const Vec3 nf = tri_normal(m, *f);
    if (!(dot(nf, n) > 0)) return {{}, 0};
    cos_min = std::min(cos_min, dot(nf, n) / norm(nf));
    for (int k = 0; k < 3; ++k) flat = flat && std::abs(dot(vpos(m, m.tris[3 * size_t(*f) + size_t(k)]) - vpos(m, v), n)) <= 1e-9;
  }
  if (flat) return {n, std::numeric_limits<double>::infinity()};
  if (!curved || cos_min < std::cos(kTangentDeg * M_PI / 180)) return {{}, 0};
  // A slide d in the plane leaves a triangle's plane at angle θ by d sin θ: at most kTangentOff.
  const double sin_max = std::sqrt(std::max(0.0, 1 - cos_min * cos_min));
  return {n, std::min(kTangentSlide, kTangentOff / std::max(sin_max, 1e-12))};
}

}  // namespace

VertexRoles label_vertex_roles(const Mesh& m, const Volume& vol, bool curved) {
  const size_t nv = m.num_vertices();
  const std::vector<int64_t> pair = vertex_pairs(m);
  std::vector<int32_t> region(nv, -1);  // the region of its tets, -2 for several
  for (size_t t = 0; t < m.num_tets(); ++t)
    for (int k = 0; k < 4; ++k) {
      int32_t& r = region[m.tets[4 * t + size_t(k)]];
      r = r == -1 || r == m.tet_region[t] ? m.tet_region[t] : -2;
    }
  const Stars tris = build_stars(nv, m.tris, 3);
  VertexRoles r;
  r.role.assign(nv, Role::fixed);
  r.plane_axis.assign(nv, 0);
  r.curve_at.assign(nv, Vec3{});
  r.tangent_n.assign(nv, Vec3{});
  r.slide.assign(nv, 0);
  r.curve_dir.assign(nv, Vec3{});
  for (uint32_t v = 0; v < nv; ++v) {
    if (pair[v] == -1) {
      if (region[v] >= 0) r.role[v] = Role::interior;
      continue;
    }
    const bool one_interface = pair[v] >= 0 && !on_box(m, vol, v);
    const auto [n, slide] = one_interface ? slide_plane(m, tris, v, curved) : std::pair{Vec3{}, 0.0};
    r.curve_at[v] = vpos(m, v);
    if (slide > 0) {
      r.role[v] = Role::tangent, r.tangent_n[v] = n, r.slide[v] = slide;
      continue;
    }
    const Vec3 d = one_interface ? crease_direction(m, tris, v) : Vec3{};
    if (norm(d) > 0) r.role[v] = Role::curve, r.curve_dir[v] = d, r.slide[v] = std::numeric_limits<double>::infinity();
    else ++r.features;
  }
  return r;
}

}  // namespace ivmesh
