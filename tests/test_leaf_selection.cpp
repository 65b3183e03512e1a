// Adaptive meshing (paper §6; octree/leaf_selection.hpp, LeafSet's coarse leaves): leaves chosen
// by the error tolerance and the size limits give valid meshes with the uniform mesh's topology,
// far fewer tets, and the boundary near the isosurface.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <vector>

#include "check/checker.hpp"
#include "core/error.hpp"
#include "core/mesh.hpp"
#include "core/region.hpp"
#include "extract/mesher.hpp"
#include "extract/regular_minimizers.hpp"
#include "octree/ref/morton.hpp"
#include "mesh_validity.hpp"
#include "synth/analytic.hpp"
#include "synth/phantom.hpp"

using namespace ivmesh;

namespace {

struct Run {
  MeshResult result;
  nlohmann::json check;
};

Run run(const Volume& v, double iso, double tol, MeshParams p = {}, std::optional<double> iso2 = {}) {
  p.region.iso1 = iso;
  if (iso2) p.region.mode = MeshMode::interval, p.region.iso2 = *iso2;
  p.selection.tol = tol;
  Run r{mesh_volume(v, p), {}};
  Mesh m = r.result.mesh;
  apply_physical_transform(m, v);
  CheckOptions o;
  o.volume = &v;
  o.iso1 = iso;
  if (iso2) o.iso2 = *iso2;
  r.check = check_mesh(m, o);
  return r;
}

size_t tets(const Run& r) { return r.result.mesh.num_tets(); }
double iso_max(const Run& r) { return r.check["iso_distance_vox"]["max"].get<double>(); }

// Longest tet edge, in index units, over the tets whose centroid satisfies `where`.
template <class F>
double longest_edge(const Mesh& m, F where) {
  double best = 0;
  for (size_t t = 0; t < m.num_tets(); ++t) {
    Vec3 p[4], c(0, 0, 0);
    for (int k = 0; k < 4; ++k) {
      const uint32_t v = m.tets[4 * t + size_t(k)];
      p[k] = Vec3(m.x[v], m.y[v], m.z[v]);
      c = c + 0.25 * p[k];
    }
    if (!where(c)) continue;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) best = std::max(best, norm(p[a] - p[b]));
  }
  return best;
}

void same_topology(const Run& a, const Run& uniform) {
  check_valid_mesh(a.check);
  REQUIRE(a.check["valid"] == true);
  CHECK(a.check["hanging_nodes"] == 0);
  CHECK(genus_list(a.check) == genus_list(uniform.check));
}

}  // namespace

// The largest fine_vertex_deviation over the level-m cells of the volume's octree (isovalue 0).
// Cells within 2 voxels of the volume's edge are left out (their samples' gradients are one-sided),
// and those whose centre fails `keep`.
static double worst_deviation(const Volume& v, int m, const std::function<bool(Vec3)>& keep = [](Vec3) { return true; }) {
  RegionSpec region;
  region.iso1 = 0;
  BackendChoice cpu;
  cpu.requested = Backend::cpu;
  const RegionOctree o = region_octree(v, validate_region(region, v), true, cpu);
  REQUIRE(size_t(m) < o.octree.levels.size());
  const OctreeLevel& L = o.octree.levels[size_t(m)];
  REQUIRE(!L.key.empty());
  double worst = 0;
  const int64_t s = int64_t(1) << m;
  for (size_t i = 0; i < L.key.size(); ++i) {
    uint32_t c[3];
    ref::morton_decode(L.key[i], c[0], c[1], c[2]);
    bool inner = true;
    for (int a = 0; a < 3; ++a) inner = inner && int64_t(c[a]) * s >= 2 && (int64_t(c[a]) + 1) * s <= v.dims[size_t(a)] - 3;
    const Vec3 centre = (double(s) * Vec3(double(c[0]), double(c[1]), double(c[2]))) + Vec3(0.5, 0.5, 0.5) * double(s);
    if (inner && keep(centre)) worst = std::max(worst, fine_vertex_deviation(o.octree.levels[0], L, m, i, v.spacing.data()));
  }
  return worst;
}

