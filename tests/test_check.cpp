#include <array>
#include <catch2/catch.hpp>
#include <map>
#include <set>
#include <tuple>

#include "check/checker.hpp"
#include "core/error.hpp"
#include "core/vec3.hpp"

using namespace ivmesh;
using nlohmann::json;

namespace {

Vec3 P(const Mesh& m, uint32_t i) { return {m.x[i], m.y[i], m.z[i]}; }

// Adds a tet, swapping two vertices if needed so it is positively oriented.
void add_tet(Mesh& m, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  if (orient6(P(m, a), P(m, b), P(m, c), P(m, d)) < 0) std::swap(c, d);
  m.tets.insert(m.tets.end(), {a, b, c, d});
  m.tet_region.push_back(1);
}

// Unit-cube cells on an integer lattice, sharing lattice vertices; tets (Kuhn, 6 per cube, or
// 5 per cube for a single cube) or hexes.
struct Lattice {
  Mesh m;
  std::map<std::tuple<int, int, int>, uint32_t> ids;
  uint32_t at(int i, int j, int k, double dx = 0) {
    auto key = std::make_tuple(i, j, k);
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    const uint32_t v = m.add_vertex(i + dx, j, k);
    ids[key] = v;
    return v;
  }
  void kuhn_cube(int i, int j, int k) {
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (const auto& p : perms) {
      int c[3] = {i, j, k};
      uint32_t v[4];
      v[0] = at(c[0], c[1], c[2]);
      for (int s = 0; s < 3; ++s) {
        c[p[s]] += 1;
        v[s + 1] = at(c[0], c[1], c[2]);
      }
      add_tet(m, v[0], v[1], v[2], v[3]);
    }
  }
  void hex(int i, int j, int k) {
    const int c[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    for (const auto& o : c) m.hexes.push_back(at(i + o[0], j + o[1], k + o[2]));
    m.hex_region.push_back(1);
  }
};

Mesh five_tet_cube() {
  Mesh m;
  for (int v = 0; v < 8; ++v) m.add_vertex(v & 1, (v >> 1) & 1, (v >> 2) & 1);
  add_tet(m, 1, 0, 3, 5);
  add_tet(m, 2, 0, 3, 6);
  add_tet(m, 4, 0, 5, 6);
  add_tet(m, 7, 3, 5, 6);
  add_tet(m, 0, 3, 5, 6);
  return m;
}

// Stores the computed boundary of m as tagged faces (outward, as each tet sees them).
void store_boundary(Mesh& m, int32_t tag) {
  const int faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  std::map<std::array<uint32_t, 3>, std::pair<int, std::array<uint32_t, 3>>> seen;
  for (size_t t = 0; t < m.num_tets(); ++t)
    for (const auto& f : faces) {
      std::array<uint32_t, 3> v{m.tets[4 * t + size_t(f[0])], m.tets[4 * t + size_t(f[1])],
                                m.tets[4 * t + size_t(f[2])]};
      auto k = v;
      std::sort(k.begin(), k.end());
      auto& e = seen[k];
      ++e.first;
      e.second = v;
    }
  for (const auto& [k, e] : seen)
    if (e.first == 1) {
      m.tris.insert(m.tris.end(), e.second.begin(), e.second.end());
      m.tri_tag.push_back(tag);
    }
}

void expect_valid_closed_ball(const json& r, double volume) {
  INFO(r.dump(1));
  CHECK(r["valid"] == true);
  CHECK(r["volume"].get<double>() == Approx(volume));
  CHECK(r["inverted"] == 0);
  CHECK(r["zero_volume"] == 0);
  CHECK(r["nonconforming_faces"] == 0);
  CHECK(r["hanging_nodes"] == 0);
  CHECK(r["boundary"]["closed"] == true);
  CHECK(r["boundary"]["manifold"] == true);
  REQUIRE(r["boundary"]["components"].size() == 1);
  CHECK(r["boundary"]["components"][0]["euler"] == 2);
  CHECK(r["boundary"]["components"][0]["genus"] == 0);
}

}  // namespace

TEST_CASE("check: cube split into 5 and into 6 tets is valid", "[check]") {
  const json r5 = check_mesh(five_tet_cube());
  expect_valid_closed_ball(r5, 1.0);
  CHECK(r5["counts"]["tets"] == 5);
  CHECK(r5["boundary"]["faces"] == 12);
  Lattice l;
  l.kuhn_cube(0, 0, 0);
  const json r6 = check_mesh(l.m);
  expect_valid_closed_ball(r6, 1.0);
  CHECK(r6["counts"]["tets"] == 6);
  CHECK(r6["quality"]["joe_liu"]["min"].get<double>() > 0);
  CHECK(r6["quality"]["scaled_jacobian"]["count"] == 0);
  CHECK(r6["boundary"]["stored_faces_match"].is_null());
  CHECK(r6["boundary"]["components"][0]["tag"].is_null());
}

TEST_CASE("check: hex cube and 2x2x2 hex block are valid", "[check]") {
  Lattice a;
  a.hex(0, 0, 0);
  const json r1 = check_mesh(a.m);
  expect_valid_closed_ball(r1, 1.0);
  CHECK(r1["quality"]["scaled_jacobian"]["min"].get<double>() == Approx(1.0));
  CHECK(r1["boundary"]["faces"] == 6);
  Lattice b;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) b.hex(i, j, k);
  const json r8 = check_mesh(b.m);
  expect_valid_closed_ball(r8, 8.0);
  CHECK(r8["boundary"]["faces"] == 24);
}

