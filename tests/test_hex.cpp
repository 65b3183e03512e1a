// Uniform hexahedral meshing (DESIGN §4 "Hexahedra"; extract/well_composed.hpp, extract/hex_untangle.hpp):
// the critical-configuration table, the in-set repair (fixed point well-composed, additions only,
// deterministic), and hex meshes of analytic and noise volumes judged by the independent checker —
// valid (every hex positively oriented by its corner Jacobians, conforming, closed manifold
// boundary, stored faces matching), boundary tags, and topology: the boundary's Euler
// characteristic is twice that of the repaired digital set (the union of the samples' dual cubes),
// and equals the analytic truth where the repair changed nothing (sphere, torus, shell).
//
// Set IVMESH_TEST_FACTS=1 to print one line of measured figures per mesh to stderr.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "check/checker.hpp"
#include "core/mesh.hpp"
#include "extract/hex_untangle.hpp"
#include "extract/mesher.hpp"
#include "extract/well_composed.hpp"
#include "quality/hex_improve.hpp"
#include "quality/pillow.hpp"
#include "mesh_validity.hpp"
#include "octree/sampler.hpp"
#include "synth/analytic.hpp"
#include "synth/noise.hpp"
#include "synth/phantom.hpp"

using namespace ivmesh;
using nlohmann::json;

namespace {

bool facts_enabled() {
  const char* e = std::getenv("IVMESH_TEST_FACTS");
  return e && *e && std::string(e) != "0";
}

RegionSpec region_of(MeshMode mode, double iso, double iso2 = 0) {
  RegionSpec r;
  r.mode = mode;
  r.iso1 = iso;
  r.iso2 = iso2;
  return r;
}

RegionSpec region_of(const AnalyticCase& c) {
  return region_of(c.interval ? MeshMode::interval : MeshMode::interior, c.iso, c.iso2);
}

// In-bits of the volume's samples after the repair (x fastest, volume dims).
struct DigitalSet {
  std::array<int64_t, 3> n;
  std::vector<uint8_t> in;
  size_t flips = 0;
  bool at(int64_t i, int64_t j, int64_t k) const {
    if (i < 0 || j < 0 || k < 0 || i >= n[0] || j >= n[1] || k >= n[2]) return false;
    return in[size_t(i + n[0] * (j + n[1] * k))] != 0;
  }
};

DigitalSet repaired_set(const Volume& v, RegionSpec region) {
  region = validate_region(region, v);
  const FieldSampler S(v, region);
  DigitalSet d;
  d.n = v.dims;
  WellComposedStats st;
  const PointStates repaired = make_well_composed(S, &st);
  d.flips = st.flipped;
  d.in.resize(size_t(v.dims[0] * v.dims[1] * v.dims[2]));
  for (int64_t k = 0; k < v.dims[2]; ++k)
    for (int64_t j = 0; j < v.dims[1]; ++j)
      for (int64_t i = 0; i < v.dims[0]; ++i)
        d.in[size_t(i + v.dims[0] * (j + v.dims[1] * k))] =
            repaired.state(LPoint{int32_t((i + 1) * kVoxel), int32_t((j + 1) * kVoxel), int32_t((k + 1) * kVoxel)}) == st_in;
  return d;
}

// Whether any 2×2×2 block (volume edge included: outside samples are out) is critical.
bool has_critical_block(const DigitalSet& d) {
  for (int64_t k = -1; k < d.n[2]; ++k)
    for (int64_t j = -1; j < d.n[1]; ++j)
      for (int64_t i = -1; i < d.n[0]; ++i) {
        unsigned m = 0;
        for (int q = 0; q < 8; ++q) m |= unsigned(d.at(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1))) << q;
        if (critical_block(m)) return true;
      }
  return false;
}

