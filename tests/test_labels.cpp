// Tests of the labels mesher (src/extract/labels/, issue 19) on labelled volumes with a known
// answer: two balls touching inside a slab, three- and four-material junctions, a one-voxel label,
// nested shells, and the frog of shared/data (skipped when missing). Each region is cut out as its
// own mesh and handed to the independent checker (valid, closed, manifold, components, genus); the
// union is checked with its outer interfaces as the stored boundary; every interface triangle must
// be a face of a tet of each of its two labels (0: of one tet only), which rules out cracks; the
// volumes are compared with the voxel counts.
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <functional>
#include <set>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "check/checker.hpp"
#include "core/error.hpp"
#include "extract/labels/label_mesher.hpp"
#include "extract/mesher.hpp"
#include "io/volume_reader.hpp"
#include "mesh_validity.hpp"
#include "quality/improve.hpp"
#include "quality/star.hpp"
#include "quality/summary.hpp"

using namespace ivmesh;

namespace {

using LabelFn = std::function<int(int, int, int)>;

Volume label_image(int n, const LabelFn& f) {
  Volume v = make_volume(n, n, n);
  v.sample_type = "uint8";
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) v.at(i, j, k) = float(f(i, j, k));
  return v;
}

double tet_volume(const Mesh& m, size_t t) {
  const uint32_t* q = &m.tets[4 * t];
  double a[3], b[3], c[3];
  for (int r = 0; r < 3; ++r) {
    const auto& x = r == 0 ? m.x : r == 1 ? m.y : m.z;
    a[r] = x[q[1]] - x[q[0]], b[r] = x[q[2]] - x[q[0]], c[r] = x[q[3]] - x[q[0]];
  }
  return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6;
}

// The tets of one region as a mesh of its own (only the vertices they use).
Mesh region_mesh(const Mesh& m, int label) {
  Mesh r;
  std::vector<uint32_t> map(m.num_vertices(), ~0u);
  for (size_t t = 0; t < m.num_tets(); ++t) {
    if (m.tet_region[t] != label) continue;
    for (int k = 0; k < 4; ++k) {
      uint32_t& v = map[m.tets[4 * t + size_t(k)]];
      if (v == ~0u) v = r.add_vertex(m.x[m.tets[4 * t + size_t(k)]], m.y[m.tets[4 * t + size_t(k)]], m.z[m.tets[4 * t + size_t(k)]]);
      r.tets.push_back(v);
    }
    r.tet_region.push_back(label);
  }
  return r;
}

struct RegionFacts {
  double volume = 0;
  nlohmann::json check;
};

