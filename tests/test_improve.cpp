// The tet improvement stage (quality/improve.hpp) through mesh_volume: raw (improve off) against
// improved on the phantom and analytic volumes. The improved mesh passes the checker with the raw
// mesh's boundary components and genus, its worst dihedral angle and Joe-Liu are better by a real
// margin, its boundary stays on the isosurface, cap vertices stay on their plane, and the output
// is the same for 1 and 2 threads.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cstdlib>
#include <optional>
#include <string>

#include "check/checker.hpp"
#include "extract/mesher.hpp"
#include "mesh_validity.hpp"
#include "synth/analytic.hpp"

using namespace ivmesh;
using nlohmann::json;

namespace {

struct RawAndImproved {
  MeshResult raw, improved;
  json raw_check, improved_check;
};

// On the uniform mesh (tol 0), which these margins were set against; the adaptive default's
// coarse cells leave the smoothing less room (torus 65: 2.6° → 4.8°).
RawAndImproved run(const AnalyticCase& c) {
  MeshParams p;
  p.selection.tol = 0;
  p.region.mode = c.interval ? MeshMode::interval : MeshMode::interior;
  p.region.iso1 = c.iso;
  p.region.iso2 = c.iso2;
  RawAndImproved r;
  p.improve = false;
  r.raw = mesh_volume(c.volume, p);
  p.improve = true;
  r.improved = mesh_volume(c.volume, p);
  CheckOptions o;
  o.volume = &c.volume;
  o.iso1 = c.iso;
  if (c.interval) o.iso2 = c.iso2;
  r.raw_check = check_mesh(r.raw.mesh, o);
  r.improved_check = check_mesh(r.improved.mesh, o);
  return r;
}

double q(const json& check, const char* metric, const char* stat) { return check["quality"][metric][stat].get<double>(); }

// The criteria every improved mesh meets; `margin_deg`: how much the worst dihedral must gain.
void check_improved(const RawAndImproved& r, double margin_deg, double iso_bound) {
  const json& a = r.raw_check;
  const json& b = r.improved_check;
  INFO("raw dihedral " << q(a, "dihedral_deg", "min") << ".." << q(a, "dihedral_deg", "max") << ", Joe-Liu "
                       << q(a, "joe_liu", "min") << "; improved " << q(b, "dihedral_deg", "min") << ".."
                       << q(b, "dihedral_deg", "max") << ", Joe-Liu " << q(b, "joe_liu", "min") << "; iso distance "
                       << b["iso_distance_vox"]["max"]);
  check_valid_mesh(b);
  CHECK(b["inverted"] == 0);
  CHECK(genus_list(b) == genus_list(a));
  CHECK(b["boundary"]["components"].size() == a["boundary"]["components"].size());
  // Vertices move, flips change tets and contraction removes vertices (and boundary faces).
  CHECK(b["counts"]["vertices"] <= a["counts"]["vertices"]);
  CHECK(b["counts"]["triangles"] <= a["counts"]["triangles"]);
  CHECK(b["counts"]["vertices"].get<double>() >= 0.97 * a["counts"]["vertices"].get<double>());  // grading kept
  CHECK(q(b, "dihedral_deg", "min") >= q(a, "dihedral_deg", "min") + margin_deg);
  CHECK(q(b, "dihedral_deg", "max") < q(a, "dihedral_deg", "max"));
  CHECK(q(b, "joe_liu", "min") > q(a, "joe_liu", "min"));
  CHECK(b["iso_distance_vox"]["max"].get<double>() <= iso_bound);
  // The report measures both meshes: before is the raw mesh's, after the improved one's.
  CHECK(r.improved.quality_before["dihedral_deg"]["min"].get<double>() == Approx(q(a, "dihedral_deg", "min")));
  CHECK(r.improved.quality_after["dihedral_deg"]["min"].get<double>() == Approx(q(b, "dihedral_deg", "min")));
  CHECK(r.improved.timings_ms.count("improve") == 1);
  CHECK(r.raw.timings_ms.count("improve") == 0);
}

}  // namespace

TEST_CASE("improve: phantom 65^3: valid, same topology, worst dihedral up by 3 degrees, none below 5", "[improve]") {
  // Its worst tets touch the sharp edges' vertices, which stay (4.4° -> 7.7° at 65³, 3.3° -> 10.2° at 129³).
  const RawAndImproved r = run(make_phantom_case(65));
  check_improved(r, 3.0, 0.5);
  CHECK(r.improved.quality_after["tets_below_deg"]["5"] == 0);
  CHECK(r.raw.quality_after["tets_below_deg"]["5"].get<int>() > 0);
}

TEST_CASE("improve: torus 65^3: valid, genus 1, worst dihedral up by 5 degrees, boundary within 0.25 voxel",
          "[improve]") {
  check_improved(run(make_torus(65, 0.25 * 64, 0.1 * 64)), 5.0, 0.25);
}

