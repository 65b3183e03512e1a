#include <algorithm>
#include <cmath>

#include "core/field.hpp"
#include "quality/improve_context.hpp"
#include "quality/project.hpp"

namespace ivmesh::improve_detail {

Context::Context(Mesh& mesh, const Volume& volume, double iso1, double iso2)
    : m(mesh), vol(volume), frame(volume), iso{iso1, iso2}, roles(vertex_roles(mesh, volume)),
      tets(build_stars(mesh.num_vertices(), mesh.tets, 4)), tris(build_stars(mesh.num_vertices(), mesh.tris, 3)) {}

double Context::star_min(uint32_t v, double floor) const {
  double q = 1e300;
  for (const uint32_t* t = tets.begin(v); t != tets.end(v) && q > floor; ++t) q = std::min(q, tet_q(*t));
  return q;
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
  // On the surface: Newton steps from p, which must land close to where they started (a far jump
  // means another sheet of the surface) and inside the volume's extent.
  const double alpha = iso[r == Role::surface1 ? 0 : 1];
  const Vec3 start = p;
  if (!newton_to_iso(vol, alpha, p, 4) || norm2(p - start) > 0.25) return false;
  for (int a = 0; a < 3; ++a)
    if (!(p[a] >= -0.5 && p[a] <= double(vol.dims[size_t(a)]) - 0.5)) return false;
  const double g = norm(interpolant_gradient_index(vol, p));
  return g > 0 && std::abs(trilinear_value(vol, p) - alpha) <= 1e-3 * g;
}

std::vector<Vec3> Context::face_normals(uint32_t v) const {
  std::vector<Vec3> n;
  for (const uint32_t* t = tris.begin(v); t != tris.end(v); ++t) {
    const uint32_t* c = &m.tris[3 * size_t(*t)];
    n.push_back(cross(vpos(m, c[1]) - vpos(m, c[0]), vpos(m, c[2]) - vpos(m, c[0])));
  }
  return n;
}

bool Context::faces_kept(uint32_t v, const std::vector<Vec3>& before) const {
  const std::vector<Vec3> now = face_normals(v);
  for (size_t i = 0; i < now.size(); ++i)
    if (!(dot(now[i], before[i]) > 0)) return false;
  return true;
}

}  // namespace ivmesh::improve_detail