// Faces of the tets as sorted vertex triples with the region of their tet, sorted.
struct TetFace {
  std::array<uint32_t, 3> v;
  int region;
  bool operator<(const TetFace& o) const { return v != o.v ? v < o.v : region < o.region; }
};
std::vector<TetFace> tet_faces(const Mesh& m) {
  std::vector<TetFace> f;
  f.reserve(4 * m.num_tets());
  static const int kFace[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  for (size_t t = 0; t < m.num_tets(); ++t)
    for (const auto& fi : kFace) {
      std::array<uint32_t, 3> k{m.tets[4 * t + size_t(fi[0])], m.tets[4 * t + size_t(fi[1])], m.tets[4 * t + size_t(fi[2])]};
      std::sort(k.begin(), k.end());
      f.push_back({k, m.tet_region[t]});
    }
  std::sort(f.begin(), f.end());
  return f;
}

// Validity of the union (with the outer interfaces as its stored boundary) and the interfaces:
// every interface triangle is a face of one tet of each of its labels (only one tet when 0 is one
// side), and every face between two regions is an interface: no crack, no unmatched interface.
void check_union_and_interfaces(const Mesh& m) {
  REQUIRE(m.has_label_pairs());
  REQUIRE(m.tri_labels.size() == 2 * m.num_tris());
  // The union: its boundary is the interfaces with 0, stored outward.
  Mesh u = m;
  u.tris.clear(), u.tri_tag.clear(), u.tri_labels.clear();
  for (size_t f = 0; f < m.num_tris(); ++f)
    if (m.tri_labels[2 * f] == 0) {
      u.tris.insert(u.tris.end(), &m.tris[3 * f], &m.tris[3 * f + 3]);
      u.tri_tag.push_back(m.tri_tag[f]);
    }
  const auto uj = check_mesh(u);
  INFO("union: " << uj["problems"].dump());
  check_valid_mesh(uj);
  CHECK(uj["boundary"]["stored_faces_match"] == true);
  const auto faces = tet_faces(m);
  size_t between = 0, wrong = 0, inner_tris = 0;
  for (size_t i = 0; i + 1 < faces.size(); ++i) between += faces[i].v == faces[i + 1].v && faces[i].region != faces[i + 1].region;
  for (size_t f = 0; f < m.num_tris(); ++f) {
    std::array<uint32_t, 3> k{m.tris[3 * f], m.tris[3 * f + 1], m.tris[3 * f + 2]};
    std::sort(k.begin(), k.end());
    auto it = std::lower_bound(faces.begin(), faces.end(), TetFace{k, -1});
    std::vector<int> got;
    for (; it != faces.end() && it->v == k; ++it) got.push_back(it->region);
    std::vector<int> want{m.tri_labels[2 * f + 1]};
    if (m.tri_labels[2 * f] != 0) want.insert(want.begin(), m.tri_labels[2 * f]), ++inner_tris;
    wrong += got != want;
  }
  CHECK(wrong == 0);
  CHECK(inner_tris == between);
}

// check_union_and_interfaces, then every region cut out and checked on its own; per-region facts.
std::map<int, RegionFacts> check_labels_mesh(const Mesh& m) {
  check_union_and_interfaces(m);
  std::map<int, RegionFacts> out;
  for (size_t t = 0; t < m.num_tets(); ++t) out[m.tet_region[t]].volume += tet_volume(m, t);
  for (auto& [label, facts] : out) {
    facts.check = check_mesh(region_mesh(m, label));
    INFO("region " << label << ": " << facts.check["problems"].dump());
    check_valid_mesh(facts.check);
  }
  return out;
}

std::vector<int> genera(const nlohmann::json& check) {
  std::vector<int> g;
  for (const auto& c : check["boundary"]["components"]) g.push_back(c["genus"].get<int>());
  std::sort(g.begin(), g.end());
  return g;
}

Mesh mesh_of(const Volume& v, const LabelOptions& o = {}) { return mesh_labels(make_label_volume(v, o)); }

// Every region's volume within 3% of its voxel count (component_bias.hpp: each sample is one
// voxel; the test volumes keep their labels off the box).
void check_voxel_volumes(const std::map<int, RegionFacts>& facts, const LabelVolume& lv) {
  for (const auto& [l, f] : facts) {
    const double want = double(lv.voxels[size_t(l)]);
    INFO("label " << l << " volume " << f.volume << " voxels " << want);
    CHECK(std::abs(f.volume - want) <= 0.03 * want);
  }
}

// The mesh and its facts for a labelled image, every region's volume checked.
std::map<int, RegionFacts> checked_mesh(const Volume& v) {
  const LabelVolume lv = make_label_volume(v, {});
  const auto facts = check_labels_mesh(mesh_labels(lv));
  check_voxel_volumes(facts, lv);
  return facts;
}

// Labels 1 and 2: balls of radius r touching at the centre of an n³ grid, inside label 3, a slab
// `margin` samples in from the sides and margin + 3 from the bottom and top; label 9 at (5,5,5)
// when lone_voxel.
Volume balls_in_slab(int n, double r, int margin, bool lone_voxel) {
  return label_image(n, [=](int i, int j, int k) {
    if (lone_voxel && i == 5 && j == 5 && k == 5) return 9;
    const double c = (n - 1) / 2.0;
    if (std::hypot(i - (c - r), j - c, k - c) < r) return 1;
    if (std::hypot(i - (c + r), j - c, k - c) < r) return 2;
    const int z = margin + 3;
    return (i >= margin && i < n - margin && j >= margin && j < n - margin && k >= z && k < n - z) ? 3 : 0;
  });
}

}  // namespace

TEST_CASE("labels: two balls touching inside a slab, a lone voxel outside", "[labels]") {
  const Volume v = balls_in_slab(32, 6, 3, true);
  const LabelVolume lv = make_label_volume(v, {});
  LabelMeshStats stats;
  const Mesh m = mesh_labels(lv, &stats);
  const auto facts = check_labels_mesh(m);
  REQUIRE(facts.size() == 4);
  // Uniform parts are coarse cells (leaves above the voxel).
  CHECK(stats.counters["leaves_level_1"] > 0);
  check_voxel_volumes(facts, lv);
  CHECK(genera(facts.at(1).check) == std::vector<int>{0});
  CHECK(genera(facts.at(2).check) == std::vector<int>{0});
  CHECK(genera(facts.at(9).check) == std::vector<int>{0});
  // The slab: its outer box and the cavity of the two touching balls.
  CHECK(genera(facts.at(3).check) == std::vector<int>{0, 0});
  // The balls touch: an interface 1|2 exists.
  bool touch = false;
  for (size_t f = 0; f < m.num_tris(); ++f) touch = touch || (m.tri_labels[2 * f] == 1 && m.tri_labels[2 * f + 1] == 2);
  CHECK(touch);
  // Interfaces are numbered in (A, B) order from 1.
  std::map<std::pair<int, int>, int> tag;
  for (size_t f = 0; f < m.num_tris(); ++f) tag[{m.tri_labels[2 * f], m.tri_labels[2 * f + 1]}] = m.tri_tag[f];
  int want = 1;
  for (const auto& [pair, t] : tag) CHECK(t == want++);
}