// Euler characteristic of the union of the closed dual cubes of the in-samples: for a
// well-composed set it is that of the cubical complex on the samples (V − E + F − C with
// 6-adjacency), and the pieces are its 6-components.
struct Chi {
  long long euler = 0;
  int pieces = 0;
};
Chi digital_chi(const DigitalSet& d) {
  long long V = 0, E = 0, F = 0, C = 0;
  std::vector<uint32_t> parent(d.in.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  auto id = [&](int64_t i, int64_t j, int64_t k) { return uint32_t(i + d.n[0] * (j + d.n[1] * k)); };
  auto unite = [&](uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  for (int64_t k = 0; k < d.n[2]; ++k)
    for (int64_t j = 0; j < d.n[1]; ++j)
      for (int64_t i = 0; i < d.n[0]; ++i) {
        if (!d.at(i, j, k)) continue;
        ++V;
        const bool x = d.at(i + 1, j, k), y = d.at(i, j + 1, k), z = d.at(i, j, k + 1);
        if (x) ++E, unite(id(i, j, k), id(i + 1, j, k));
        if (y) ++E, unite(id(i, j, k), id(i, j + 1, k));
        if (z) ++E, unite(id(i, j, k), id(i, j, k + 1));
        const bool xy = x && y && d.at(i + 1, j + 1, k), xz = x && z && d.at(i + 1, j, k + 1),
                   yz = y && z && d.at(i, j + 1, k + 1);
        F += xy + xz + yz;
        if (xy && xz && yz && d.at(i + 1, j + 1, k + 1)) ++C;
      }
  std::set<uint32_t> roots;
  for (size_t p = 0; p < d.in.size(); ++p)
    if (d.in[p]) roots.insert(find(uint32_t(p)));
  return {V - E + F - C, int(roots.size())};
}

struct HexRun {
  MeshResult result;
  json report;
  DigitalSet set;
  Chi chi;
};

HexRun mesh_hex(const Volume& v, const RegionSpec& region, const std::string& name, bool improve = true,
               bool pillow = true) {
  MeshParams p;
  p.region = region;
  p.element = ElementType::hex;
  p.improve = improve;
  p.pillow = pillow;
  HexRun r{mesh_volume(v, p), {}, repaired_set(v, region), {}};
  r.chi = digital_chi(r.set);
  CheckOptions o;
  o.volume = &v;
  const RegionSpec vr = validate_region(region, v);
  o.iso1 = vr.iso1;
  if (vr.mode == MeshMode::interval) o.iso2 = vr.iso2;
  r.report = check_mesh(r.result.mesh, o);
  if (facts_enabled()) {
    const json& q = r.report;
    std::fprintf(stderr,
                 "[hex] %-22s valid=%d hexes=%d comps=%zu chi=%lld pieces=%d flips=%.0f bad_raw=%.0f inverted_raw=%.0f "
                 "moved=%.0f group_pulls=%.0f sj_min=%.4g sj_mean=%.4g iso_max=%.4g iso_mean=%.4g\n",
                 name.c_str(), int(q["valid"].get<bool>()), q["counts"]["hexes"].get<int>(),
                 q["boundary"]["components"].size(), r.chi.euler, r.chi.pieces,
                 r.result.counters["well_composed_flips"], r.result.counters["hex_bad_raw"],
                 r.result.counters["inverted_raw"], r.result.counters["untangled_vertices"],
                 r.result.counters["hex_group_pulls"], q["quality"]["scaled_jacobian"]["min"].get<double>(),
                 q["quality"]["scaled_jacobian"]["mean"].get<double>(),
                 q.contains("iso_distance_vox") ? q["iso_distance_vox"]["max"].get<double>() : -1.0,
                 q.contains("iso_distance_vox") ? q["iso_distance_vox"]["mean"].get<double>() : -1.0);
  }
  return r;
}

std::set<int> quad_tags(const Mesh& m) { return std::set<int>(m.quad_tag.begin(), m.quad_tag.end()); }




// What every hex mesh must show: the checker's validity (positive corner Jacobians included), a
// closed manifold boundary, its Euler characteristic twice the repaired set's, as many pieces, a
// repaired set with no critical block, and the hex-untangle figures consistent with the checker.
void check_hex(const HexRun& r) {
  const json& q = r.report;
  INFO("problems " << q["problems"].dump() << " boundary " << q["boundary"]["nonmanifold_edges"] << " nonmanifold edges, "
                   << q["boundary"]["nonmanifold_vertices"] << " nonmanifold vertices; inverted " << q["inverted"]);
  check_valid_mesh(q);
  CHECK(q["counts"]["tets"] == 0);
  CHECK(q["counts"]["hexes"].get<int>() > 0);
  CHECK(q["boundary"]["oriented"] == true);
  CHECK(q["boundary"]["stored_faces_match"] == true);
  CHECK(q["quality"]["scaled_jacobian"]["min"].get<double>() > 0);
  CHECK_FALSE(has_critical_block(r.set));
  CHECK(euler_total(q) == 2 * r.chi.euler);
  CHECK(mesh_pieces(r.result.mesh) == r.chi.pieces);
  CHECK(r.result.counters.at("inverted_after_untangle") == 0);
  CHECK(r.result.counters.at("hex_bad_after_untangle") == 0);
  CHECK(r.result.counters.at("hex_min_scaled_jacobian") > kHexMinQuality);
  CHECK(r.result.counters.at("well_composed_flips") == double(r.set.flips));
}

}  // namespace

TEST_CASE("hex: critical configurations of a 2x2x2 block (Latecki C1, C2 and its complement)", "[hex]") {
  CHECK_FALSE(critical_block(0x00));
  CHECK_FALSE(critical_block(0xff));
  CHECK_FALSE(critical_block(0x01));  // one corner
  CHECK_FALSE(critical_block(0x03));  // an edge
  CHECK_FALSE(critical_block(0x0f));  // a face
  CHECK_FALSE(critical_block(0x7f));  // all but one
  CHECK(critical_block(0x09));        // C1: corners 0 and 3 (diagonal of the z = 0 face)
  CHECK(critical_block(0x06));        // C1: corners 1 and 2
  CHECK(critical_block(0x81));        // C2: antipodal 0 and 7
  CHECK(critical_block(0x7e));        // C2 complement: 0 and 7 out
  CHECK(critical_block(0x18));        // C2: 3 and 4
  // A block is critical exactly when its complement is (C1 is self-complementary, C2 pairs up).
  for (unsigned m = 0; m < 256; ++m) CHECK(critical_block(m) == critical_block(0xffu & ~m));
  // Every critical block has a face checkerboard or is an antipodal pair / its complement; a
  // non-critical block with in and out corners has face-connected in and out corners.
  for (unsigned m = 1; m < 255; ++m) {
    if (critical_block(m)) continue;
    for (unsigned want : {m, 0xffu & ~m}) {
      unsigned reach = want & (~want + 1), grow = 0;  // lowest set corner
      while (grow != reach) {
        grow = reach;
        for (int c = 0; c < 8; ++c)
          if ((reach >> c) & 1u)
            for (int a = 0; a < 3; ++a) reach |= (1u << (c ^ (1 << a))) & want;
      }
      INFO("mask " << m);
      CHECK(reach == want);
    }
  }
}

TEST_CASE("hex: the in-set repair turns out-samples in until no critical block remains", "[hex]") {
  SECTION("an antipodal pair in one cell (paper Fig. 11 padded): two flips join it") {
    const AnalyticCase c = make_fig11_padded(false);
    const DigitalSet d = repaired_set(c.volume, region_of(c));
    CHECK(d.flips == 2);
    CHECK_FALSE(has_critical_block(d));
    CHECK(d.at(1, 1, 1));
    CHECK(d.at(2, 2, 2));
    CHECK(digital_chi(d).pieces == 1);
    CHECK(digital_chi(d).euler == 1);
  }
  SECTION("noise: additions only, no critical block, deterministic") {
    for (uint64_t seed = 1; seed <= 6; ++seed) {
      const Volume v = make_smoothed_noise(seed, {17, 15, 13}, 0.8);
      for (const RegionSpec& reg : {region_of(MeshMode::interior, 0.0), region_of(MeshMode::interval, -0.1, 0.15)}) {
        const DigitalSet d = repaired_set(v, reg);
        const DigitalSet again = repaired_set(v, reg);
        const RegionSpec vr = validate_region(reg, v);
        const FieldSampler raw(v, vr);
        size_t added = 0, removed = 0;
        for (int64_t k = 0; k < v.dims[2]; ++k)
          for (int64_t j = 0; j < v.dims[1]; ++j)
            for (int64_t i = 0; i < v.dims[0]; ++i) {
              const bool was = raw.state(LPoint{int32_t((i + 1) * kVoxel), int32_t((j + 1) * kVoxel),
                                                int32_t((k + 1) * kVoxel)}) == st_in;
              added += !was && d.at(i, j, k);
              removed += was && !d.at(i, j, k);
            }
        INFO("seed " << seed << " mode " << to_string(reg.mode) << " flips " << d.flips);
        CHECK_FALSE(has_critical_block(d));
        CHECK(removed == 0);
        CHECK(added == d.flips);
        CHECK(d.in == again.in);
      }
    }
  }
}

TEST_CASE("hex: sphere and torus 33^3: valid, the analytic topology, no repair needed", "[hex]") {
  const AnalyticCase sphere = make_sphere(33, 10.2), torus = make_torus(33, 9.3, 3.7);
  for (const AnalyticCase* c : {&sphere, &torus}) {
    const HexRun r = mesh_hex(c->volume, region_of(*c), c->name);
    INFO(c->name);
    check_hex(r);
    CHECK(int(r.report["boundary"]["components"].size()) == c->components);
    CHECK(genus_list(r.report) == c->genus);
    CHECK(quad_tags(r.result.mesh) == std::set<int>{1});
    CHECK(r.result.counters.at("well_composed_flips") == 0);
    // Minimisers stay near the surface: untangled vertices slide on it or move little.
    CHECK(r.report["iso_distance_vox"]["max"].get<double>() < 0.25);
  }
}

TEST_CASE("hex: genus-3 plate 49^3 and nested spheres (interval): valid, the analytic topology", "[hex]") {
  {
    const AnalyticCase c = make_genus3(49);
    const HexRun r = mesh_hex(c.volume, region_of(c), c.name);
    check_hex(r);
    CHECK(genus_list(r.report) == std::vector<int>{3});
    // The pillow layer is taken out here (twisted layer hexes at the holes' sharp rims, issue 18),
    // and the report says with how many hexes at or below 0 it was.
    CHECK(r.result.counters.at("pillow_undone") == 1);
    CHECK(r.result.counters.at("pillow_undone_inverted") > 0);
    CHECK(r.result.counters.at("pillow_undone_worst") <= 0);
    CHECK(r.result.counters.at("improve_worst_after") > 0);
  }
  {
    const AnalyticCase c = make_shell(33, 5.3, 12.2);
    const HexRun r = mesh_hex(c.volume, region_of(c), c.name);
    check_hex(r);
    CHECK(genus_list(r.report) == std::vector<int>{0, 0});
    CHECK(quad_tags(r.result.mesh) == std::set<int>{1, 2});
    // One component per surface: tag 1 the inner sphere, tag 2 the outer.
    std::set<int> comp_tags;
    for (const auto& comp : r.report["boundary"]["components"]) comp_tags.insert(comp["tag"].get<int>());
    CHECK(comp_tags == std::set<int>{1, 2});
  }
}

TEST_CASE("hex: gyroid interval 41^3 (cut by the volume edge): valid, tags 1, 2 and 4", "[hex]") {
  const AnalyticCase c = make_gyroid(cube_grid(41), 40 / 2.2, 0.35);
  const HexRun r = mesh_hex(c.volume, region_of(c), c.name);
  check_hex(r);
  CHECK(quad_tags(r.result.mesh) == std::set<int>{1, 2, 4});
}

TEST_CASE("hex: paper Fig. 11 ambiguous cell: the repaired set joins the two corners", "[hex]") {
  // Hexes cannot follow the trilinear interpolant inside a cell: both isovalues give the same
  // digital set, two antipodal samples, which the repair joins into one piece (a ball).
  for (bool tunnel : {false, true})
    for (bool padded : {true, false}) {
      const AnalyticCase c = padded ? make_fig11_padded(tunnel) : make_fig11_cell(tunnel);
      const HexRun r = mesh_hex(c.volume, region_of(c), c.name);
      INFO(c.name);
      check_hex(r);
      CHECK(r.result.counters.at("well_composed_flips") == 2);
      CHECK(genus_list(r.report) == std::vector<int>{0});
      CHECK(mesh_pieces(r.result.mesh) == 1);
      CHECK(quad_tags(r.result.mesh) == (padded ? std::set<int>{1} : std::set<int>{1, 4}));
    }
}

TEST_CASE("hex: exterior mode (outer sphere, outer box): valid, tags 1 and 3", "[hex]") {
  const AnalyticCase c = make_sphere(33, 7.3);
  for (OuterKind outer : {OuterKind::sphere, OuterKind::box}) {
    RegionSpec reg = region_of(MeshMode::exterior, 0);
    reg.outer = outer;
    const HexRun r = mesh_hex(c.volume, reg, outer == OuterKind::sphere ? "exterior_sphere" : "exterior_box");
    INFO((outer == OuterKind::sphere ? "sphere" : "box"));
    check_hex(r);
    CHECK(quad_tags(r.result.mesh) == std::set<int>{1, 3});
    CHECK(genus_list(r.report) == std::vector<int>{0, 0});
  }
}

TEST_CASE("hex: smoothed-noise volumes (interior, below, interval, exterior): every hex mesh valid", "[hex]") {
  size_t flips = 0, bad_raw = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    // Rough noise (smoothing under a voxel) makes many critical configurations and inversions.
    const Volume v = make_smoothed_noise(seed * 7919, {int64_t(14 + seed % 5), int64_t(12 + seed % 4), 13},
                                         0.6 + 0.3 * double(seed % 3));
    RegionSpec reg;
    switch (seed % 4) {
      case 0: reg = region_of(MeshMode::interior, 0.0); break;
      case 1: reg = region_of(MeshMode::interior, 0.05), reg.below = true; break;
      case 2: reg = region_of(MeshMode::interval, -0.08, 0.1); break;
      default: reg = region_of(MeshMode::exterior, -0.02), reg.outer = seed % 2 ? OuterKind::sphere : OuterKind::box;
    }
    const HexRun r = mesh_hex(v, reg, "noise_" + std::to_string(seed) + "_" + to_string(reg.mode));
    INFO("seed " << seed << " mode " << to_string(reg.mode));
    check_hex(r);
    const std::set<int> tags = quad_tags(r.result.mesh);
    CHECK(tags.count(1) == 1);
    if (reg.mode == MeshMode::interval) CHECK(tags.count(2) == 1);
    if (reg.mode == MeshMode::exterior) CHECK(tags.count(3) == 1);
    for (int t : tags) CHECK((t >= 1 && t <= 4));
    flips += size_t(r.result.counters.at("well_composed_flips"));
    bad_raw += size_t(r.result.counters.at("hex_bad_raw"));
  }
  // The cases exercise both repairs.
  CHECK(flips > 0);
  CHECK(bad_raw > 0);
}

