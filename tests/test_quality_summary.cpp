// quality_summary (quality/summary.hpp): the report's measured quality, in physical space.
#include <catch2/catch.hpp>

#include "quality/metrics.hpp"
#include "quality/summary.hpp"

using namespace ivmesh;

namespace {

// A right-corner tet and a flat sliver (its apex 0.01 above the base's plane), index space.
Mesh two_tets() {
  Mesh m;
  for (const Vec3 p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(5, 5, 0), Vec3(6, 5, 0),
                       Vec3(5, 6, 0), Vec3(5.5, 5.5, 0.01)})
    m.add_vertex(p.x, p.y, p.z);
  m.tets = {0, 1, 2, 3, 4, 5, 6, 7};
  return m;
}

}  // namespace

TEST_CASE("quality summary: figures, tets below 5/10/15 degrees, worst first with its centroid", "[quality]") {
  const Volume vol = make_volume(2, 2, 2);
  const nlohmann::json q = quality_summary(two_tets(), vol);
  const TetQuality right = tet_quality({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  const TetQuality sliver = tet_quality({5, 5, 0}, {6, 5, 0}, {5, 6, 0}, {5.5, 5.5, 0.01});
  CHECK(q["dihedral_deg"]["min"].get<double>() == Approx(sliver.min_dihedral));
  CHECK(q["dihedral_deg"]["max"].get<double>() == Approx(sliver.max_dihedral));
  CHECK(q["joe_liu"]["max"].get<double>() == Approx(right.joe_liu));
  CHECK(q["tets_below_deg"]["5"] == 1);
  CHECK(q["tets_below_deg"]["15"] == 1);
  REQUIRE(q["worst"].size() == 2);
  CHECK(q["worst"][0]["element"] == 1);
  CHECK(q["worst"][0]["centroid"][0].get<double>() == Approx(5.375));
  CHECK(q["worst"][0]["centroid"][2].get<double>() == Approx(0.0025));
  CHECK(q["worst"][1]["element"] == 0);
  CHECK(q["scaled_jacobian"]["count"] == 0);
}

TEST_CASE("quality summary: measured through the volume's transform (spacing, origin, mirror)", "[quality]") {
  Volume vol = make_volume(2, 2, 2);
  vol.spacing = {1, 1, 100};  // the sliver becomes a fat tet, the right tet a needle
  vol.origin = {10, 0, 0};
  vol.direction[0][0] = -1;  // mirrored: orientation must stay positive
  const nlohmann::json q = quality_summary(two_tets(), vol);
  const TetQuality needle = tet_quality({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 100});
  const TetQuality fat = tet_quality({5, 5, 0}, {6, 5, 0}, {5, 6, 0}, {5.5, 5.5, 1});
  CHECK(q["joe_liu"]["min"].get<double>() == Approx(std::min(needle.joe_liu, fat.joe_liu)));
  CHECK(q["joe_liu"]["min"].get<double>() > 0);
  CHECK(q["edge_ratio"]["max"].get<double>() == Approx(needle.edge_ratio));
  CHECK(q["worst"][0]["element"] == 0);
  CHECK(q["worst"][0]["centroid"][0].get<double>() == Approx(10 - 0.25));
  CHECK(q["worst"][0]["centroid"][2].get<double>() == Approx(25));
}
