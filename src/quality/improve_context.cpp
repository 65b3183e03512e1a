#include <algorithm>
#include <cmath>
#include <utility>

#include "core/field.hpp"
#include "quality/improve_context.hpp"
#include "quality/project.hpp"

namespace ivmesh::improve_detail {

Context::Context(Mesh& mesh, const Volume& volume, double iso1, double iso2, bool curves)
    : Context(mesh, volume, iso1, iso2, vertex_roles(mesh, volume, curves)) {
  std::array<size_t, 3> plus{0, 0, 0}, minus{0, 0, 0};
  for (size_t f = 0; f < mesh.num_tris(); ++f) {
    const int32_t tag = mesh.tri_tag.empty() ? 0 : mesh.tri_tag[f];
    if (tag != 1 && tag != 2) continue;
    const double d = dot(tri_normal(mesh, f), interpolant_gradient_index(volume, tri_centroid(mesh, f)));
    (d > 0 ? plus : minus)[size_t(tag)] += d != 0;
  }
  for (int s = 1; s <= 2; ++s) iso_side[size_t(s)] = plus[size_t(s)] > minus[size_t(s)] ? 1 : plus[size_t(s)] < minus[size_t(s)] ? -1 : 0;
}

Context::Context(Mesh& mesh, const Volume& volume, double iso1, double iso2, VertexRoles r)
    : m(mesh), vol(volume), frame(volume), iso{iso1, iso2}, roles(std::move(r)),
      tets(build_stars(mesh.num_vertices(), mesh.tets, 4)), tris(build_stars(mesh.num_vertices(), mesh.tris, 3)),
      hexes(build_stars(mesh.num_vertices(), mesh.hexes, 8)) {}

double Context::star_min(uint32_t v, double floor, double* ratio2, double* each) const {
  double q = 1e300, r2 = 0;
  for (const uint32_t* t = tets.begin(v); t != tets.end(v) && q > floor; ++t) {
    double r = 0;
    const double here = ratio2 ? (++evals, tet_objective(frame, m, *t, r)) : tet_q(*t);
    if (each) each[t - tets.begin(v)] = here;
    q = std::min(q, here), r2 = std::max(r2, r);
  }
  if (ratio2) *ratio2 = r2;
  for (const uint32_t* h = hexes.begin(v); h != hexes.end(v) && q > floor; ++h) q = std::min(q, hex_q(*h));
  return q;
}

double Context::star_ratio2(uint32_t v) const {
  double r = 0;
  for (const uint32_t* t = tets.begin(v); t != tets.end(v); ++t) r = std::max(r, tet_edge_ratio2(frame, m, *t));
  return r;
}

namespace {

double cosine(Vec3 a, Vec3 b) {
  const double l = norm(a) * norm(b);
  return l > 0 ? dot(a, b) / l : -1.0;
}

}  // namespace

Context::Guard Context::guard(uint32_t v, double ratio2) const {
  Guard g{face_normals(v), std::max(ratio2 >= 0 ? ratio2 : star_ratio2(v), ratio2_cap), {}, {}};
  for (const uint32_t* f = tris.begin(v); f != tris.end(v); ++f)
    for (int e = 0; e < 3; ++e) {  // the faces across each edge of f
      const uint32_t a = m.tris[3 * size_t(*f) + size_t(e)], b = m.tris[3 * size_t(*f) + size_t(e + 1) % 3];
      for (const uint32_t* h = tris.begin(a); h != tris.end(a); ++h) {
        const uint32_t* c = &m.tris[3 * size_t(*h)];
        if (*h != *f && (c[0] == b || c[1] == b || c[2] == b)) {
          g.pairs.push_back({*f, *h});
          g.pair_cos.push_back(cosine(tri_normal(m, *f), tri_normal(m, *h)));
        }
      }
    }
  return g;
}

bool Context::kept(uint32_t v, const Guard& g, double ratio2) const {
  if (!faces_kept(v, g.normals) || (ratio2 >= 0 ? ratio2 : star_ratio2(v)) > g.ratio2_limit) return false;
  for (size_t i = 0; i < g.pairs.size(); ++i)
    if (cosine(tri_normal(m, g.pairs[i].first), tri_normal(m, g.pairs[i].second)) < std::min(g.pair_cos[i], kFoldCos))
      return false;
  return true;
}

Vec3 Context::tangential(uint32_t v, Vec3 d) const {
  const Role r = roles.role[v];
  if (r == Role::plane) d[roles.plane_axis[v]] = 0;
  if (r == Role::curve) d = dot(d, roles.curve_dir[v]) * roles.curve_dir[v];
  if (r == Role::tangent) d = d - dot(d, roles.tangent_n[v]) * roles.tangent_n[v];
  if (r == Role::surface1 || r == Role::surface2) {
    const Vec3 g = interpolant_gradient_index(vol, vpos(m, v));
    const double g2 = norm2(g);
    if (g2 > 0) d = d - (dot(d, g) / g2) * g;
  }
  return d;
}

bool Context::constrain(uint32_t v, Vec3& p) const {
  const Role r = roles.role[v];
  if (r == Role::fixed) return false;
  if (r == Role::plane) {
    const int a = roles.plane_axis[v];
    p[a] = vpos(m, v)[a];
    return true;
  }
  if (r == Role::interior) return true;
  if (r == Role::curve) {  // within kCurveSlide of where it was: the chord leaves a curved edge
    const Vec3 o = roles.curve_at[v], t = roles.curve_dir[v];
    const double cap = roles.slide.empty() ? kCurveSlide : roles.slide[v];
    p = o + std::clamp(dot(p - o, t), -cap, cap) * t;
    return true;
  }
  if (r == Role::tangent) {  // in its plane, within its slide of where it was
    const Vec3 o = roles.curve_at[v], n = roles.tangent_n[v];
    const Vec3 d = (p - o) - dot(p - o, n) * n;
    const double l = norm(d), cap = roles.slide[v];
    p = o + (l > cap ? cap / l : 1.0) * d;
    return true;
  }
  return onto_level(level[v], p, 0.5);
}

void Context::take_levels() {
  level.assign(m.num_vertices(), 0.0);
  for (uint32_t v = 0; v < m.num_vertices(); ++v)
    if (roles.role[v] == Role::surface1 || roles.role[v] == Role::surface2) {
      const double alpha = iso[roles.role[v] == Role::surface1 ? 0 : 1];
      const Vec3 p = vpos(m, v);
      const double g = norm(interpolant_gradient_index(vol, p)), f = trilinear_value(vol, p);
      level[v] = std::clamp(f, alpha - kProjectFrom * g, alpha + kProjectFrom * g);
    }
}

bool Context::onto_level(double alpha, Vec3& p, double max_jump) const {
  return ivmesh::onto_level(vol, alpha, p, max_jump);
}

std::vector<Vec3> Context::face_normals(uint32_t v) const {
  std::vector<Vec3> n;
  for (const uint32_t* t = tris.begin(v); t != tris.end(v); ++t) n.push_back(tri_normal(m, *t));
  return n;
}

std::pair<Vec3, int> Context::iso_reference(uint32_t f) const {
  const int32_t tag = m.tri_tag.empty() ? 0 : m.tri_tag[f];
  const int side = tag == 1 || tag == 2 ? iso_side[size_t(tag)] : 0;
  if (side == 0) return {Vec3{}, 0};
  const uint32_t* t = &m.tris[3 * size_t(f)];
  const Vec3 a = vpos(m, t[0]), b = vpos(m, t[1]), c = vpos(m, t[2]);
  if (std::max({norm(b - a), norm(c - b), norm(a - c)}) < 0.5) return {Vec3{}, 0};  // sub-voxel: the gradient says little
  return {interpolant_gradient_index(vol, (1.0 / 3.0) * (a + b + c)), side};
}

double Context::iso_alignment(uint32_t f, Vec3 normal) const {
  const auto [g, side] = iso_reference(f);
  return side == 0 ? 1 : side * cosine(normal, g);
}

bool Context::faces_kept(uint32_t v, const std::vector<Vec3>& before) const {
  const std::vector<Vec3> now = face_normals(v);
  size_t i = 0;
  for (const uint32_t* f = tris.begin(v); f != tris.end(v); ++f, ++i) {
    if (!(dot(now[i], before[i]) > 0)) return false;
    const auto [g, side] = iso_reference(*f);  // turned from facing outside to facing inside?
    if (side != 0 && side * cosine(now[i], g) < 0 && side * cosine(before[i], g) >= 0) return false;
  }
  return true;
}

}  // namespace ivmesh::improve_detail