TEST_CASE("fine_vertex_deviation: nothing on a plane, the sagitta on a sphere, above twice the default tol at a box edge",
          "[selection]") {
  // A slanted plane through the middle of the cells measured: the merged minimiser lies on it, and
  // each fine one on it or, where the plane clips its cell's corner, within the cell's 5% margin
  // (0.09 voxel); a cell the plane only clips puts its own minimiser that far off, which the
  // deviation reports too.
  const auto plane_f = [](Vec3 p) { return (0.3 * p.x + 0.5 * p.y + 0.81 * p.z - 30.0) / std::sqrt(0.9961); };
  const Volume plane = sample_field(cube_grid(33), plane_f);
  for (int m : {2, 3})
    CHECK(worst_deviation(plane, m, [&](Vec3 c) { return std::abs(plane_f(c)) < 0.1 * double(1 << m); }) < 0.1);
  CHECK(worst_deviation(plane, 2) > 0.1);
  // A sphere of radius 12: a level-2 cell (4 voxels, diagonal 6.9) bows at most d²/2R = 2 voxels
  // off its tangent plane, and does bow.
  const AnalyticCase ball = make_sphere(33, 12.0);
  const double d2 = worst_deviation(ball.volume, 2);
  CHECK(d2 > 0.05);
  CHECK(d2 < 2.0);
  CHECK(worst_deviation(ball.volume, 1) < d2);
  // A box: cells over its edges hold fine vertices of two faces, so they stay well above the
  // default tolerance.
  const AnalyticCase box = make_box(33, {9.3, 8.2, 7.1});
  CHECK(worst_deviation(box.volume, 2) > 2 * MeshParams::kDefaultTol);
}

TEST_CASE("adaptive phantom 129^3, default settings: valid, uniform topology, 10x fewer tets, coarse inside",
          "[selection]") {
  const Volume v = make_phantom(129);
  const Run uniform = run(v, 0.0, 0.0);
  const Run a = run(v, 0.0, MeshParams::kDefaultTol);
  INFO("tets uniform " << tets(uniform) << " adaptive " << tets(a) << ", iso max " << iso_max(a));
  same_topology(a, uniform);
  CHECK(genus_list(a.check) == std::vector<int>{0, 1});
  CHECK(iso_max(a) <= 0.5);
  // The mean bound, 0.05, is for the 257³ phantom (0.046 there); at 129³ the same features
  // span half as many voxels and the default mesh, half as many tets as with the former chord term,
  // has 0.0515 (tol 0.2: 0.050).
  CHECK(a.check["iso_distance_vox"]["mean"].get<double>() <= 0.055);
  CHECK(tets(a) * 10 <= tets(uniform));
  CHECK(longest_edge(a.result.mesh, [](Vec3) { return true; }) >= 8.0);
  // Deterministic: a second run gives the same arrays.
  const MeshResult again = mesh_volume(v, [] {
    MeshParams p;
    return p;
  }());
  CHECK(again.mesh.tets == a.result.mesh.tets);
  CHECK(again.mesh.x == a.result.mesh.x);
  CHECK(again.mesh.tris == a.result.mesh.tris);
}

TEST_CASE("adaptive sphere, torus and genus-3: topology kept, tets non-increasing in tol, boundary near",
          "[selection]") {
  const std::vector<AnalyticCase> cases = {make_sphere(129, 40.3), make_torus(129, 37.3, 13.3), make_genus3(129)};
  for (const AnalyticCase& c : cases) {
    const Run uniform = run(c.volume, c.iso, 0.0);
    size_t last = tets(uniform);
    for (double tol : {0.1, 0.5, 2.0}) {
      const Run a = run(c.volume, c.iso, tol);
      INFO(c.name << " tol " << tol << ": " << tets(a) << " tets (uniform " << tets(uniform) << "), iso max "
                  << iso_max(a));
      same_topology(a, uniform);
      CHECK(genus_list(a.check) == c.genus);
      CHECK(tets(a) <= last);
      // Minimisers are within tol of the surface to first order (the iso-offset term), and the
      // quality stage slides boundary vertices on F = α (measured at 129³, tol 0.1 / 0.5: sphere
      // 0.08 / 0.20, torus 0.09 / 0.20, genus-3 0.26 / 0.46).
      if (tol <= 0.1) CHECK(iso_max(a) <= 0.3);
      if (tol <= 0.5) CHECK(iso_max(a) <= 0.5);
      last = tets(a);
    }
    CHECK(last * 4 < tets(uniform));
  }
}

