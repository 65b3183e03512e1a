// The checks every improvement move passes (quality/improve_context.hpp): a boundary face may not
// turn from facing the isosurface's outside to facing its inside, even by a small turn that the
// 90° check lets through (a fold in the making), and a face already facing wrong, or a sub-voxel
// one, is free.
#include <catch2/catch.hpp>

#include "quality/improve_context.hpp"

using namespace ivmesh;
using namespace ivmesh::improve_detail;

namespace {

// F = x: the gradient is +x everywhere.
Volume ramp() {
  Volume v = make_volume(9, 9, 9);
  for (int64_t k = 0; k < 9; ++k)
    for (int64_t j = 0; j < 9; ++j)
      for (int64_t i = 0; i < 9; ++i) v.at(i, j, k) = float(i);
  return v;
}

// One tet, scaled by s about (3, 3, 3), and its face (0, 1, 2) on surface 1, whose normal
// (−0.4, −4, 0) is almost perpendicular to the gradient: cosine −0.0995.
Mesh one_face(double s) {
  Mesh m;
  m.add_vertex(3, 3, 3), m.add_vertex(3 + 2 * s, 3 - 0.2 * s, 3), m.add_vertex(3, 3, 3 + 2 * s);
  m.add_vertex(3 + s, 3 + 2 * s, 3 + s);
  m.tets = {0, 1, 2, 3};
  m.tris = {0, 1, 2};
  m.tri_tag = {1};
  return m;
}

}  // namespace

TEST_CASE("improve context: a face may not turn against the isosurface, by any angle", "[improve]") {
  const Volume vol = ramp();
  Mesh m = one_face(1);
  const Context c(m, vol, 0, 0);
  REQUIRE(c.iso_side[1] == -1);  // the raw faces' majority: n · ∇F < 0 is outward
  CHECK(c.iso_alignment(0, tri_normal(m, 0)) == Approx(0.0995).epsilon(0.01));
  const std::vector<Vec3> before = c.face_normals(1);
  // Vertex 1 up by 0.6: the normal turns 17° to (0.8, −4, 0), across the plane normal to ∇F.
  m.y[1] = 3.4;
  CHECK(dot(tri_normal(m, 0), before[0]) > 0);  // the 90° check alone would keep it
  CHECK(c.iso_alignment(0, tri_normal(m, 0)) < 0);
  CHECK(!c.faces_kept(1, before));
  m.y[1] = 2.7;  // a turn the other way, further onto the outside: cosine +0.148
  CHECK(c.faces_kept(1, before));
}

TEST_CASE("improve context: a face facing wrong already, or a sub-voxel one, is free", "[improve]") {
  const Volume vol = ramp();
  Mesh m = one_face(1);
  Context c(m, vol, 0, 0);
  c.iso_side[1] = 1;  // as if the other faces said the face faces wrong
  const std::vector<Vec3> before = c.face_normals(1);
  m.y[1] = 3.4;
  CHECK(c.faces_kept(1, before));
  Mesh tiny = one_face(0.1);  // edges of 0.2 voxel: its centroid's gradient says little (the
                              // same turn, across the plane normal to the gradient)
  Context t(tiny, vol, 0, 0);
  t.iso_side[1] = -1;
  const std::vector<Vec3> tiny_before = t.face_normals(1);
  tiny.y[1] = 3.04;
  CHECK(dot(tri_normal(tiny, 0), tiny_before[0]) > 0);
  CHECK(t.faces_kept(1, tiny_before));
}
