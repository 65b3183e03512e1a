// How each vertex may move during improvement (paper §7): interior vertices anywhere; boundary
// vertices within their surface (tag 1 on F = α1, tag 2 on F = α2) or their cap plane (tag 4, on
// the image extent); the rest stay: the outer boundary (tag 3), where tags meet, and sharp features
// (a boundary edge whose two faces meet at less than kFeatureDeg, in physical space, as a QEF corner
// or sharp edge makes them; sliver triangles, whose normals are noise, mark none; in tet meshes
// only where those edges cut the vertex's fan into flat sectors, vertex_roles.cpp). Vertices near a
// feature slide on their own level of F (improve_context.hpp), which keeps them on its planes.
// A hex mesh's boundary is its quads, each judged as its two triangles across the 0-2 diagonal.
#pragma once
#include <cstdint>
#include <vector>

#include "core/mesh.hpp"
#include "core/vec3.hpp"
#include "core/volume.hpp"

namespace ivmesh {

inline constexpr double kFeatureDeg = 150;

// curve (only when asked for, hexes): a vertex on a feature curve (two sharp edges, one surface),
// which slides along the curve's chord through it, curve_dir, and so keeps the feature.
// tangent (labels meshes, quality/label_roles.hpp): a vertex on one interface, which slides in the
// plane through where it was (curve_at) normal to tangent_n, at most slide[v] from there (labels
// meshes' curve vertices, on the crease of two planes, likewise slide at most slide[v]).
enum class Role : uint8_t { interior, surface1, surface2, plane, fixed, curve, tangent };

struct VertexRoles {
  std::vector<Role> role;
  std::vector<uint8_t> plane_axis;  // for Role::plane: the axis whose coordinate stays
  size_t features = 0;              // boundary vertices kept for a sharp feature
  std::vector<Vec3> curve_dir;      // for Role::curve: the unit direction it slides along
  std::vector<Vec3> curve_at;       // and where it was (Role::curve and Role::tangent)
  std::vector<Vec3> tangent_n;      // for Role::tangent: the unit normal of its plane
  std::vector<double> slide;        // empty, or how far a tangent or curve vertex may go from curve_at (index units)
};

// How far a curve vertex may slide from where it was (index units): on a rim of radius R the
// chord leaves the edge by about kCurveSlide² / 2R.
inline constexpr double kCurveSlide = 0.35;

VertexRoles vertex_roles(const Mesh& index_mesh, const Volume& volume, bool curves = false);

}  // namespace ivmesh