TEST_CASE("volume: the uniform mesh within 1% of the sphere and the torus, the default adaptive one within 2%",
          "[selection]") {
  for (const AnalyticCase& c : {make_sphere(65, 0.3 * 64), make_torus(65, 0.25 * 64, 0.1 * 64)}) {
    const double uniform = run(c.volume, c.iso, 0.0).check["volume"].get<double>();
    const double adaptive = run(c.volume, c.iso, MeshParams::kDefaultTol).check["volume"].get<double>();
    INFO(c.name << ": exact " << c.volume_exact << " uniform " << uniform << " adaptive " << adaptive);
    CHECK(std::abs(uniform - c.volume_exact) < 0.01 * c.volume_exact);
    CHECK(std::abs(adaptive - c.volume_exact) < 0.02 * c.volume_exact);
  }
}

TEST_CASE("adaptive interval shell: valid, both surfaces tagged, same topology", "[selection]") {
  const AnalyticCase c = make_shell(65, 12.2, 24.6);
  const Run uniform = run(c.volume, c.iso, 0.0, {}, c.iso2);
  const Run a = run(c.volume, c.iso, 0.5, {}, c.iso2);
  INFO("tets uniform " << tets(uniform) << " adaptive " << tets(a));
  same_topology(a, uniform);
  std::vector<int> tags;
  for (const auto& comp : a.check["boundary"]["components"]) tags.push_back(comp["tag"].get<int>());
  std::sort(tags.begin(), tags.end());
  CHECK(tags == std::vector<int>{1, 2});
  CHECK(tets(a) * 3 < tets(uniform));
}

TEST_CASE("adaptive size options: --max-size bounds the edges, --refine is fine inside its box only, a size "
          "field grades the mesh", "[selection]") {
  const AnalyticCase c = make_sphere(65, 28.3);
  const Run coarse = run(c.volume, c.iso, 2.0);
  const double free_edge = longest_edge(coarse.result.mesh, [](Vec3) { return true; });
  INFO("longest edge without limits " << free_edge);
  REQUIRE(free_edge > 12);

  MeshParams p;
  p.selection.max_size = 4;
  const Run capped = run(c.volume, c.iso, 2.0, p);
  check_valid_mesh(capped.check);
  // A tet's edges join points of one cell or of two neighbouring cells of size ≤ 4.
  CHECK(longest_edge(capped.result.mesh, [](Vec3) { return true; }) <= 4 * std::sqrt(6.0) + 1e-9);
  CHECK(tets(capped) > tets(coarse));

  MeshParams q;
  q.refine.push_back({{20, 20, 20}, {44, 44, 44}, 1.0});  // physical = index here (spacing 1, origin 0)
  const Run refined = run(c.volume, c.iso, 2.0, q);
  same_topology(refined, coarse);
  auto inside = [](Vec3 x) { return x.x > 22 && x.x < 42 && x.y > 22 && x.y < 42 && x.z > 22 && x.z < 42; };
  CHECK(longest_edge(refined.result.mesh, inside) <= std::sqrt(6.0) + 1e-9);
  CHECK(longest_edge(refined.result.mesh, [&](Vec3 x) { return !inside(x) && x.x > 48; }) > 4);

  // --min-size merges boundary cells up to that size whatever the error (topology permitting).
  const Run tight = run(c.volume, c.iso, 0.01);
  MeshParams mn;
  mn.selection.min_size = 4;
  const Run floor4 = run(c.volume, c.iso, 0.01, mn);
  same_topology(floor4, tight);
  INFO("tol 0.01: " << tets(tight) << " tets, with --min-size 4: " << tets(floor4));
  CHECK(tets(floor4) * 2 < tets(tight));

  MeshParams f;
  auto field = std::make_shared<Volume>(c.volume);
  for (int64_t k = 0; k < 65; ++k)
    for (int64_t j = 0; j < 65; ++j)
      for (int64_t i = 0; i < 65; ++i) field->data[size_t(i + 65 * (j + 65 * k))] = i < 32 ? 2.0f : 16.0f;
  f.size_field = field;
  const Run graded = run(c.volume, c.iso, 2.0, f);
  same_topology(graded, coarse);
  CHECK(longest_edge(graded.result.mesh, [](Vec3 x) { return x.x < 30; }) <= 2 * std::sqrt(6.0) + 1e-9);
  CHECK(longest_edge(graded.result.mesh, [](Vec3 x) { return x.x > 34; }) > 8);
}

