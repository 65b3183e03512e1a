// The uniform mesher (paper §4.1, §4.3, §5) on analytic volumes made here: validity by the
// independent checker, topology against the analytic truth, geometry against the exact surface.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>

#include "check/checker.hpp"
#include "core/field.hpp"
#include "extract/dual_context.hpp"
#include "extract/mesher.hpp"
#include "core/region.hpp"
#include "extract/tetrahedralize.hpp"
#include "mesh_validity.hpp"
#include "octree/leaf_set.hpp"
#include "octree/sampler.hpp"
#include "synth/noise.hpp"

using namespace ivmesh;

namespace {

Volume sample(int n, const std::function<double(double, double, double)>& f, std::array<int, 3> d = {0, 0, 0}) {
  const int nx = d[0] ? d[0] : n, ny = d[1] ? d[1] : n, nz = d[2] ? d[2] : n;
  Volume v = make_volume(nx, ny, nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) v.at(i, j, k) = float(f(i, j, k));
  return v;
}

nlohmann::json run_check(const Mesh& m, const Volume& v, double iso, double iso2 = NAN) {
  CheckOptions o;
  o.volume = &v;
  o.iso1 = iso;
  if (!std::isnan(iso2)) o.iso2 = iso2;
  return check_mesh(m, o);
}

// The uniform leaf set (tol 0): these are tests of the extraction itself; adaptive meshes are
// tested in test_leaf_selection.cpp.
MeshResult mesh(const Volume& v, MeshMode mode, double iso, double iso2 = 0, ElementType e = ElementType::tet) {
  MeshParams p;
  p.selection.tol = 0;
  p.region.mode = mode;
  p.region.iso1 = iso;
  p.region.iso2 = iso2;
  p.element = e;
  return mesh_volume(v, p);
}

void require_valid(const nlohmann::json& r) {
  INFO(r.dump(1).substr(0, 3000));
  check_valid_mesh(r);
  REQUIRE(r["valid"] == true);
}

}  // namespace

TEST_CASE("sphere: valid closed genus-0 tet mesh with the right volume", "[extract]") {
  const int n = 33;
  const double c = 16, R = 10.3;
  Volume v = sample(n, [&](double x, double y, double z) {
    return R - std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
  });
  MeshResult r = mesh(v, MeshMode::interior, 0.0);
  auto rep = run_check(r.mesh, v, 0.0);
  require_valid(rep);
  REQUIRE(rep["boundary"]["components"].size() == 1);
  CHECK(rep["boundary"]["components"][0]["genus"] == 0);
  const double exact = 4.0 / 3.0 * M_PI * R * R * R;
  CHECK(rep["volume"].get<double>() == Approx(exact).epsilon(0.01));
  CHECK(rep["iso_distance_vox"]["max"].get<double>() < 0.25);
}


TEST_CASE("noise volumes: every tet mesh valid, including subdivided ambiguous cells", "[extract][noise]") {
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    // Smoothed over 1-2 voxels: unsmoothed noise with a thin interval splits ~10^5 cells.
    Volume v = make_smoothed_noise(seed, {int64_t(9 + seed % 5), int64_t(11 + seed % 3), 10}, 1.5 + 0.5 * double(seed % 2));
    const bool interval = seed % 2 == 0;
    MeshResult r = interval ? mesh(v, MeshMode::interval, -0.05, 0.08) : mesh(v, MeshMode::interior, 0.01);
    INFO("seed " << seed << " split cells " << r.counters["split_cells"] << " steiner " << r.counters["steiner_cells"]
                 << " untangled " << r.counters["untangled_vertices"]);
    auto rep = run_check(r.mesh, v, interval ? -0.05 : 0.01, interval ? 0.08 : NAN);
    require_valid(rep);
  }
}

#include <algorithm>
#include <cstdlib>

#include "synth/phantom.hpp"