TEST_CASE("labels: three materials meeting along a line, four at a point", "[labels]") {
  const int n = 24;
  SECTION("three sectors of a cylinder") {
    const Volume v = label_image(n, [&](int i, int j, int k) {
      const double x = i - 11.7, y = j - 11.3;
      if (std::hypot(x, y) > 9 || k < 3 || k > n - 4) return 0;
      const double a = std::atan2(y, x);
      return a < -1.0 ? 1 : a < 1.1 ? 2 : 3;
    });
    const auto facts = checked_mesh(v);
    REQUIRE(facts.size() == 3);
    for (const auto& [l, f] : facts) CHECK(genera(f.check) == std::vector<int>{0});
  }
  SECTION("four octant-like blocks") {
    const Volume v = label_image(n, [&](int i, int j, int k) {
      if (i < 3 || j < 3 || k < 3 || i > n - 4 || j > n - 4 || k > n - 4) return 0;
      return 1 + (i > 11 ? 1 : 0) + (j > 12 ? 2 : 0) * (k > 10 ? 1 : 0);
    });
    const auto facts = checked_mesh(v);
    REQUIRE(facts.size() == 4);
    for (const auto& [l, f] : facts) CHECK(genera(f.check) == std::vector<int>{0});
  }
}

TEST_CASE("labels: a one-voxel label keeps a closed region and its voxel's volume", "[labels]") {
  const Volume v = label_image(12, [](int i, int j, int k) {
    if (i == 5 && j == 6 && k == 5) return 7;
    return (i > 1 && j > 1 && k > 1 && i < 10 && j < 10 && k < 10) ? 1 : 0;
  });
  const LabelVolume lv = make_label_volume(v, {});
  // Unbiased the lone sample would keep half its voxel (the midpoint rule); its component's bias
  // gives it back the whole voxel, and the cube, off by 1.8% (chamfered edges), keeps no bias.
  CHECK(lv.components == 2);
  CHECK(lv.biased_components == 1);
  const Mesh m = mesh_labels(lv);
  const auto facts = check_labels_mesh(m);
  REQUIRE(facts.size() == 2);
  CHECK(genera(facts.at(7).check) == std::vector<int>{0});
  CHECK(genera(facts.at(1).check) == std::vector<int>{0, 0});
  CHECK(facts.at(7).volume == Approx(1.0).epsilon(0.005));
  check_voxel_volumes(facts, lv);
  // The cube's outside stays at the voxel mid-faces (half-integer coordinates); the lone
  // label's interface moved off them.
  size_t outer = 0, outer_off = 0, inner_off = 0;
  const auto off = [&](uint32_t p) { return std::fmod(2 * m.x[p], 1.0) != 0 || std::fmod(2 * m.y[p], 1.0) != 0 || std::fmod(2 * m.z[p], 1.0) != 0; };
  for (size_t f = 0; f < m.num_tris(); ++f)
    for (int c = 0; c < 3; ++c) {
      const uint32_t p = m.tris[3 * f + size_t(c)];
      if (m.tri_labels[2 * f] == 0) ++outer, outer_off += off(p);
      else inner_off += off(p);
    }
  CHECK(outer > 0);
  CHECK(outer_off == 0);
  CHECK(inner_off > 0);
}

TEST_CASE("labels: nested shells", "[labels]") {
  const int n = 33;
  const Volume v = label_image(n, [](int i, int j, int k) {
    const double r = std::hypot(i - 16.2, j - 15.9, k - 16.1);
    return r < 5 ? 1 : r < 9 ? 2 : r < 14 ? 3 : 0;
  });
  const auto facts = checked_mesh(v);
  REQUIRE(facts.size() == 3);
  CHECK(genera(facts.at(1).check) == std::vector<int>{0});
  CHECK(genera(facts.at(2).check) == std::vector<int>{0, 0});
  CHECK(genera(facts.at(3).check) == std::vector<int>{0, 0});
}