TEST_CASE("adaptive: hexes refuse a tolerance or size option; a bad tolerance is a usage error", "[selection]") {
  const Volume v = make_phantom(17);
  MeshParams p;
  p.element = ElementType::hex;
  p.region.iso1 = 0;
  CHECK_NOTHROW(mesh_volume(v, p));  // the default tolerance leaves hexes uniform
  p.tol_explicit = true;
  p.selection.tol = 0.5;
  CHECK_THROWS_AS(mesh_volume(v, p), Error);
  p.selection.tol = 0;
  p.selection.max_size = 4;
  CHECK_THROWS_AS(mesh_volume(v, p), Error);
  MeshParams t;
  t.selection.tol = -1;
  CHECK_THROWS_AS(mesh_volume(v, t), Error);
  t.selection.tol = std::nan("");
  CHECK_THROWS_AS(mesh_volume(v, t), Error);
}

TEST_CASE("adaptive surface mode: crack-free closed tri and quad contours", "[selection]") {
  const AnalyticCase c = make_torus(65, 20, 7);
  for (ElementType e : {ElementType::tri, ElementType::quad}) {
    MeshParams p;
    p.region.mode = MeshMode::surface;
    p.element = e;
    const Run a = run(c.volume, c.iso, 0.5, p);
    INFO(a.check.dump().substr(0, 2000));
    REQUIRE(a.check["valid"] == true);
    CHECK(a.check["unused_vertices"] == 0);
    CHECK(a.check["boundary"]["closed"] == true);
    CHECK(a.check["boundary"]["manifold"] == true);
    CHECK(genus_list(a.check) == std::vector<int>{1});
  }
}

TEST_CASE("several tolerances from one octree equal separate runs, and only the first builds the octree",
          "[selection]") {
  const AnalyticCase c = make_torus(65, 20, 7);
  MeshParams p;
  p.region.iso1 = c.iso;
  const std::vector<double> tols = {0, 0.5, 2};
  const std::vector<MeshResult> all = mesh_volume_tolerances(c.volume, p, tols);
  REQUIRE(all.size() == 3);
  for (size_t i = 0; i < tols.size(); ++i) {
    MeshParams q = p;
    q.selection.tol = tols[i];
    const MeshResult one = mesh_volume(c.volume, q);
    INFO("tol " << tols[i]);
    CHECK(one.mesh.tets == all[i].mesh.tets);
    CHECK(one.mesh.x == all[i].mesh.x);
    CHECK(one.mesh.tri_tag == all[i].mesh.tri_tag);
    CHECK(all[i].timings_ms.count("octree") == (i == 0 ? 1u : 0u));
    CHECK(all[i].timings_ms.count("classify") == (i == 0 ? 1u : 0u));  // one sampler serves all
    CHECK(all[i].adaptive == (tols[i] > 0));
  }
  CHECK(all[2].mesh.num_tets() < all[1].mesh.num_tets());
  CHECK(all[1].mesh.num_tets() < all[0].mesh.num_tets());
}

TEST_CASE("adaptive --below and exterior: valid, the uniform mesh's topology, fewer tets", "[selection]") {
  const AnalyticCase c = make_torus(65, 20, 7);
  MeshParams below;
  below.region.below = true;  // the complement of the torus, cut by the volume's box (tag 4)
  MeshParams ext;
  ext.region.mode = MeshMode::exterior;  // the torus's complement inside a sphere (tag 3)
  for (const MeshParams& p : {below, ext}) {
    const Run uniform = run(c.volume, c.iso, 0.0, p);
    const Run a = run(c.volume, c.iso, MeshParams::kDefaultTol, p);
    INFO((p.region.below ? "below" : "exterior") << ": tets uniform " << tets(uniform) << " adaptive " << tets(a));
    same_topology(a, uniform);
    CHECK(a.result.adaptive);
    CHECK(tets(a) * 2 < tets(uniform));
  }
}
