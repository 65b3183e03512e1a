// Flips (quality/flips.hpp) on the smallest cavity: five points, the triangle p0 p1 p2 pierced by
// the edge (a, b). Three tets around (a, b) or two across the triangle fill the same bipyramid with
// the same six boundary faces; each flip must find the other when it is better, with positive tets,
// and keep nothing when it is worse. The rounds on whole meshes: flips are kept, and the
// mesh stays valid with the same vertices and boundary faces (tests/test_improve.cpp).
#include <catch2/catch.hpp>
#include <algorithm>
#include <set>

#include "quality/flips.hpp"
#include "core/volume.hpp"

using namespace ivmesh;
using namespace ivmesh::improve_detail;

namespace {

// Vertices p0 p1 p2 (a triangle at z = 4 around (4, 4)), a below at 4 − h, b above at 4 + h.
Mesh bipyramid(double h, bool three) {
  Mesh m;
  m.add_vertex(5, 4, 4), m.add_vertex(3.5, 4.9, 4), m.add_vertex(3.5, 3.1, 4);
  m.add_vertex(4.1, 4, 4 - h), m.add_vertex(4, 4.1, 4 + h);
  const uint32_t a = 3, b = 4;
  if (three)
    m.tets = {a, b, 0, 1, a, b, 1, 2, a, b, 2, 0};
  else
    m.tets = {0, 1, 2, b, 1, 0, 2, a};
  m.tet_region.assign(m.num_tets(), 1);
  m.tris = {0, 1, b, 1, 2, b, 2, 0, b, 1, 0, a, 2, 1, a, 0, 2, a};
  m.tri_tag.assign(6, 1);
  return m;
}

double worst(const Context& c) {
  double w = 1e300;
  for (size_t t = 0; t < c.m.num_tets(); ++t) w = std::min(w, tet_objective(c.frame, c.m, t));
  return w;
}

std::set<std::set<uint32_t>> as_sets(const std::vector<std::array<uint32_t, 4>>& tets) {
  std::set<std::set<uint32_t>> s;
  for (const auto& t : tets) s.insert({t.begin(), t.end()});
  return s;
}

}  // namespace

TEST_CASE("flips: 3-2 and 2-3 on a bipyramid find the better side, positively oriented", "[flips]") {
  const Volume vol = make_volume(9, 9, 9);
  for (const double h : {0.3, 2.5}) {
    Mesh three = bipyramid(h, true), two = bipyramid(h, false);
    Context c3(three, vol, 0, 0), c2(two, vol, 0, 0);
    c3.ratio2_cap = c2.ratio2_cap = 1e9;  // the edge-ratio guard apart (below)
    const double w3 = worst(c3), w2 = worst(c2);
    INFO("h " << h << ": worst of three " << w3 << ", of two " << w2);
    REQUIRE(w3 > 0);
    REQUIRE(w2 > 0);
    const Flip to_two = remove_edge(c3, 3, 4);
    const Flip to_three = flip23(c2, 0, 3);  // tet 0's face opposite b: the triangle
    CHECK(to_two.made.empty() == (w2 <= w3));
    CHECK(to_three.made.empty() == (w3 <= w2));
    const Flip& f = w2 > w3 ? to_two : to_three;
    const Mesh& other = w2 > w3 ? two : three;
    REQUIRE(!f.made.empty());
    CHECK(f.worst == Approx(std::max(w2, w3)));
    std::vector<std::array<uint32_t, 4>> want;
    for (size_t t = 0; t < other.num_tets(); ++t)
      want.push_back({other.tets[4 * t], other.tets[4 * t + 1], other.tets[4 * t + 2], other.tets[4 * t + 3]});
    CHECK(as_sets(f.made) == as_sets(want));
    for (const auto& t : f.made)
      CHECK(tet_objective(c3.frame, vpos(three, t[0]), vpos(three, t[1]), vpos(three, t[2]), vpos(three, t[3])) > 0);
  }
}

TEST_CASE("flips: no edge ratio rises above the cavity's worst or the mesh's", "[flips]") {
  // At h = 0.3 the three tets are better, but their edge (a, b) is short: ratio 2.92 against 1.7.
  const Volume vol = make_volume(9, 9, 9);
  Mesh two = bipyramid(0.3, false);
  Context c(two, vol, 0, 0);
  CHECK(flip23(c, 0, 3).made.empty());
  c.ratio2_cap = 3.0 * 3.0;
  CHECK(!flip23(c, 0, 3).made.empty());
}

TEST_CASE("flips: no boundary edge or face is flipped, no existing edge made twice", "[flips]") {
  const Volume vol = make_volume(9, 9, 9);
  Mesh three = bipyramid(2.5, true);
  Context c(three, vol, 0, 0);
  CHECK(remove_edge(c, 3, 0).made.empty());  // (a, p0): its tets do not close around it
  // Tet 0 is (a, b, p0, p1): its faces opposite a and b are boundary faces; a 2-3 flip of the
  // other two would make the edge p0 p2 or p1 p2, which exists.
  for (int k = 0; k < 4; ++k) CHECK(flip23(c, 0, k).made.empty());
}