TEST_CASE("labels: selection, minimum size, determinism and refusals", "[labels]") {
  const Volume v = label_image(16, [](int i, int j, int k) {
    if (i == 3 && j == 3 && k == 3) return 9;
    return i < 8 ? (j < 8 ? 2 : 4) : (k < 2 ? 0 : 5);
  });
  SECTION("--labels keeps only those") {
    const Mesh m = mesh_of(v, {{2, 9}, 1});
    std::set<int> regions(m.tet_region.begin(), m.tet_region.end());
    CHECK(regions == std::set<int>{2, 9});
    check_labels_mesh(m);
  }
  SECTION("--min-voxels drops and reports") {
    const LabelVolume lv = make_label_volume(v, {{}, 2});
    CHECK(lv.dropped == std::vector<uint16_t>{9});
    const Mesh m = mesh_labels(lv);
    CHECK(std::count(m.tet_region.begin(), m.tet_region.end(), 9) == 0);
  }
  SECTION("the same input gives the same mesh") {
    const Mesh a = mesh_of(v), b = mesh_of(v);
    require_same_mesh(a, b);
    CHECK(a.tri_labels == b.tri_labels);
  }
  SECTION("refusals") {
    Volume f = v;
    f.sample_type = "float32";
    CHECK_THROWS_AS(make_label_volume(f, {}), Error);
    Volume frac = v;
    frac.data[5] = 1.5f;
    CHECK_THROWS_WITH(make_label_volume(frac, {}), Catch::Contains("integers"));
    CHECK_THROWS_WITH(make_label_volume(v, {{3}, 1}), Catch::Contains("not a label"));
    CHECK_THROWS_WITH(make_label_volume(v, {{}, 100000}), Catch::Contains("no label left"));
  }
}

namespace {
// The longest edge of the tets of regions `where` picks by centroid.
double longest_tet_edge(const Mesh& m, const std::function<bool(Vec3)>& where) {
  double worst = 0;
  for (size_t t = 0; t < m.num_tets(); ++t) {
    Vec3 p[4], c(0, 0, 0);
    for (int q = 0; q < 4; ++q) p[q] = Vec3(m.x[m.tets[4 * t + size_t(q)]], m.y[m.tets[4 * t + size_t(q)]], m.z[m.tets[4 * t + size_t(q)]]), c = c + 0.25 * p[q];
    if (!where(c)) continue;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) worst = std::max(worst, norm(p[a] - p[b]));
  }
  return worst;
}
}  // namespace

TEST_CASE("labels: --max-size, --refine and --size-field bound the uniform regions' cells", "[labels]") {
  // Two slabs of 40³ samples: big uniform regions, coarse cells of 8 voxels and more by default.
  const Volume v = label_image(40, [](int, int, int k) { return k < 20 ? 1 : 2; });
  const LabelVolume lv = make_label_volume(v, {});
  auto all = [](Vec3) { return true; };
  const Mesh free = mesh_labels(lv);
  INFO("longest edge without limits " << longest_tet_edge(free, all));
  REQUIRE(longest_tet_edge(free, all) > 8);
  // A leaf of edge S is coned to its centre from triangles of its faces: edges ≤ √2·S; the voxel
  // cells at the interface are cut on their Kuhn tets: edges ≤ √3.
  SelectionParams cap;
  cap.max_size = 2;
  const Mesh capped = mesh_labels(lv, nullptr, &cap);
  check_labels_mesh(capped);
  CHECK(longest_tet_edge(capped, all) <= 2 * std::sqrt(2.0) + 1e-9);
  CHECK(capped.num_tets() > free.num_tets());

  SelectionParams box;
  box.refine.push_back({{4, 4, 4}, {16, 16, 16}, 1.0});  // index space
  const Mesh refined = mesh_labels(lv, nullptr, &box);
  check_labels_mesh(refined);
  auto inside = [](Vec3 x) { return x.x > 5 && x.x < 15 && x.y > 5 && x.y < 15 && x.z > 5 && x.z < 15; };
  CHECK(longest_tet_edge(refined, inside) <= std::sqrt(3.0) + 1e-9);
  CHECK(longest_tet_edge(refined, [](Vec3 x) { return x.x > 24 && x.z > 24; }) > 4);

  SelectionParams graded;
  Volume field = v;
  for (int64_t k = 0; k < 40; ++k)
    for (int64_t j = 0; j < 40; ++j)
      for (int64_t i = 0; i < 40; ++i) field.at(i, j, k) = i < 20 ? 2.0f : 16.0f;
  graded.size_field = &field;
  const Mesh g = mesh_labels(lv, nullptr, &graded);
  check_labels_mesh(g);
  CHECK(longest_tet_edge(g, [](Vec3 x) { return x.x < 18; }) <= 2 * std::sqrt(2.0) + 1e-9);
  CHECK(longest_tet_edge(g, [](Vec3 x) { return x.x > 22; }) > 4);
  // The regions stay as they were: the limits only split uniform cells.
  const auto before = check_labels_mesh(free);
  for (const Mesh* m : {&capped, &refined, &g}) {
    const auto facts = check_labels_mesh(*m);
    for (int l : {1, 2}) CHECK(facts.at(l).volume == Approx(before.at(l).volume).epsilon(1e-12));
  }
  Volume wrong = field;
  wrong.dims[0] = 39;
  graded.size_field = &wrong;
  CHECK_THROWS_WITH(mesh_labels(lv, nullptr, &graded), Catch::Contains("--size-field"));
}