TEST_CASE("check: a ring of cubes has genus 1 (tets and hexes)", "[check]") {
  for (bool hex : {false, true}) {
    Lattice l;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        if (!(i == 1 && j == 1)) hex ? l.hex(i, j, 0) : l.kuhn_cube(i, j, 0);
    const json r = check_mesh(l.m);
    INFO(r.dump(1));
    CHECK(r["valid"] == true);
    CHECK(r["volume"].get<double>() == Approx(8.0));
    REQUIRE(r["boundary"]["components"].size() == 1);
    CHECK(r["boundary"]["components"][0]["euler"] == 0);
    CHECK(r["boundary"]["components"][0]["genus"] == 1);
  }
}

TEST_CASE("check: an inverted tet is found", "[check]") {
  Lattice l;
  l.kuhn_cube(0, 0, 0);
  std::swap(l.m.tets[4 * 2 + 1], l.m.tets[4 * 2 + 2]);
  const json r = check_mesh(l.m);
  CHECK(r["valid"] == false);
  CHECK(r["inverted"] == 1);
  CHECK(r["examples"]["inverted"][0] == 2);
  CHECK(r["quality"]["joe_liu"]["min"].get<double>() < 0);
}

TEST_CASE("check: a zero-volume tet is found", "[check]") {
  Mesh m = five_tet_cube();
  const uint32_t v = m.add_vertex(0.5, 0.5, 0);  // in the plane of 0,1,2
  m.tets.insert(m.tets.end(), {0, 1, 2, v});
  const json r = check_mesh(m);
  CHECK(r["valid"] == false);
  CHECK(r["zero_volume"] == 1);
}

TEST_CASE("check: a face shared by three tets is nonconforming", "[check]") {
  Mesh m;
  const uint32_t a = m.add_vertex(0, 0, 0), b = m.add_vertex(1, 0, 0), c = m.add_vertex(0, 1, 0);
  const uint32_t d = m.add_vertex(0.2, 0.2, 1), e = m.add_vertex(0.2, 0.2, -1), f = m.add_vertex(0.3, 0.3, 2);
  add_tet(m, a, b, c, d);
  add_tet(m, a, b, c, e);
  add_tet(m, a, b, c, f);
  const json r = check_mesh(m);
  CHECK(r["valid"] == false);
  CHECK(r["nonconforming_faces"].get<int>() >= 1);
  CHECK(r["nonconforming_detail"]["shared_3plus"] == 1);
}

TEST_CASE("check: two tets on the same side of their shared face are nonconforming", "[check]") {
  Mesh m;
  const uint32_t a = m.add_vertex(0, 0, 0), b = m.add_vertex(1, 0, 0), c = m.add_vertex(0, 1, 0);
  const uint32_t d = m.add_vertex(0.2, 0.2, 1), f = m.add_vertex(0.3, 0.3, 2);
  add_tet(m, a, b, c, d);
  add_tet(m, a, b, c, f);
  const json r = check_mesh(m);
  CHECK(r["valid"] == false);
  CHECK(r["nonconforming_detail"]["same_side"] == 1);
}

