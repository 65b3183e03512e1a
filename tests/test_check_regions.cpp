// The checker on multi-region (labels mode) meshes, src/check/regions.cpp: per-region boundaries,
// volumes and genus, the interfaces from tet adjacency, stored label-pair triangles against them,
// cracks between regions, and surface-only label meshes.
#include <catch2/catch.hpp>
#include <set>

#include "check/checker.hpp"
#include "label_mesh.hpp"

using namespace ivmesh;
using nlohmann::json;

namespace {

bool has_problem(const json& r, const std::string& p) {
  for (const auto& q : r["problems"])
    if (q == p) return true;
  return false;
}

const json& region(const json& r, int label) {
  for (const auto& g : r["regions"])
    if (g["label"] == label) return g;
  FAIL("no region " << label);
  return r;
}

}  // namespace

TEST_CASE("check regions: 2x2x2 voxels with eight labels", "[check][regions]") {
  const Mesh m = label_mesh::eight_voxels();
  const json r = check_mesh(m);
  INFO(format_check_report(r));
  CHECK(r["valid"] == true);
  CHECK(r["boundary"]["stored_faces"] == 48);  // only the (0, B) triangles are the union's boundary
  CHECK(r["boundary"]["stored_faces_match"] == true);
  REQUIRE(r["regions"].size() == 8);
  for (int l = 1; l <= 8; ++l) {
    const json& g = r["regions"][size_t(l - 1)];
    CHECK(g["label"] == l);
    CHECK(g["tets"] == 6);
    CHECK(g["volume"].get<double>() == Approx(1.0).epsilon(1e-12));
    CHECK(g["boundary"]["closed"] == true);
    CHECK(g["boundary"]["manifold"] == true);
    CHECK(g["boundary"]["faces"] == 12);
    REQUIRE(g["boundary"]["components"].size() == 1);
    CHECK(g["boundary"]["components"][0]["genus"] == 0);
  }
  // 12 voxel faces inside (2 triangles each), 3 outside faces per voxel.
  REQUIRE(r["interfaces"].size() == 20);
  const std::set<std::pair<int, int>> inner = {{1, 2}, {3, 4}, {5, 6}, {7, 8}, {1, 3}, {2, 4},
                                               {5, 7}, {6, 8}, {1, 5}, {2, 6}, {3, 7}, {4, 8}};
  std::pair<int, int> prev{-1, -1};
  for (const auto& f : r["interfaces"]) {
    const std::pair<int, int> p{f["labels"][0].get<int>(), f["labels"][1].get<int>()};
    CHECK(prev < p);  // sorted, each once
    prev = p;
    if (p.first == 0) {
      CHECK(f["faces"] == 6);
      CHECK(f["area"].get<double>() == Approx(3.0));
    } else {
      CHECK(inner.count(p) == 1);
      CHECK(f["faces"] == 2);
      CHECK(f["area"].get<double>() == Approx(1.0));
    }
  }
  CHECK(r["interface_check"]["cracked_faces"] == 0);
  CHECK(r["interface_check"]["stored_faces"] == 72);
  CHECK(r["interface_check"]["stored_faces_match"] == true);
  const std::string text = format_check_report(r);
  CHECK(text.find("regions: 8, interfaces: 20") != std::string::npos);
  CHECK(text.find("label 8: 6 tets, volume 1, 12 faces, closed, genus 0") != std::string::npos);
  CHECK(text.find("interface 1|2: 2 faces, area 1") != std::string::npos);
}

TEST_CASE("check regions: a ring of one label around another has genus 1", "[check][regions]") {
  const Mesh m = label_mesh::block(3, 3, 1, [](int i, int j, int) { return i == 1 && j == 1 ? 2 : 1; });
  const json r = check_mesh(m);
  INFO(format_check_report(r));
  CHECK(r["valid"] == true);
  const json& ring = region(r, 1);
  CHECK(ring["tets"] == 48);
  CHECK(ring["volume"].get<double>() == Approx(8.0));
  CHECK(ring["boundary"]["closed"] == true);
  CHECK(ring["boundary"]["faces"] == 64);
  REQUIRE(ring["boundary"]["components"].size() == 1);
  CHECK(ring["boundary"]["components"][0]["genus"] == 1);
  CHECK(region(r, 2)["boundary"]["components"][0]["genus"] == 0);
  // The union is a slab: genus 0.
  CHECK(r["boundary"]["components"][0]["genus"] == 0);
  REQUIRE(r["interfaces"].size() == 3);
  CHECK(r["interfaces"][0] == json({{"labels", {0, 1}}, {"faces", 56}, {"area", 28.0}}));
  CHECK(r["interfaces"][1] == json({{"labels", {0, 2}}, {"faces", 4}, {"area", 2.0}}));
  CHECK(r["interfaces"][2] == json({{"labels", {1, 2}}, {"faces", 8}, {"area", 4.0}}));
}

