#include "quality/vertex_roles.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "quality/star.hpp"

namespace ivmesh {
namespace {

// The one axis on whose image-extent plane (−½ or dims − ½, where caps lie) p sits; −1 if none or two.
int cap_axis(const Volume& vol, Vec3 p) {
  int axis = -1;
  for (int a = 0; a < 3; ++a)
    if (p[a] == -0.5 || p[a] == double(vol.dims[size_t(a)]) - 0.5) {
      if (axis >= 0) return -1;
      axis = a;
    }
  return axis;
}

// The boundary as triangles: the mesh's own, or (hex meshes) each quad split along its 0-2
// diagonal, so a folded quad marks its corners as a feature too.
struct BoundaryTris {
  std::vector<uint32_t> tris;
  std::vector<int32_t> tag;
};

BoundaryTris boundary_tris(const Mesh& m) {
  if (m.num_tris() > 0 || m.num_quads() == 0) return {m.tris, m.tri_tag};
  BoundaryTris b;
  for (size_t q = 0; q < m.num_quads(); ++q) {
    const uint32_t* c = &m.quads[4 * q];
    b.tris.insert(b.tris.end(), {c[0], c[1], c[2], c[0], c[2], c[3]});
    b.tag.insert(b.tag.end(), 2, m.quad_tag[q]);
  }
  return b;
}

std::array<Vec3, 3> physical_corners(const Mesh& m, const std::vector<uint32_t>& tris, const Volume& vol, size_t t) {
  std::array<Vec3, 3> p;
  for (size_t k = 0; k < 3; ++k) {
    const uint32_t v = tris[3 * t + k];
    const auto q = vol.to_physical(m.x[v], m.y[v], m.z[v]);
    p[k] = {q[0], q[1], q[2]};
  }
  return p;
}

Vec3 physical_normal(const Mesh& m, const std::vector<uint32_t>& tris, const Volume& vol, size_t t) {
  const std::array<Vec3, 3> p = physical_corners(m, tris, vol, t);
  return cross(p[1] - p[0], p[2] - p[0]);
}

// A sliver triangle (twice its area under kThin of its longest edge squared; 0.87 when
// equilateral): its normal is noise, so it marks no feature (smoothing may then repair it).
constexpr double kThin = 0.15;
bool thin(const Mesh& m, const std::vector<uint32_t>& tris, const Volume& vol, size_t t) {
  const std::array<Vec3, 3> p = physical_corners(m, tris, vol, t);
  const double l2 = std::max({norm2(p[1] - p[0]), norm2(p[2] - p[1]), norm2(p[0] - p[2])});
  return !(norm(cross(p[1] - p[0], p[2] - p[0])) >= kThin * l2);
}

// Marks both ends of every boundary edge whose faces meet at a sharp angle (same tag: mixed tags
// make the vertices fixed anyway), and lists those edges. Each edge is seen from its two faces;
// both give the same answer.
void mark_features(const Mesh& m, const std::vector<uint32_t>& tris, const Stars& tri_stars, const Volume& vol,
                   std::vector<uint8_t>& sharp, std::vector<std::pair<uint32_t, uint32_t>>& edges) {
  const double cos_limit = std::cos((180 - kFeatureDeg) * M_PI / 180);
  for (size_t t = 0; t < tris.size() / 3; ++t)
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = tris[3 * t + size_t(e)], b = tris[3 * t + size_t(e + 1) % 3];
      for (const uint32_t* u = tri_stars.begin(a); u != tri_stars.end(a); ++u) {
        const uint32_t* c = &tris[3 * size_t(*u)];
        if (*u <= t || (c[0] != b && c[1] != b && c[2] != b)) continue;
        const Vec3 na = physical_normal(m, tris, vol, t), nb = physical_normal(m, tris, vol, *u);
        const double l = norm(na) * norm(nb);
        if (thin(m, tris, vol, t) || thin(m, tris, vol, *u)) continue;  // no normal to judge by
        if (!(l > 0) || dot(na, nb) < cos_limit * l) sharp[a] = sharp[b] = 1, edges.push_back({a, b});
      }
    }
}

// Whether the sharp edges at v cut its fan of boundary triangles into sectors that are each flat
// (every normal within kSectorFlatDeg of the sector's mean) and of at least kSectorTris
// triangles: a QEF corner or edge between faces, as on the phantom, where every far-off feature
// passes. A fan that turns in many sharp steps is a rough surface (most of a noisy CT's "features",
// 81% of those over 0.25 voxel off the isosurface on the CT bone): its vertices slide instead.
// False also for a single sharp edge (a crease's end), and a fan that is no simple cycle.
constexpr double kSectorFlatDeg = 20;
constexpr size_t kSectorTris = 2;
bool flat_sectors(const Mesh& m, const std::vector<uint32_t>& tris, const Stars& tri_stars, const Volume& vol,
                  const std::vector<std::pair<uint32_t, uint32_t>>& edges, const Stars& at, uint32_t v) {
  const size_t n = tri_stars.size(v);
  std::vector<uint32_t> spoke(n), next(n), tri(n);  // triangle k: v, spoke[k], next[k] in turn
  for (size_t k = 0; k < n; ++k) {
    const uint32_t t = tri_stars.begin(v)[k], *c = &tris[3 * size_t(t)];
    const int i = c[0] == v ? 0 : c[1] == v ? 1 : 2;
    spoke[k] = c[(i + 1) % 3], next[k] = c[(i + 2) % 3], tri[k] = t;
  }
  std::vector<size_t> order{0};  // the fan, walked from triangle 0 across its next spoke
  while (order.size() <= n) {
    const auto f = std::find(spoke.begin(), spoke.end(), next[order.back()]);
    if (f == spoke.end()) return false;
    if (size_t(f - spoke.begin()) == order[0]) break;
    order.push_back(size_t(f - spoke.begin()));
  }
  if (order.size() != n) return false;
  auto sharp_spoke = [&](uint32_t w) {
    for (const uint32_t* e = at.begin(v); e != at.end(v); ++e)
      if ((edges[*e].first ^ edges[*e].second ^ v) == w) return true;
    return false;
  };
  std::vector<size_t> cuts;  // positions in `order` whose triangle starts a sector
  for (size_t i = 0; i < n; ++i)
    if (sharp_spoke(spoke[order[i]])) cuts.push_back(i);
  if (cuts.size() < 2) return false;
  const double cos_flat = std::cos(kSectorFlatDeg * M_PI / 180);
  for (size_t s = 0; s < cuts.size(); ++s) {
    const size_t b = cuts[s], e = s + 1 < cuts.size() ? cuts[s + 1] : cuts[0] + n;
    if (e - b < kSectorTris) return false;
    Vec3 mean{};
    for (size_t i = b; i < e; ++i) mean = mean + physical_normal(m, tris, vol, tri[order[i % n]]);
    for (size_t i = b; i < e; ++i) {
      const Vec3 nt = physical_normal(m, tris, vol, tri[order[i % n]]);
      if (!(dot(nt, mean) >= cos_flat * norm(nt) * norm(mean))) return false;
    }
  }
  return true;
}

// The direction of the feature curve through v: between its two neighbours along sharp edges;
// zero where it has another number of them (a corner, a junction, an end).
Vec3 curve_direction(const Mesh& m, const std::vector<std::pair<uint32_t, uint32_t>>& edges, const Stars& at, uint32_t v) {
  std::vector<uint32_t> nb;
  for (const uint32_t* e = at.begin(v); e != at.end(v); ++e) nb.push_back(edges[*e].first ^ edges[*e].second ^ v);
  sort_unique(nb);
  if (nb.size() != 2) return {};
  const Vec3 d = vpos(m, nb[1]) - vpos(m, nb[0]);
  return norm(d) > 0 ? (1.0 / norm(d)) * d : Vec3{};
}

}  // namespace