TEST_CASE("check: a hanging node on an edge is found", "[check]") {
  Mesh m;
  const uint32_t a = m.add_vertex(0, 0, 0), b = m.add_vertex(2, 0, 0), c = m.add_vertex(1, 2, 0);
  const uint32_t d = m.add_vertex(1, 0.5, 1), e = m.add_vertex(1, 0.5, -1);
  add_tet(m, a, b, c, d);
  add_tet(m, a, b, c, e);
  // A third tet with a vertex at the midpoint of edge ab, on the -y side.
  const uint32_t mid = m.add_vertex(1, 0, 0), p = m.add_vertex(0.5, -1, 0), q = m.add_vertex(1.5, -1, 0),
                 s = m.add_vertex(1, -1, 1);
  add_tet(m, mid, p, q, s);
  const json r = check_mesh(m);
  INFO(r.dump(1));
  CHECK(r["valid"] == false);
  CHECK(r["hanging_nodes"] == 1);
  CHECK(r["examples"]["hanging_nodes"][0] == mid);
}

TEST_CASE("check: a hanging node inside a face (coarse against fine) is found", "[check]") {
  // A big tet on z >= 0 with base (0,0,0),(2,0,0),(0,2,0); below it, the same base split into 4
  // triangles by its edge midpoints, each coned to a point below: midpoints hang on the big face.
  Mesh m;
  const uint32_t a = m.add_vertex(0, 0, 0), b = m.add_vertex(2, 0, 0), c = m.add_vertex(0, 2, 0);
  const uint32_t top = m.add_vertex(0.5, 0.5, 1), bot = m.add_vertex(0.5, 0.5, -1);
  const uint32_t ab = m.add_vertex(1, 0, 0), bc = m.add_vertex(1, 1, 0), ca = m.add_vertex(0, 1, 0);
  add_tet(m, a, b, c, top);
  add_tet(m, a, ab, ca, bot);
  add_tet(m, ab, b, bc, bot);
  add_tet(m, ca, bc, c, bot);
  add_tet(m, ab, bc, ca, bot);
  const json r = check_mesh(m);
  INFO(r.dump(1));
  CHECK(r["valid"] == false);
  CHECK(r["hanging_nodes"] == 3);
}

namespace {
// A Kuhn cube at (i,j,k) mirrored in y: its faces normal to x and z are split on the other diagonal.
void mirrored_kuhn_cube(Lattice& l, int i, int j, int k) {
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms) {
    int c[3] = {0, 0, 0};
    uint32_t v[4];
    auto id = [&](int x, int y, int z) { return l.at(i + x, j + 1 - y, k + z); };
    v[0] = id(c[0], c[1], c[2]);
    for (int s = 0; s < 3; ++s) {
      c[p[s]] += 1;
      v[s + 1] = id(c[0], c[1], c[2]);
    }
    add_tet(l.m, v[0], v[1], v[2], v[3]);
  }
}
}  // namespace

TEST_CASE("check: mismatched diagonals on a shared square face are found", "[check]") {
  // On the outside: the square's edges get four boundary faces.
  Lattice two;
  two.kuhn_cube(0, 0, 0);
  mirrored_kuhn_cube(two, 1, 0, 0);
  json r = check_mesh(two.m);
  CHECK(r["valid"] == false);
  CHECK(r["boundary"]["nonmanifold_edges"] == 4);
  CHECK(r["volume"].get<double>() == Approx(2.0));
  // Inside a block: each mismatched square becomes a flat pocket of 4 faces, folded at its edges.
  Lattice block;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        if (i == 1 && j == 1 && k == 1)
          mirrored_kuhn_cube(block, i, j, k);
        else
          block.kuhn_cube(i, j, k);
  r = check_mesh(block.m);
  INFO(r["boundary"].dump(1));
  CHECK(r["valid"] == false);
  CHECK(r["boundary"]["folds"].get<int>() >= 4);
  CHECK(r["boundary"]["components"].size() > 1);
}