TEST_CASE("hex: identical output on repeated runs and for 1 and 3 threads", "[hex]") {
  const Volume v = make_smoothed_noise(77, {19, 17, 15}, 0.7);
  MeshParams p;
  p.region = region_of(MeshMode::interval, -0.1, 0.12);
  p.element = ElementType::hex;
  const char* saved = std::getenv("IVMESH_THREADS");
  const std::string keep = saved ? saved : "";
  setenv("IVMESH_THREADS", "1", 1);
  const MeshResult a = mesh_volume(v, p);
  setenv("IVMESH_THREADS", "3", 1);
  const MeshResult b = mesh_volume(v, p);
  const MeshResult c = mesh_volume(v, p);
  if (saved) setenv("IVMESH_THREADS", keep.c_str(), 1);
  else unsetenv("IVMESH_THREADS");
  CHECK(a.counters.at("well_composed_flips") > 0);
  for (const MeshResult* o : {&b, &c}) {
    CHECK(a.mesh.x == o->mesh.x);
    CHECK(a.mesh.y == o->mesh.y);
    CHECK(a.mesh.z == o->mesh.z);
    CHECK(a.mesh.hexes == o->mesh.hexes);
    CHECK(a.mesh.quads == o->mesh.quads);
    CHECK(a.mesh.quad_tag == o->mesh.quad_tag);
  }
}

