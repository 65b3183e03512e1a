// Which boundary vertices the tet improvement keeps as features (quality/vertex_roles.hpp): the
// QEF's sharp edges of a box stay, while the creases that noise puts into a sphere's dual contour
// slide on the surface.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>

#include "extract/mesher.hpp"
#include "quality/vertex_roles.hpp"
#include "synth/analytic.hpp"
#include "synth/noise.hpp"

using namespace ivmesh;

namespace {

Mesh raw_mesh(const Volume& v, double iso) {
  MeshParams p;
  p.selection.tol = 0;
  p.region.iso1 = iso;
  p.improve = false;
  return mesh_volume(v, p).mesh;
}

size_t boundary_vertices(const Mesh& m) {
  std::vector<uint8_t> on(m.num_vertices(), 0);
  for (uint32_t v : m.tris) on[v] = 1;
  return size_t(std::count(on.begin(), on.end(), 1));
}

}  // namespace

TEST_CASE("vertex roles: a box's edges are features, a noisy sphere's creases are not", "[improve]") {
  SECTION("box") {
    const Vec3 half{10.4, 9.6, 8.45}, offset{0.1, 0.2, 0.3};
    const AnalyticCase c = make_box(41, half, offset);
    REQUIRE(c.volume.origin == std::array<double, 3>{0, 0, 0});  // index space is physical space
    const Mesh m = raw_mesh(c.volume, c.iso);
    const VertexRoles r = vertex_roles(m, c.volume);
    const Vec3 centre = grid_centre(cube_grid(41)) + offset;
    // Each voxel-long piece of the 12 edges, away from the corners: whether a vertex on it is kept.
    std::map<std::array<int, 4>, bool> pieces;
    for (uint32_t v = 0; v < m.num_vertices(); ++v) {
      const Vec3 d = Vec3{m.x[v], m.y[v], m.z[v]} - centre;
      std::array<int, 4> key{0, 0, 0, 0};
      int near_faces = 0, along = -1;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(std::abs(d[a]) - half[a]) < 0.3) ++near_faces, key[size_t(a)] = d[a] > 0 ? 1 : -1;
        if (std::abs(d[a]) < half[a] - 2) along = a, key[3] = int(std::floor(d[a]));
      }
      if (near_faces != 2 || along < 0) continue;
      pieces[key] = pieces[key] || r.role[v] == Role::fixed;
    }
    const size_t held = size_t(std::count_if(pieces.begin(), pieces.end(), [](const auto& p) { return p.second; }));
    INFO("edge pieces " << pieces.size() << ", held " << held << ", features " << r.features);
    REQUIRE(pieces.size() > 100);
    CHECK(double(held) >= 0.97 * double(pieces.size()));  // 119 of 120, as before the fan test
  }
  SECTION("noisy sphere") {
    const Grid g = cube_grid(41);
    const Vec3 centre = grid_centre(g);
    Volume v = sample_field(g, [&](Vec3 p) { return 14.2 - norm(p - centre); });
    Rng rng(7);
    for (float& f : v.data) f += float(0.25 * rng.normal());
    const Mesh m = raw_mesh(v, 0);
    const VertexRoles r = vertex_roles(m, v);
    const size_t nb = boundary_vertices(m);
    INFO("boundary vertices " << nb << ", features " << r.features);
    REQUIRE(nb > 1000);
    CHECK(double(r.features) <= 0.25 * double(nb));  // 889 of 4,748 (2,402 without the fan test)
  }
}