TEST_CASE("check: a hex glued to tet triangles is nonconforming", "[check]") {
  Lattice l;
  l.hex(0, 0, 0);
  l.kuhn_cube(1, 0, 0);
  const json r = check_mesh(l.m);
  CHECK(r["valid"] == false);
  CHECK(r["nonconforming_detail"]["quad_vs_triangles"] == 1);
  CHECK(r["boundary"]["closed"] == true);
  REQUIRE(r["boundary"]["components"].size() == 1);
  CHECK(r["boundary"]["components"][0]["genus"] == 0);
}

TEST_CASE("check: stored boundary faces: tags, match, and an opened boundary", "[check]") {
  Lattice l;
  for (int i = 0; i < 2; ++i) l.kuhn_cube(i, 0, 0);
  store_boundary(l.m, 1);
  json r = check_mesh(l.m);
  CHECK(r["valid"] == true);
  CHECK(r["boundary"]["stored_faces_match"] == true);
  CHECK(r["boundary"]["components"][0]["tag"] == 1);
  // Mixed tags: the most common is reported, all are listed.
  Mesh mixed = l.m;
  mixed.tri_tag[0] = 4;
  r = check_mesh(mixed);
  CHECK(r["boundary"]["components"][0]["tag"] == 1);
  CHECK(r["boundary"]["components"][0]["tags"] == json::array({1, 4}));
  // Remove a corner tet: the computed boundary no longer matches the stored one.
  Mesh cut = l.m;
  cut.tets.erase(cut.tets.begin(), cut.tets.begin() + 4);
  cut.tet_region.erase(cut.tet_region.begin());
  r = check_mesh(cut);
  CHECK(r["valid"] == false);
  CHECK(r["boundary"]["stored_faces_match"] == false);
  // Flipped stored face.
  Mesh flip = l.m;
  std::swap(flip.tris[1], flip.tris[2]);
  r = check_mesh(flip);
  CHECK(r["valid"] == false);
  CHECK(r["boundary"]["stored_faces_flipped"] == 1);
}

TEST_CASE("check: surface-only meshes: closed cube, and an open one", "[check]") {
  Lattice l;
  l.kuhn_cube(0, 0, 0);
  store_boundary(l.m, 1);
  Mesh s;
  s.x = l.m.x;
  s.y = l.m.y;
  s.z = l.m.z;
  s.tris = l.m.tris;
  s.tri_tag = l.m.tri_tag;
  json r = check_mesh(s);
  INFO(r.dump(1));
  CHECK(r["valid"] == true);
  CHECK(r["volume"].get<double>() == Approx(1.0));
  CHECK(r["boundary"]["components"][0]["genus"] == 0);
  CHECK(r["boundary"]["components"][0]["tag"] == 1);
  s.tris.resize(s.tris.size() - 3);
  s.tri_tag.pop_back();
  r = check_mesh(s);
  CHECK(r["valid"] == false);
  CHECK(r["boundary"]["closed"] == false);
  CHECK(r["boundary"]["open_edges"] == 3);
  CHECK(r["boundary"]["components"][0]["genus"].is_null());
}

TEST_CASE("check: two blocks touching at one vertex are not vertex-manifold", "[check]") {
  Lattice l;
  l.kuhn_cube(0, 0, 0);
  l.kuhn_cube(1, 1, 1);
  const json r = check_mesh(l.m);
  INFO(r.dump(1));
  CHECK(r["valid"] == false);
  CHECK(r["boundary"]["manifold"] == false);
  CHECK(r["boundary"]["nonmanifold_vertices"] == 1);
  CHECK(r["boundary"]["nonmanifold_edges"] == 0);
  // Along an edge: non-manifold edge.
  Lattice e;
  e.kuhn_cube(0, 0, 0);
  e.kuhn_cube(1, 1, 0);
  const json re = check_mesh(e.m);
  CHECK(re["boundary"]["manifold"] == false);
  CHECK(re["boundary"]["nonmanifold_edges"] == 1);
}