namespace {

// Each tet as its sorted vertex coordinates: a mesh's elements independent of vertex numbering.
std::vector<std::array<double, 12>> tet_set(const Mesh& m) {
  std::vector<std::array<double, 12>> out;
  for (size_t t = 0; t < m.num_tets(); ++t) {
    std::array<std::array<double, 3>, 4> v;
    for (int k = 0; k < 4; ++k) {
      const uint32_t q = m.tets[4 * t + k];
      v[size_t(k)] = {m.x[q], m.y[q], m.z[q]};
    }
    std::sort(v.begin(), v.end());
    std::array<double, 12> flat;
    for (int k = 0; k < 12; ++k) flat[size_t(k)] = v[size_t(k / 3)][size_t(k % 3)];
    out.push_back(flat);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

// Plain cells (voxel leaves whose neighbourhood is the uniform grid's) take their rings, owned
// edges and faces, unsplit faces and 5-tet split from that fact; treating no cell as plain looks
// every one up through the leaf set instead. Both must give the same mesh, byte for byte.
TEST_CASE("plain cells: the same mesh as looking every leaf up", "[extract]") {
  const Volume v = make_phantom(41);
  for (const double tol : {0.25, 0.0}) {  // adaptive (coarse leaves beside plain cells), uniform
    INFO("tol " << tol);
    MeshParams p;  // the extraction alone (and untangling)
    p.improve = false;
    p.selection.tol = tol;
    const MeshResult plain = mesh_volume(v, p);
    ::setenv("IVMESH_NO_PLAIN_CELLS", "1", 1);
    const MeshResult looked_up = mesh_volume(v, p);
    ::unsetenv("IVMESH_NO_PLAIN_CELLS");
    REQUIRE(plain.mesh.num_tets() > 0);
    CHECK(plain.mesh.num_tets() == looked_up.mesh.num_tets());
    CHECK(tet_set(plain.mesh) == tet_set(looked_up.mesh));
    CHECK(plain.mesh.x == looked_up.mesh.x);
    CHECK(plain.mesh.y == looked_up.mesh.y);
    CHECK(plain.mesh.z == looked_up.mesh.z);
    CHECK(plain.mesh.tets == looked_up.mesh.tets);
    CHECK(plain.mesh.tris == looked_up.mesh.tris);
  }
}

TEST_CASE("an empty region is refused, not written as an empty mesh", "[extract]") {
  // Everything inside the outer sphere is interior, so the exterior region is empty.
  Volume v = sample(17, [](double, double, double) { return 100.0; });
  v.at(0, 0, 0) = 0.0f;
  MeshParams p;
  p.region.mode = MeshMode::exterior;
  p.region.iso1 = 50;
  REQUIRE_THROWS_WITH(mesh_volume(v, p), Catch::Contains("nothing to mesh"));
}

// ---------------------------------------------------------------------------------------------
// Slab-parallel extraction: one sequential walk (a single slab on one thread) is the reference.

namespace {

struct Extracted {
  Mesh mesh;
  std::vector<float> cell_sizes;
  TetStats stats;
};

Extracted extract_with(const LeafSet& leaves, ExtractOptions opt, const SurfaceRequest* surface = nullptr) {
  Extracted e;
  DualContext ctx(leaves, e.mesh);
  if (surface) extract_surface(ctx, *surface, opt);
  else e.stats = tetrahedralize(ctx, opt);
  e.cell_sizes = ctx.cell_sizes();
  return e;
}

bool same(const Extracted& a, const Extracted& b) {
  const Mesh &p = a.mesh, &q = b.mesh;
  return p.x == q.x && p.y == q.y && p.z == q.z && p.tets == q.tets && p.tris == q.tris && p.quads == q.quads &&
         p.tet_region == q.tet_region && p.tri_tag == q.tri_tag && p.quad_tag == q.quad_tag &&
         a.cell_sizes == b.cell_sizes && a.stats.sign_change_edges == b.stats.sign_change_edges &&
         a.stats.interior_edges == b.stats.interior_edges && a.stats.interior_faces == b.stats.interior_faces &&
         a.stats.five_tet_leaves == b.stats.five_tet_leaves && a.stats.steiner_leaves == b.stats.steiner_leaves;
}

}  // namespace

TEST_CASE("slab extraction: byte-identical to one sequential walk for every slab thickness and thread count",
          "[extract]") {
  struct Case {
    const char* name;
    Volume v;
    RegionSpec region;
  };
  std::vector<Case> cases;
  {
    RegionSpec r;
    r.iso1 = 0;
    cases.push_back({"phantom 41", make_phantom(41), r});
  }
  for (uint64_t seed : {3, 4}) {
    // Noise with many split (ambiguous, two-surface) cells crossing slab boundaries.
    RegionSpec r;
    r.mode = seed % 2 ? MeshMode::interior : MeshMode::interval;
    r.iso1 = seed % 2 ? 0.01 : -0.05;
    r.iso2 = 0.08;
    cases.push_back({seed % 2 ? "noise interior" : "noise interval",
                     make_smoothed_noise(seed, {14, 12, 23}, seed % 2 ? 1.5 : 2.5), r});
  }
  SurfaceRequest quads;
  quads.quads = true;
  for (const Case& c : cases) {
    INFO(c.name);
    const FieldSampler sampler(c.v, validate_region(c.region, c.v));
    const LeafSet leaves(sampler, true);
    INFO("split cells " << leaves.split_count());
    if (c.region.mode != MeshMode::interior || c.name[0] == 'n') CHECK(leaves.split_count() > 0);
    const Extracted ref = extract_with(leaves, {1, 1000});
    REQUIRE(ref.mesh.num_tets() > 0);
    CHECK(ref.mesh.tet_region.size() == ref.mesh.num_tets());
    for (const ExtractOptions o : {ExtractOptions{1, 3}, ExtractOptions{2, 3}, ExtractOptions{2, 4}, ExtractOptions{3, 5},
                                   ExtractOptions{2, 0}, ExtractOptions{1, 0}}) {
      INFO("threads " << o.threads << " slab layers " << o.slab_layers);
      CHECK(same(extract_with(leaves, o), ref));
    }
    const Extracted sref = extract_with(leaves, {1, 1000}, &quads);
    REQUIRE(sref.mesh.num_quads() > 0);
    CHECK(same(extract_with(leaves, {2, 3}, &quads), sref));
    // No plain cells: every leaf looked up (its reach across slab boundaries is the widest).
    ::setenv("IVMESH_NO_PLAIN_CELLS", "1", 1);
    const Extracted gref = extract_with(leaves, {1, 1000});
    const Extracted gslab = extract_with(leaves, {2, 3});
    ::unsetenv("IVMESH_NO_PLAIN_CELLS");
    CHECK(same(gref, ref));
    CHECK(same(gslab, gref));
  }
}

TEST_CASE("mesher: extraction on 1 and 2 threads gives byte-identical meshes (phantom 65, many slabs)", "[extract]") {
  const Volume v = make_phantom(65);
  const char* saved = std::getenv("IVMESH_THREADS");
  const std::string keep = saved ? saved : "";
  ::setenv("IVMESH_THREADS", "1", 1);
  const MeshResult one = mesh(v, MeshMode::interior, 0.0);
  ::setenv("IVMESH_THREADS", "2", 1);
  const MeshResult two = mesh(v, MeshMode::interior, 0.0);
  if (saved) ::setenv("IVMESH_THREADS", keep.c_str(), 1);
  else ::unsetenv("IVMESH_THREADS");
  REQUIRE(one.mesh.num_tets() > 0);
  CHECK(one.mesh.x == two.mesh.x);
  CHECK(one.mesh.y == two.mesh.y);
  CHECK(one.mesh.z == two.mesh.z);
  CHECK(one.mesh.tets == two.mesh.tets);
  CHECK(one.mesh.tris == two.mesh.tris);
  CHECK(one.mesh.tri_tag == two.mesh.tri_tag);
  CHECK(one.counters == two.counters);
}