TEST_CASE("hex: without the repair (--no-topology) critical configurations stay non-manifold", "[hex]") {
  // The repair is what makes the boundary manifold: the padded Fig. 11 cell's antipodal pair
  // shares only the cell's minimiser.
  const AnalyticCase c = make_fig11_padded(false);
  MeshParams p;
  p.region = region_of(c);
  p.element = ElementType::hex;
  p.topology_subdivision = false;
  const MeshResult r = mesh_volume(c.volume, p);
  const json q = check_mesh(r.mesh, CheckOptions{});
  CHECK(q["boundary"]["manifold"] == false);
  CHECK(r.counters.count("well_composed_flips") == 0);
}

namespace {

// How many hexes have two or more faces among the boundary quads.
size_t hexes_with_faces_on_boundary(const Mesh& m, int at_least) {
  std::set<std::array<uint32_t, 4>> quads;
  for (size_t q = 0; q < m.num_quads(); ++q) {
    std::array<uint32_t, 4> f{m.quads[4 * q], m.quads[4 * q + 1], m.quads[4 * q + 2], m.quads[4 * q + 3]};
    std::sort(f.begin(), f.end());
    quads.insert(f);
  }
  static const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 4, 7, 3}, {1, 2, 6, 5}};
  size_t n = 0;
  for (size_t h = 0; h < m.num_hexes(); ++h) {
    int on = 0;
    for (const auto& f : faces) {
      std::array<uint32_t, 4> k;
      for (int i = 0; i < 4; ++i) k[size_t(i)] = m.hexes[8 * h + size_t(f[i])];
      std::sort(k.begin(), k.end());
      on += quads.count(k) > 0;
    }
    n += on >= at_least;
  }
  return n;
}