TEST_CASE("labels: the frog, every tissue a closed region within 3% of its voxel count", "[labels][data]") {
#ifdef IVMESH_SHARED_DIR
  const std::string path = std::string(IVMESH_SHARED_DIR) + "/data/frog_tissue_labels.nrrd";
#else
  const std::string path = "shared/data/frog_tissue_labels.nrrd";
#endif
  if (!std::ifstream(path)) {
    WARN("skipped: " << path << " not found");
    return;
  }
  const Volume v = read_volume(path, {});
  const LabelVolume lv = make_label_volume(v, {});
  CHECK(lv.present().size() == 25);
  LabelMeshStats stats;
  const Mesh m = mesh_labels(lv, &stats);
  CHECK(stats.counters["leaves_level_4"] > 0);  // the frog's uniform inside is coarse
  check_union_and_interfaces(m);
  // Each region's boundary (the faces of its tets not shared by two of them) is closed: every edge
  // of it in exactly two of its faces. (The per-region checker runs are for the small volumes.)
  std::set<int> regions(m.tet_region.begin(), m.tet_region.end());
  CHECK(regions.size() == 25);
  // Every tissue keeps its voxel count within 3%, the labels of 1-64 voxels too (unbiased they
  // lost 9-33%; component_bias.hpp).
  std::map<int, double> volume;
  for (size_t t = 0; t < m.num_tets(); ++t) volume[m.tet_region[t]] += tet_volume(m, t);
  for (const auto& [l, vol] : volume) {
    INFO("label " << l << " volume " << vol << " voxels " << lv.voxels[size_t(l)]);
    CHECK(std::abs(vol - double(lv.voxels[size_t(l)])) <= 0.03 * double(lv.voxels[size_t(l)]));
  }
  const auto faces = tet_faces(m);
  std::map<int, std::vector<std::array<uint32_t, 2>>> edges;
  for (size_t i = 0; i < faces.size(); ++i) {
    const bool twin = (i + 1 < faces.size() && faces[i + 1].v == faces[i].v && faces[i + 1].region == faces[i].region) ||
                      (i > 0 && faces[i - 1].v == faces[i].v && faces[i - 1].region == faces[i].region);
    if (twin) continue;
    const auto& f = faces[i].v;
    for (int e = 0; e < 3; ++e) edges[faces[i].region].push_back({std::min(f[size_t(e)], f[size_t((e + 1) % 3)]), std::max(f[size_t(e)], f[size_t((e + 1) % 3)])});
  }
  for (auto& [label, es] : edges) {
    std::sort(es.begin(), es.end());
    size_t odd = 0;
    for (size_t i = 0; i < es.size();) {
      size_t j = i;
      while (j < es.size() && es[j] == es[i]) ++j;
      odd += (j - i) % 2 != 0;
      i = j;
    }
    INFO("label " << label);
    CHECK(odd == 0);
  }
}

TEST_CASE("labels: --smooth-labels keeps volumes and every region", "[labels]") {
  const Volume v = balls_in_slab(40, 7, 4, true);
  const LabelVolume raw = make_label_volume(v, {});
  LabelOptions o;
  o.smooth = 1;
  const LabelVolume lv = make_label_volume(v, o);
  LabelMeshStats stats;
  const Mesh m = mesh_labels(lv, &stats);
  const auto facts = check_labels_mesh(m);
  REQUIRE(facts.size() == 4);  // the one-voxel label survives the smoothing
  for (int l : {1, 2, 3}) {
    INFO("label " << l << " volume " << facts.at(l).volume << " voxels " << raw.voxels[size_t(l)]);
    CHECK(std::abs(facts.at(l).volume - double(raw.voxels[size_t(l)])) <= 0.01 * double(raw.voxels[size_t(l)]));
  }
  // The interfaces left the voxel midpoints: some cut point is off the half-integer lattice.
  size_t off = 0;
  for (size_t i = 0; i < m.num_vertices(); ++i) off += std::fmod(m.x[i] * 2, 1.0) != 0 || std::fmod(m.y[i] * 2, 1.0) != 0;
  CHECK(off > 0);
}

