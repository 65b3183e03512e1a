// What the improvement steps share (internal to src/quality/improve*.cpp, smooth.cpp): the mesh,
// the field, each vertex's role and stars, and the checks every move passes.
#pragma once
#include <vector>

#include "core/mesh.hpp"
#include "core/volume.hpp"
#include "quality/objective.hpp"
#include "quality/star.hpp"
#include "quality/vertex_roles.hpp"

namespace ivmesh::improve_detail {

struct Context {
  Mesh& m;
  const Volume& vol;
  Frame frame;
  double iso[2];
  VertexRoles roles;
  Stars tets, tris;  // vertex → tets, vertex → boundary triangles

  Context(Mesh& mesh, const Volume& volume, double iso1, double iso2);
  mutable size_t evals = 0;  // tet evaluations by the sequential steps (their work budget)
  double tet_q(size_t t) const { return ++evals, tet_objective(frame, m, t); }
  // The worst quality of v's tets where v is now; with a floor, any value ≤ floor as soon as one
  // tet is at or below it (enough to reject a candidate).
  double star_min(uint32_t v, double floor = -1e300) const;
  // Puts p into v's allowed set (onto its isosurface, or its plane); false when it cannot.
  bool constrain(uint32_t v, Vec3& p) const;
  // The normals of v's boundary triangles where v is now, and whether none has turned by 90° or more since.
  std::vector<Vec3> face_normals(uint32_t v) const;
  bool faces_kept(uint32_t v, const std::vector<Vec3>& before) const;
};

// Smart Laplacian then ascent for one vertex; true when it moved.
bool smooth_vertex(Context& c, uint32_t v);

}  // namespace ivmesh::improve_detail
