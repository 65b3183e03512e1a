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

std::array<Vec3, 3> physical_corners(const Mesh& m, const Volume& vol, size_t t) {
  std::array<Vec3, 3> p;
  for (size_t k = 0; k < 3; ++k) {
    const uint32_t v = m.tris[3 * t + k];
    const auto q = vol.to_physical(m.x[v], m.y[v], m.z[v]);
    p[k] = {q[0], q[1], q[2]};
  }
  return p;
}

Vec3 physical_normal(const Mesh& m, const Volume& vol, size_t t) {
  const std::array<Vec3, 3> p = physical_corners(m, vol, t);
  return cross(p[1] - p[0], p[2] - p[0]);
}

// A sliver triangle (twice its area under kThin of its longest edge squared; 0.87 when
// equilateral): its normal is noise, so it marks no feature (smoothing may then repair it).
constexpr double kThin = 0.15;
bool thin(const Mesh& m, const Volume& vol, size_t t) {
  const std::array<Vec3, 3> p = physical_corners(m, vol, t);
  const double l2 = std::max({norm2(p[1] - p[0]), norm2(p[2] - p[1]), norm2(p[0] - p[2])});
  return !(norm(cross(p[1] - p[0], p[2] - p[0])) >= kThin * l2);
}

// Marks both ends of every boundary edge whose faces meet at a sharp angle (same tag: mixed tags
// make the vertices fixed anyway). Each edge is seen from its two faces; both give the same answer.
void mark_features(const Mesh& m, const Volume& vol, std::vector<uint8_t>& sharp) {
  const Stars tri_stars = build_stars(m.num_vertices(), m.tris, 3);
  const double cos_limit = std::cos((180 - kFeatureDeg) * M_PI / 180);
  for (size_t t = 0; t < m.num_tris(); ++t)
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = m.tris[3 * t + size_t(e)], b = m.tris[3 * t + size_t(e + 1) % 3];
      for (const uint32_t* u = tri_stars.begin(a); u != tri_stars.end(a); ++u) {
        const uint32_t* c = &m.tris[3 * size_t(*u)];
        if (*u <= t || (c[0] != b && c[1] != b && c[2] != b)) continue;
        const Vec3 na = physical_normal(m, vol, t), nb = physical_normal(m, vol, *u);
        const double l = norm(na) * norm(nb);
        if (thin(m, vol, t) || thin(m, vol, *u)) continue;  // no normal to judge by
        if (!(l > 0) || dot(na, nb) < cos_limit * l) sharp[a] = sharp[b] = 1;
      }
    }
}

}  // namespace

VertexRoles vertex_roles(const Mesh& m, const Volume& vol) {
  const size_t nv = m.num_vertices();
  std::vector<uint8_t> tags(nv, 0), sharp(nv, 0);  // bit t for tag t
  for (size_t f = 0; f < m.num_tris(); ++f)
    for (int k = 0; k < 3; ++k) tags[m.tris[3 * f + size_t(k)]] |= uint8_t(1u << (m.tri_tag[f] & 7));
  mark_features(m, vol, sharp);
  VertexRoles r;
  r.role.assign(nv, Role::fixed);
  r.plane_axis.assign(nv, 0);
  for (size_t v = 0; v < nv; ++v) {
    const int axis = tags[v] == 1u << tag_volume_edge ? cap_axis(vol, vpos(m, uint32_t(v))) : -1;
    if (tags[v] == 0) r.role[v] = Role::interior;
    else if (sharp[v]) ++r.features;
    else if (tags[v] == 1u << tag_iso1) r.role[v] = Role::surface1;
    else if (tags[v] == 1u << tag_iso2) r.role[v] = Role::surface2;
    else if (axis >= 0) r.role[v] = Role::plane, r.plane_axis[v] = uint8_t(axis);
  }
  return r;
}

}  // namespace ivmesh