namespace {

// Each vertex's label pairs, from the interface triangles.
std::vector<std::set<std::pair<int, int>>> vertex_pairs(const Mesh& m) {
  std::vector<std::set<std::pair<int, int>>> p(m.num_vertices());
  for (size_t f = 0; f < m.num_tris(); ++f)
    for (int k = 0; k < 3; ++k) p[m.tris[3 * f + size_t(k)]].insert({m.tri_labels[2 * f], m.tri_labels[2 * f + 1]});
  return p;
}

// Where the junction vertices (on two or more interfaces) are, sorted.
std::vector<std::array<double, 3>> junctions(const Mesh& m) {
  const auto p = vertex_pairs(m);
  std::vector<std::array<double, 3>> at;
  for (size_t v = 0; v < p.size(); ++v)
    if (p[v].size() >= 2) at.push_back({m.x[v], m.y[v], m.z[v]});
  std::sort(at.begin(), at.end());
  return at;
}

// The area of each interface (index space).
std::map<std::pair<int, int>, double> interface_areas(const Mesh& m) {
  std::map<std::pair<int, int>, double> a;
  for (size_t f = 0; f < m.num_tris(); ++f) {
    const uint32_t* c = &m.tris[3 * f];
    const Vec3 p = vpos(m, c[0]);
    a[{m.tri_labels[2 * f], m.tri_labels[2 * f + 1]}] += 0.5 * norm(cross(vpos(m, c[1]) - p, vpos(m, c[2]) - p));
  }
  return a;
}

std::map<int, double> region_volumes(const Mesh& m) {
  std::map<int, double> v;
  for (size_t t = 0; t < m.num_tets(); ++t) v[m.tet_region[t]] += tet_volume(m, t);
  return v;
}

}  // namespace

// Labels meshes' improvement (quality/label_roles.hpp): the regions keep their tets' labels,
// closed boundaries and volumes; the interfaces their label pairs (and, unsmoothed, where they
// are: each slid vertex stays in its plane, so every interface keeps its area); junction vertices
// stay put; the worst dihedral angle rises above a bound measured on this volume (raw 14.04°,
// improved 14.39°; smoothed: raw 3.09°, improved 5.84°; both asserted with a margin). What bounds
// it: the worst tets sit on the junction curve of labels 1, 2 and 3, whose vertices stay.
TEST_CASE("labels: improvement keeps regions, interfaces and junctions", "[labels]") {
  const Volume v = balls_in_slab(40, 7, 4, true);
  const double smooth = GENERATE(0.0, 1.0);
  INFO("--smooth-labels " << smooth);
  LabelOptions o;
  o.smooth = smooth;
  const Mesh raw = mesh_labels(make_label_volume(v, o));
  Mesh m = raw;
  ImproveOptions io;
  io.curved_interfaces = smooth > 0;
  const ImproveStats st = improve_tets(m, v, io);
  CHECK(st.smoothed > 0);
  const auto facts = check_labels_mesh(m);
  REQUIRE(facts.size() == 4);
  const auto was = region_volumes(raw);
  for (const auto& [l, f] : facts) {
    INFO("label " << l << " volume " << f.volume << " raw " << was.at(l));
    CHECK(std::abs(f.volume - was.at(l)) <= 0.01 * was.at(l));
    if (smooth == 0) CHECK(f.volume == Approx(was.at(l)).epsilon(1e-9));
  }
  const auto areas = interface_areas(m), raw_areas = interface_areas(raw);
  REQUIRE(areas.size() == raw_areas.size());
  for (const auto& [pair, a] : raw_areas) {
    INFO("interface " << pair.first << "|" << pair.second);
    REQUIRE(areas.count(pair));
    if (smooth == 0) CHECK(areas.at(pair) == Approx(a).epsilon(1e-9));
  }
  CHECK(junctions(m) == junctions(raw));
  const double before = quality_summary(raw, v)["dihedral_deg"]["min"], after = quality_summary(m, v)["dihedral_deg"]["min"];
  INFO("min dihedral raw " << before << ", improved " << after);
  CHECK(after > before);
  CHECK(after > (smooth == 0 ? 14.2 : 5.5));
}