std::vector<std::array<int, 3>> boundary_topology(const json& q) {
  std::vector<std::array<int, 3>> t;
  for (const auto& c : q["boundary"]["components"]) t.push_back({c["tag"].get<int>(), c["euler"].get<int>(), c["genus"].get<int>()});
  std::sort(t.begin(), t.end());
  return t;
}

}  // namespace

TEST_CASE("hex: pillowing and smoothing raise the torus and the phantom to a scaled Jacobian >= 0.2", "[hex]") {
  // The issue-18 goal. The raw (untangled) mesh's worst hexes sit on steps of the voxel staircase,
  // two or three of their faces on the smooth surface; the pillow layer leaves every hex at most one
  // face there, and the smoothing then lifts the former boundary hexes, now interior.
  const AnalyticCase torus = make_torus(33, 9.3, 3.7);
  const AnalyticCase phantom = [] {
    AnalyticCase c;
    c.name = "phantom_65";
    c.volume = make_phantom(65);
    c.genus = {0, 1};
    return c;
  }();
  for (const AnalyticCase* c : {&torus, &phantom}) {
    INFO(c->name);
    const HexRun raw = mesh_hex(c->volume, region_of(*c), c->name + "_raw", false);
    const HexRun imp = mesh_hex(c->volume, region_of(*c), c->name + "_improved");
    check_hex(imp);
    const json& q = imp.report;
    CHECK(raw.report["quality"]["scaled_jacobian"]["min"].get<double>() < 0.1);  // the problem exists
    CHECK(q["quality"]["scaled_jacobian"]["min"].get<double>() >= 0.2);
    // The layer costs little on average (its hexes on curved or sharp parts are no cubes).
    CHECK(q["quality"]["scaled_jacobian"]["mean"].get<double>() >= raw.report["quality"]["scaled_jacobian"]["mean"].get<double>() - 0.02);
    // The same boundary: quads, tags and topology as before pillowing, still on the isosurface.
    CHECK(boundary_topology(q) == boundary_topology(raw.report));
    CHECK(genus_list(q) == c->genus);
    CHECK(imp.result.mesh.quads == raw.result.mesh.quads);
    CHECK(imp.result.mesh.quad_tag == raw.result.mesh.quad_tag);
    CHECK(q["iso_distance_vox"]["max"].get<double>() <= raw.report["iso_distance_vox"]["max"].get<double>() + 1e-9);
    // One layer hex per boundary quad, and no hex with two faces on the boundary left.
    CHECK(imp.result.counters.at("pillow_done") == 1);
    CHECK(imp.result.counters.at("pillow_undone_inverted") == 0);
    CHECK(imp.result.mesh.num_hexes() == raw.result.mesh.num_hexes() + raw.result.mesh.num_quads());
    CHECK(hexes_with_faces_on_boundary(raw.result.mesh, 2) > 0);
    CHECK(hexes_with_faces_on_boundary(imp.result.mesh, 2) == 0);
    CHECK(q["volume"].get<double>() == Approx(raw.report["volume"].get<double>()).epsilon(0.01));
    // Smoothing alone, without the layer, cannot reach the goal.
    const HexRun flat = mesh_hex(c->volume, region_of(*c), c->name + "_no_pillow", true, false);
    check_hex(flat);
    CHECK(flat.report["quality"]["scaled_jacobian"]["min"].get<double>() < 0.2);
  }
}