TEST_CASE("check: duplicate element and unused vertex are found", "[check]") {
  Lattice l;
  l.kuhn_cube(0, 0, 0);
  Mesh d = l.m;
  d.tets.insert(d.tets.end(), {d.tets[4], d.tets[6], d.tets[7], d.tets[5]});  // same set, rotated
  json r = check_mesh(d);
  CHECK(r["valid"] == false);
  CHECK(r["duplicate_elements"] == 1);
  Mesh u = l.m;
  u.add_vertex(5, 5, 5);
  r = check_mesh(u);
  CHECK(r["valid"] == false);
  CHECK(r["unused_vertices"] == 1);
  CHECK(r["examples"]["unused_vertices"][0] == 8);
}

TEST_CASE("check: an element referencing a missing vertex is an input error", "[check]") {
  Lattice l;
  l.kuhn_cube(0, 0, 0);
  l.m.tets[3] = 99;
  CHECK_THROWS_AS(check_mesh(l.m), Error);
}

TEST_CASE("check: iso distance maps physical coordinates back to index space", "[check]") {
  Lattice l;
  l.kuhn_cube(0, 0, 0);
  store_boundary(l.m, 1);
  Volume v = make_volume(4, 4, 4);
  v.spacing = {0.5, 0.5, 0.5};  // index = 2 · physical
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) v.at(i, j, k) = float(i);  // F = index x
  CheckOptions o;
  o.volume = &v;
  o.iso1 = 1.0;
  json r = check_mesh(l.m, o);
  REQUIRE(r.contains("iso_distance_vox"));
  // Boundary vertices are at physical x ∈ {0, 1}, i.e. index x ∈ {0, 2}: distance 1 voxel.
  CHECK(r["iso_distance_vox"]["max"].get<double>() == Approx(1.0));
  CHECK(r["iso_distance_vox"]["mean"].get<double>() == Approx(1.0));
  CHECK(r["iso_distance_vox"]["count"] == 8);
  // Tag 4 faces are left out.
  for (auto& t : l.m.tri_tag) t = 4;
  r = check_mesh(l.m, o);
  CHECK(r["iso_distance_vox"]["count"] == 0);
}

TEST_CASE("check: iso distance walks to the isosurface where the first-order estimate overshoots", "[check]") {
  Lattice l;
  l.kuhn_cube(0, 0, 0);
  store_boundary(l.m, 1);
  Volume v = make_volume(4, 4, 4);
  const float ramp[4] = {0.0f, 0.1f, 1.0f, 2.0f};  // a plateau, then a steep rise through 0.5
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) v.at(i, j, k) = ramp[i];
  CheckOptions o;
  o.volume = &v;
  o.iso1 = 0.5;
  json r = check_mesh(l.m, o);
  const json& d = r["iso_distance_vox"];
  REQUIRE(d["count"] == 8);
  // F = 0.5 at x = 1 + 0.4/0.9. The vertices at x = 0 sit on the plateau, where |∇F| = 0.1 makes the
  // first-order estimate 0.5/0.1 = 5 voxels; the true distance is 1.444.
  CHECK(d["first_order_max"].get<double>() == Approx(5.0));
  CHECK(d["max"].get<double>() == Approx(1.0 + 0.4 / 0.9).epsilon(1e-9));
  CHECK(d["mean"].get<double>() == Approx(0.5 * (1.0 + 0.4 / 0.9) + 0.5 * (0.4 / 0.9)).epsilon(1e-9));
  CHECK(d["unbracketed"] == 0);
  // An isovalue the field never reaches: nothing to walk to, so the first-order estimate stays.
  o.iso1 = 10.0;
  r = check_mesh(l.m, o);
  CHECK(r["iso_distance_vox"]["unbracketed"] == 8);
  CHECK(r["iso_distance_vox"]["max"].get<double>() == Approx(r["iso_distance_vox"]["first_order_max"].get<double>()));
}

TEST_CASE("check: check output does not depend on the thread count", "[check]") {
  Lattice l;
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i) l.kuhn_cube(i, j, k);
  for (size_t v = 0; v < l.m.num_vertices(); ++v) l.m.x[v] += 0.01 * std::sin(double(v));
  setenv("IVMESH_THREADS", "1", 1);
  const std::string a = check_mesh(l.m).dump();
  setenv("IVMESH_THREADS", "3", 1);
  const std::string b = check_mesh(l.m).dump();
  unsetenv("IVMESH_THREADS");
  CHECK(a == b);
}