TEST_CASE("improve: genus-3 plate 49^3 and nested spheres (interval, tags 1 and 2 each on its isovalue)",
          "[improve]") {
  check_improved(run(make_genus3(49)), 2.0, 0.5);
  const RawAndImproved shell = run(make_shell(49, 0.15 * 48, 0.35 * 48));
  check_improved(shell, 2.0, 0.25);
  for (const int32_t tag : {1, 2}) {  // both surfaces keep their faces (contraction stays on one)
    const auto n = [&](const Mesh& m) { return std::count(m.tri_tag.begin(), m.tri_tag.end(), tag); };
    CHECK(n(shell.improved.mesh) > 0.9 * double(n(shell.raw.mesh)));
  }
}

TEST_CASE("improve: cap vertices (tag 4) stay on the image extent's plane", "[improve]") {
  // A sphere cut by the top of the volume: its cap lies at z = n − ½.
  AnalyticCase c = make_sphere(cube_grid(33), 12);
  for (int64_t k = 0; k < 33; ++k)
    for (int64_t j = 0; j < 33; ++j)
      for (int64_t i = 0; i < 33; ++i) {
        const double dx = double(i) - 16, dy = double(j) - 16, dz = double(k) - 26;
        c.volume.at(i, j, k) = float(12 - std::sqrt(dx * dx + dy * dy + dz * dz));
      }
  const RawAndImproved r = run(c);
  check_valid_mesh(r.improved_check);
  const Mesh& m = r.improved.mesh;
  size_t cap = 0, off = 0;
  for (size_t f = 0; f < m.num_tris(); ++f)
    if (m.tri_tag[f] == tag_volume_edge)
      for (int k = 0; k < 3; ++k) ++cap, off += m.z[m.tris[3 * f + size_t(k)]] != 32.5;
  CHECK(cap > 0);
  CHECK(off == 0);
  CHECK(q(r.improved_check, "dihedral_deg", "min") > q(r.raw_check, "dihedral_deg", "min"));
}

TEST_CASE("improve: --improve-effort high brings the adaptive torus 65^3 above 15 degrees", "[improve]") {
  // Measured 5.1 deg at normal effort, 16.5 at high (the raw mesh: 3.0).
  const AnalyticCase c = make_torus(65, 0.25 * 64, 0.1 * 64);
  MeshParams p;
  p.region.iso1 = c.iso;
  const MeshResult normal = mesh_volume(c.volume, p);
  p.improve_effort = ImproveEffort::high;
  const MeshResult high = mesh_volume(c.volume, p);
  CheckOptions o;
  o.volume = &c.volume;
  o.iso1 = c.iso;
  const json check = check_mesh(high.mesh, o);
  check_valid_mesh(check);
  CHECK(genus_list(check) == std::vector<int>{1});
  CHECK(check["iso_distance_vox"]["max"].get<double>() <= 0.25);
  CHECK(q(check, "dihedral_deg", "min") >= 15.0);
  CHECK(q(check, "dihedral_deg", "max") <= 165.0);
  CHECK(q(check, "joe_liu", "min") >= 0.16);
  CHECK(q(check, "dihedral_deg", "min") > normal.quality_after["dihedral_deg"]["min"].get<double>() + 5);
}

TEST_CASE("improve: the same mesh for 1 and 2 threads", "[improve]") {
  const AnalyticCase c = make_torus(49, 0.25 * 48, 0.1 * 48);
  MeshParams p;
  p.region.iso1 = c.iso;
  // At tol 0.1 the mesh needs smoothing, flips and edge removal (1616 / 1 / 289 here); the default
  // mesh of this torus needs no topological change since the fine-vertex deviation selects it.
  p.selection.tol = 0.1;
  const char* was = std::getenv("IVMESH_THREADS");
  const std::optional<std::string> keep = was ? std::optional<std::string>(was) : std::nullopt;
  ::setenv("IVMESH_THREADS", "1", 1);
  const MeshResult one = mesh_volume(c.volume, p);
  ::setenv("IVMESH_THREADS", "2", 1);
  const MeshResult two = mesh_volume(c.volume, p);
  keep ? ::setenv("IVMESH_THREADS", keep->c_str(), 1) : ::unsetenv("IVMESH_THREADS");
  CHECK(one.counters.at("improve_smoothed") > 0);
  CHECK(one.counters.at("improve_flips23") + one.counters.at("improve_edge_removals") > 0);
  INFO("boundary flips " << one.counters.at("improve_boundary_flips"));
  CHECK(one.counters.at("improve_boundary_flips") > 0);
  CHECK(one.mesh.x == two.mesh.x);
  CHECK(one.mesh.y == two.mesh.y);
  CHECK(one.mesh.z == two.mesh.z);
  CHECK(one.mesh.tets == two.mesh.tets);
  CHECK(one.mesh.tris == two.mesh.tris);
}
