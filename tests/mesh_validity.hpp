// The volume-mesh validity criteria of the mesher issue, checked on a check_mesh report: one CHECK
// each, so every failing criterion is reported (callers add their own INFO context).
#pragma once
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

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