TEST_CASE("labels: the improved mesh is the same on 1 and 2 threads, and --no-improve gives the raw mesh", "[labels]") {
  const Volume v = balls_in_slab(24, 4.5, 2, true);
  MeshParams p;
  p.region.mode = MeshMode::labels;
  p.labels.smooth = 1;
  const char* saved = std::getenv("IVMESH_THREADS");
  const std::string keep = saved ? saved : "";
  ::setenv("IVMESH_THREADS", "1", 1);
  const MeshResult one = mesh_volume(v, p);
  ::setenv("IVMESH_THREADS", "2", 1);
  const MeshResult two = mesh_volume(v, p);
  if (saved) ::setenv("IVMESH_THREADS", keep.c_str(), 1);
  else ::unsetenv("IVMESH_THREADS");
  REQUIRE(one.counters.at("improve_smoothed") > 0);
  require_same_mesh(one.mesh, two.mesh);
  CHECK(one.mesh.tri_labels == two.mesh.tri_labels);
  p.improve = false;
  const MeshResult off = mesh_volume(v, p);
  require_same_mesh(off.mesh, mesh_labels(make_label_volume(v, p.labels)));
  CHECK(off.counters.count("improve_smoothed") == 0);
  CHECK(off.quality_after == off.quality_before);
  CHECK(!(one.quality_after == one.quality_before));
}

namespace {

// Labels 1 (below) and 2 (above) of a tilted plane, inside a box `margin` samples in from the
// sides (label 0 outside): one large interface 1|2, two junction curves with 0.
Volume tilted_slab(int n, int margin) {
  return label_image(n, [=](int i, int j, int k) {
    if (i < margin || j < margin || k < margin || i >= n - margin || j >= n - margin || k >= n - margin) return 0;
    return k < 0.45 * n + 0.3 * (i - n / 2.0) + 0.15 * (j - n / 2.0) ? 1 : 2;
  });
}

// The closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closest_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double den = 1 / (va + vb + vc);
  return a + (vb * den) * ab + (vc * den) * ac;
}

// The largest distance from a vertex of `from`'s interface (a, b) to `to`'s, up to 3 voxels
// (triangles bucketed in cells of 1 voxel, searched 3 cells around).
double interface_distance(const Mesh& from, const Mesh& to, int a, int b) {
  std::map<std::array<int, 3>, std::vector<size_t>> grid;
  const auto cell = [](Vec3 p) { return std::array<int, 3>{int(std::floor(p.x)), int(std::floor(p.y)), int(std::floor(p.z))}; };
  for (size_t f = 0; f < to.num_tris(); ++f)
    if (to.tri_labels[2 * f] == a && to.tri_labels[2 * f + 1] == b) grid[cell(vpos(to, to.tris[3 * f]))].push_back(f);
  double worst = 0;
  for (size_t f = 0; f < from.num_tris(); ++f) {
    if (from.tri_labels[2 * f] != a || from.tri_labels[2 * f + 1] != b) continue;
    for (int k = 0; k < 3; ++k) {
      const Vec3 p = vpos(from, from.tris[3 * f + size_t(k)]);
      const auto c = cell(p);
      double best = 3;
      for (int dz = -3; dz <= 3; ++dz)
        for (int dy = -3; dy <= 3; ++dy)
          for (int dx = -3; dx <= 3; ++dx) {
            const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
            if (it == grid.end()) continue;
            for (size_t t : it->second) {
              const uint32_t* q = &to.tris[3 * t];
              best = std::min(best, norm(p - closest_on_triangle(p, vpos(to, q[0]), vpos(to, q[1]), vpos(to, q[2]))));
            }
          }
      worst = std::max(worst, best);
    }
  }
  return worst;
}

}  // namespace