VertexRoles vertex_roles(const Mesh& m, const Volume& vol, bool curves) {
  const size_t nv = m.num_vertices();
  std::vector<uint8_t> tags(nv, 0), sharp(nv, 0);  // bit t for tag t
  const BoundaryTris b = boundary_tris(m);
  for (size_t f = 0; f < b.tag.size(); ++f)
    for (int k = 0; k < 3; ++k) tags[b.tris[3 * f + size_t(k)]] |= uint8_t(1u << (b.tag[f] & 7));
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  const Stars tri_stars = build_stars(nv, b.tris, 3);
  mark_features(m, b.tris, tri_stars, vol, sharp, edges);
  const Stars at = build_stars(nv, edges.size(), 2, [&](size_t e, int k) { return k ? edges[e].second : edges[e].first; });
  if (m.num_quads() == 0) {  // tets: rough fans are no feature (hexes keep every sharp edge's, for their curves)
    std::vector<uint8_t> flat(nv, 0);
    for (uint32_t v = 0; v < nv; ++v) flat[v] = sharp[v] && flat_sectors(m, b.tris, tri_stars, vol, edges, at, v);
    // A crease's own vertices pass; those a sharp edge away stay with them (the chamfer beside a
    // voxel-scale edge turns in two steps, so its fans are rough).
    for (uint32_t v = 0; v < nv; ++v) {
      bool near = flat[v];
      for (const uint32_t* e = at.begin(v); e != at.end(v) && !near; ++e) near = flat[edges[*e].first ^ edges[*e].second ^ v];
      sharp[v] = near;
    }
  }
  VertexRoles r;
  r.role.assign(nv, Role::fixed);
  r.plane_axis.assign(nv, 0);
  if (curves) r.curve_dir.assign(nv, Vec3{}), r.curve_at.assign(nv, Vec3{});
  for (size_t v = 0; v < nv; ++v) {
    const int axis = tags[v] == 1u << tag_volume_edge ? cap_axis(vol, vpos(m, uint32_t(v))) : -1;
    if (tags[v] == 0) r.role[v] = Role::interior;
    else if (sharp[v]) {
      ++r.features;
      const Vec3 d = curves && (tags[v] == 1u << tag_iso1 || tags[v] == 1u << tag_iso2)
                         ? curve_direction(m, edges, at, uint32_t(v)) : Vec3{};
      if (norm(d) > 0) r.role[v] = Role::curve, r.curve_dir[v] = d, r.curve_at[v] = vpos(m, uint32_t(v));
    } else if (tags[v] == 1u << tag_iso1) r.role[v] = Role::surface1;
    else if (tags[v] == 1u << tag_iso2) r.role[v] = Role::surface2;
    else if (axis >= 0) r.role[v] = Role::plane, r.plane_axis[v] = uint8_t(axis);
  }
  return r;
}

}  // namespace ivmesh