TEST_CASE("hex: pillowing and smoothing keep the layer on the phantom 129^3", "[hex]") {
  // Here the raw boundary quads have darts and folds (the cavity, the hole's rims): without the
  // quad smoothing before pillowing, layer hexes stayed twisted and the whole layer was taken
  // out (min scaled Jacobian 0.031). The goal 0.2 is not reached yet: darts of former boundary
  // hexes where the hole wall runs at 45° to the grid stay near 0.16 (issue 18).
  AnalyticCase c;
  c.name = "phantom_129";
  c.volume = make_phantom(129);
  const HexRun imp = mesh_hex(c.volume, region_of(c), c.name);
  check_hex(imp);
  const json& q = imp.report;
  CHECK(imp.result.counters.at("pillow_done") == 1);
  CHECK(imp.result.counters.at("pillow_quads_smoothed") > 0);
  CHECK(q["quality"]["scaled_jacobian"]["min"].get<double>() >= 0.15);
  CHECK(genus_list(q) == std::vector<int>{0, 1});
  CHECK(q["iso_distance_vox"]["max"].get<double>() <= 0.46);  // the raw mesh's 0.4599
}

TEST_CASE("hex: pillowing skips a non-manifold boundary and leaves the mesh as it was", "[hex]") {
  // Without the in-set repair the padded Fig. 11 cell's two corners share one vertex: one copy of it
  // could not serve both, so no layer is inserted.
  const AnalyticCase c = make_fig11_padded(false);
  MeshParams p;
  p.region = region_of(c);
  p.element = ElementType::hex;
  p.topology_subdivision = false;
  p.improve = false;
  MeshResult r = mesh_volume(c.volume, p);
  const Mesh before = r.mesh;
  const PillowStats st = pillow_boundary(r.mesh);
  CHECK_FALSE(st.done);
  CHECK(r.mesh.hexes == before.hexes);
  CHECK(r.mesh.x == before.x);
}
