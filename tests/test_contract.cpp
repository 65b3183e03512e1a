// Edge contraction (quality/contract.hpp): the link condition refuses the collapses that would
// flatten a tet or duplicate one; on a raw torus mesh a round contracts edges and leaves a valid
// mesh of the same genus with no inverted tet, fewer vertices and a better worst tet.
#include <catch2/catch.hpp>
#include <algorithm>

#include "check/checker.hpp"
#include "extract/mesher.hpp"
#include "mesh_validity.hpp"
#include "quality/contract.hpp"
#include "synth/analytic.hpp"

using namespace ivmesh;
using namespace ivmesh::improve_detail;

TEST_CASE("contract: the link condition refuses a lone tet's edge and a duplicate tet", "[contract]") {
  const Volume vol = make_volume(9, 9, 9);
  Mesh lone;
  lone.add_vertex(1, 1, 1), lone.add_vertex(1.2, 1, 1), lone.add_vertex(1, 3, 1), lone.add_vertex(1, 1, 3);
  lone.tets = {0, 1, 2, 3};
  lone.tris = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  lone.tri_tag.assign(4, 1);
  CHECK(!link_condition(Context(lone, vol, 0, 0), 0, 1));  // it would flatten to a triangle
  // Three tets around (a, b) = (3, 4): contracting the ring edge p0 p1 makes (a, b, p1, p2) twice.
  Mesh ring;
  ring.add_vertex(5, 4, 4), ring.add_vertex(3.5, 4.9, 4), ring.add_vertex(3.5, 3.1, 4);
  ring.add_vertex(4.1, 4, 2), ring.add_vertex(4, 4.1, 6);
  ring.tets = {3, 4, 0, 1, 3, 4, 1, 2, 3, 4, 2, 0};
  ring.tris = {0, 1, 4, 1, 2, 4, 2, 0, 4, 1, 0, 3, 2, 1, 3, 0, 2, 3};
  ring.tri_tag.assign(6, 1);
  const Context c(ring, vol, 0, 0);
  CHECK(!link_condition(c, 0, 1));
  CHECK(!link_condition(c, 3, 4));  // the inner edge: a and b would merge across the ring
}

TEST_CASE("contract: a round on the raw torus keeps it valid, genus 1, and lifts its worst tet", "[contract]") {
  const AnalyticCase t = make_torus(33, 0.25 * 32, 0.1 * 32);
  MeshParams p;
  p.region.iso1 = t.iso;
  p.improve = false;
  Mesh m = mesh_volume(t.volume, p).mesh;
  const size_t vertices = m.num_vertices();
  Context c(m, t.volume, t.iso, t.iso);
  std::vector<double> q(m.num_tets());
  for (size_t i = 0; i < q.size(); ++i) q[i] = tet_objective(c.frame, m, i);
  const double worst = *std::min_element(q.begin(), q.end());
  std::vector<size_t> bad;
  for (size_t i = 0; i < q.size(); ++i)
    if (q[i] < 0.3) bad.push_back(i);
  std::sort(bad.begin(), bad.end(), [&](size_t a, size_t b) { return q[a] < q[b] || (q[a] == q[b] && a < b); });
  const ContractCounts n = contract_round(c, q, bad, size_t(1) << 40);
  drop_unused_vertices(m);
  CHECK(n.contracted > 0);
  CHECK(m.num_vertices() == vertices - n.contracted);
  CheckOptions o;
  o.volume = &t.volume;
  o.iso1 = t.iso;
  const nlohmann::json r = check_mesh(m, o);
  check_valid_mesh(r);
  CHECK(genus_list(r) == std::vector<int>{1});
  double after = 1;
  for (size_t i = 0; i < m.num_tets(); ++i) after = std::min(after, tet_objective(c.frame, m, i));
  CHECK(after >= worst);
  CHECK(r["iso_distance_vox"]["max"].get<double>() <= 0.25);
}
