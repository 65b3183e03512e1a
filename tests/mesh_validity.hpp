// The volume-mesh validity criteria of the mesher issue, checked on a check_mesh report: one CHECK
// each, so every failing criterion is reported (callers add their own INFO context).
#pragma once
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <algorithm>
#include <cstring>
#include <numeric>
#include <set>
#include <vector>

#include "core/mesh.hpp"

inline void check_valid_mesh(const nlohmann::json& r) {
  CHECK(r["counts"]["tets"].get<int>() + r["counts"]["hexes"].get<int>() > 0);
  CHECK(r["inverted"] == 0);
  CHECK(r["zero_volume"] == 0);
  CHECK(r["nonconforming_faces"] == 0);
  CHECK(r["hanging_nodes"] == 0);
  CHECK(r["duplicate_elements"] == 0);
  CHECK(r["unused_vertices"] == 0);
  CHECK(r["boundary"]["closed"] == true);
  CHECK(r["boundary"]["manifold"] == true);
  CHECK(r["valid"] == true);
}

// Connected pieces of the meshed region: union-find over the vertices of each volume element.
inline int mesh_pieces(const ivmesh::Mesh& m) {
  std::vector<uint32_t> parent(m.num_vertices());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  auto unite_elems = [&](const std::vector<uint32_t>& conn, int k) {
    for (size_t e = 0; e + k <= conn.size(); e += k)
      for (int i = 1; i < k; ++i) {
        const uint32_t a = find(conn[e]), b = find(conn[e + i]);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
  };
  unite_elems(m.tets, 4);
  unite_elems(m.hexes, 8);
  std::vector<char> used(m.num_vertices(), 0);
  for (uint32_t v : m.tets) used[v] = 1;
  for (uint32_t v : m.hexes) used[v] = 1;
  std::set<uint32_t> roots;
  for (uint32_t v = 0; v < m.num_vertices(); ++v)
    if (used[v]) roots.insert(find(v));
  return int(roots.size());
}

// The genus of each boundary component of a check report, sorted (−99 where not a number).
inline std::vector<int> genus_list(const nlohmann::json& r) {
  std::vector<int> g;
  for (const auto& c : r["boundary"]["components"]) g.push_back(c["genus"].is_number() ? c["genus"].get<int>() : -99);
  std::sort(g.begin(), g.end());
  return g;
}

// The sum of the boundary components' Euler characteristics.
inline long long euler_total(const nlohmann::json& r) {
  long long e = 0;
  for (const auto& c : r["boundary"]["components"]) e += c["euler"].get<long long>();
  return e;
}

// Two meshes equal bit for bit: coordinates, connectivity, regions and tags (not the label pairs).
inline void require_same_mesh(const ivmesh::Mesh& a, const ivmesh::Mesh& b) {
  REQUIRE(a.num_vertices() == b.num_vertices());
  REQUIRE(a.x.size() == b.x.size());
  REQUIRE(std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(double)) == 0);
  REQUIRE(std::memcmp(a.y.data(), b.y.data(), a.y.size() * sizeof(double)) == 0);
  REQUIRE(std::memcmp(a.z.data(), b.z.data(), a.z.size() * sizeof(double)) == 0);
  REQUIRE(a.tets == b.tets);
  REQUIRE(a.hexes == b.hexes);
  REQUIRE(a.tris == b.tris);
  REQUIRE(a.quads == b.quads);
  REQUIRE(a.tet_region == b.tet_region);
  REQUIRE(a.hex_region == b.hex_region);
  REQUIRE(a.tri_tag == b.tri_tag);
  REQUIRE(a.quad_tag == b.quad_tag);
}