// --tol in labels mode (label_octree.hpp, flat_interface.hpp): two-label cells whose coarse cut
// stays within tol of the voxel cut are coarse leaves; the regions keep their topology, volumes
// (3% of the voxel counts) and junctions, with fewer tets.
TEST_CASE("labels: --tol keeps flat two-label cells coarse", "[labels]") {
  const double smooth = GENERATE(0.0, 1.0);
  INFO("--smooth-labels " << smooth);
  const Volume v = tilted_slab(28, 3);
  LabelOptions o;
  o.smooth = smooth;
  const LabelVolume raw = make_label_volume(v, {}), lv = make_label_volume(v, o);
  SelectionParams exact, loose;
  loose.tol = 0.5;
  LabelMeshStats st0, st;
  const Mesh m0 = mesh_labels(lv, &st0, &exact), m = mesh_labels(lv, &st, &loose);
  CHECK(st0.counters.count("two_label_cells") == 0);
  CHECK(st.counters["two_label_cells"] > 0);
  INFO("tets at --tol 0: " << m0.num_tets() << ", at 0.5: " << m.num_tets());
  CHECK(m.num_tets() < m0.num_tets());
  const auto f0 = check_labels_mesh(m0), f = check_labels_mesh(m);
  REQUIRE(f.size() == 2);
  for (int l : {1, 2}) {
    CHECK(genera(f.at(l).check) == genera(f0.at(l).check));
    INFO("label " << l << " volume " << f.at(l).volume << " voxels " << raw.voxels[size_t(l)]);
    CHECK(std::abs(f.at(l).volume - double(raw.voxels[size_t(l)])) <= 0.03 * double(raw.voxels[size_t(l)]));
  }
  CHECK(junctions(m) == junctions(m0));
  CHECK(interface_areas(m).size() == interface_areas(m0).size());
  // Every vertex of either interface 1|2 within tol of the other (measured: 0.41 and 0.50 raw, 0.21
  // and 0.23 smoothed).
  CHECK(interface_distance(m0, m, 1, 2) <= 0.5 + 1e-9);
  CHECK(interface_distance(m, m0, 1, 2) <= 0.5 + 1e-9);
}
// --min-size in labels mode: two-label cells up to that size merge by the topology tests alone
// (samples connected per label and on their side of the coarse cut), whatever their cut distance.
TEST_CASE("labels: --min-size merges two-label cells by the topology tests alone", "[labels]") {
  const Volume v = tilted_slab(28, 3);
  LabelOptions o;
  o.smooth = 1;
  const LabelVolume raw = make_label_volume(v, {}), lv = make_label_volume(v, o);
  SelectionParams exact, tight, sized;
  tight.tol = 0.05;
  sized.tol = 0.05, sized.min_size = 4;
  LabelMeshStats st_tight, st;
  const Mesh m0 = mesh_labels(lv, nullptr, &exact), mt = mesh_labels(lv, &st_tight, &tight), m = mesh_labels(lv, &st, &sized);
  INFO("two-label cells at tol 0.05: " << st_tight.counters["two_label_cells"] << ", with --min-size 4: "
                                       << st.counters["two_label_cells"]);
  CHECK(st.counters["two_label_cells"] > st_tight.counters["two_label_cells"]);
  CHECK(m.num_tets() < mt.num_tets());
  const auto f0 = check_labels_mesh(m0), f = check_labels_mesh(m);
  REQUIRE(f.size() == 2);
  for (int l : {1, 2}) {
    CHECK(genera(f.at(l).check) == genera(f0.at(l).check));
    CHECK(std::abs(f.at(l).volume - double(raw.voxels[size_t(l)])) <= 0.03 * double(raw.voxels[size_t(l)]));
  }
  CHECK(junctions(m) == junctions(m0));
  const double d = std::max(interface_distance(m0, m, 1, 2), interface_distance(m, m0, 1, 2));
  INFO("interface distance " << d);
  CHECK(d <= 1.0);  // measured 0.18: the side test keeps the coarse cut close on a smooth interface
}
// With component biases (the lone voxel's), the two-label leaves may move no component's volume
// by more than 1% of its samples (label_octree.hpp): at --tol 1 the slab's flat faces alone would
// move it by more, and lose the leaves that move it most.
TEST_CASE("labels: --tol with component biases keeps each component's volume", "[labels]") {
  const Volume v = balls_in_slab(32, 6, 3, true);
  const LabelVolume lv = make_label_volume(v, {});
  REQUIRE(lv.biased_components == 1);
  SelectionParams loose;
  loose.tol = 1;
  LabelMeshStats st;
  const Mesh m0 = mesh_labels(lv), m = mesh_labels(lv, &st, &loose);
  CHECK(st.counters["two_label_cells"] > 0);
  CHECK(m.num_tets() < m0.num_tets());
  const auto f0 = check_labels_mesh(m0), f = check_labels_mesh(m);
  REQUIRE(f.size() == 4);
  check_voxel_volumes(f, lv);
  for (const auto& [l, x] : f) {
    INFO("label " << l << " volume " << x.volume << " at --tol 0 " << f0.at(l).volume);
    CHECK(genera(x.check) == genera(f0.at(l).check));
    CHECK(std::abs(x.volume - f0.at(l).volume) <= 0.01 * double(lv.voxels[size_t(l)]));
  }
  CHECK(f.at(9).volume == Approx(f0.at(9).volume).epsilon(1e-12));  // the biased lone voxel keeps its volume
}