TEST_CASE("check regions: a crack between two regions makes the mesh invalid", "[check][regions]") {
  // Two voxels, labels 1 and 2, meshed apart: two closed cubes touching along a face. Every other
  // criterion holds; only the crack test sees it.
  const Mesh two = label_mesh::block(2, 1, 1, [](int i, int, int) { return i + 1; });
  REQUIRE(check_mesh(two)["valid"] == true);
  json r = check_mesh(label_mesh::crack(two, 1, 2));
  INFO(format_check_report(r));
  CHECK(r["problems"] == json::array({"interface_cracks"}));
  CHECK(r["interface_check"]["cracked_faces"] == 4);  // both sides of the split square
  CHECK(r["examples"]["interface_cracks"].size() == 4);
  CHECK(r["interface_check"]["stored_faces_match"].is_null());
  CHECK(format_check_report(r).find("4 CRACKED faces") != std::string::npos);
  // Cracked inside the eight-voxel cube: invalid, and named.
  r = check_mesh(label_mesh::crack(label_mesh::eight_voxels(false), 1, 2));
  CHECK(r["valid"] == false);
  CHECK(has_problem(r, "interface_cracks"));
}

TEST_CASE("check regions: stored interface triangles must match the computed ones", "[check][regions]") {
  const Mesh m = label_mesh::eight_voxels();
  size_t inner = 0;  // first triangle between two labels
  while (m.tri_labels[2 * inner] == 0) ++inner;
  SECTION("flipped") {
    Mesh f = m;
    std::swap(f.tris[3 * inner + 1], f.tris[3 * inner + 2]);
    const json r = check_mesh(f);
    CHECK(r["problems"] == json::array({"interface_faces_flipped"}));
    CHECK(r["interface_check"]["stored_faces_flipped"] == 1);
  }
  SECTION("wrong pair") {
    Mesh f = m;
    f.tri_labels[2 * inner + 1] += 1;
    const json r = check_mesh(f);
    CHECK(r["problems"] == json::array({"interface_faces_mismatch"}));
    CHECK(r["interface_check"]["stored_faces_mislabelled"] == 1);
  }
  SECTION("missing") {
    Mesh f = m;
    f.tris.erase(f.tris.begin() + long(3 * inner), f.tris.begin() + long(3 * inner + 3));
    f.tri_labels.erase(f.tri_labels.begin() + long(2 * inner), f.tri_labels.begin() + long(2 * inner + 2));
    f.tri_tag.erase(f.tri_tag.begin() + long(inner));
    const json r = check_mesh(f);
    CHECK(r["problems"] == json::array({"interface_faces_mismatch"}));
    CHECK(r["interface_check"]["computed_faces_unstored"] == 1);
  }
}

TEST_CASE("check regions: one region without label pairs reports no regions", "[check][regions]") {
  Mesh m = label_mesh::block(2, 1, 1, [](int, int, int) { return 1; }, false);
  const json r = check_mesh(m);
  CHECK(r["valid"] == true);
  CHECK(!r.contains("regions"));
  CHECK(!r.contains("interfaces"));
  // Two region values (ivmesh's interval meshes or another tool's) are enough for the report.
  m.tet_region[0] = m.tet_region[1] = 7;
  CHECK(check_mesh(m).contains("regions"));
}

TEST_CASE("check regions: the interfaces alone, as a surface mesh", "[check][regions]") {
  const Mesh full = label_mesh::eight_voxels();
  Mesh s;
  s.x = full.x;
  s.y = full.y;
  s.z = full.z;
  s.tris = full.tris;
  s.tri_tag = full.tri_tag;
  s.tri_labels = full.tri_labels;
  json r = check_mesh(s);
  INFO(format_check_report(r));
  CHECK(r["valid"] == true);
  CHECK(r["boundary"]["manifold"] == false);  // three labels meet at inner edges: expected
  REQUIRE(r["regions"].size() == 8);
  for (const auto& g : r["regions"]) {
    CHECK(g["boundary"]["closed"] == true);
    CHECK(g["boundary"]["oriented"] == true);
    CHECK(g["volume"].get<double>() == Approx(1.0));
  }
  CHECK(r["interfaces"].size() == 20);
  // A triangle turned over breaks the orientation of the two regions it bounds.
  std::swap(s.tris[1], s.tris[2]);
  r = check_mesh(s);
  CHECK(r["valid"] == false);
  CHECK(has_problem(r, "region_boundary_misoriented"));
}
