// Acceptance tests of the uniform dual-contouring mesher (mesh_volume, DESIGN §4, paper §4.1 and
// §5) against the analytic truth of src/synth: validity by the independent checker, boundary
// topology (components, genus, tags), geometry (iso distance, exact distance, sharp box edges,
// volume), anisotropic spacing, objects cut by the volume edge, exterior mode, parameter errors,
// determinism and thread independence, hexahedra, surfaces, the bundled phantom and the real
// volumes of shared/data (skipped when missing).
//
// An object cut by the volume's edge is closed on the image's extent, half a voxel
// beyond the last sample plane (the voxels' outer faces), with the field clamped there; the tests
// hold it to that.
//
// Set IVMESH_TEST_FACTS=1 to print one line of measured figures per mesh to stderr.
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>

#include "mesh_validity.hpp"
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <functional>
#include <numeric>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "check/checker.hpp"
#include "core/error.hpp"
#include "core/field.hpp"
#include "core/mesh.hpp"
#include "core/volume.hpp"
#include "extract/mesher.hpp"
#include "io/volume_reader.hpp"
#include "synth/analytic.hpp"
#include "synth/phantom.hpp"

using namespace ivmesh;
using nlohmann::json;

namespace {

bool facts_enabled() {
  const char* e = std::getenv("IVMESH_TEST_FACTS");
  return e && *e && std::string(e) != "0";
}

MeshParams params_for(MeshMode mode, double iso, double iso2 = 0, ElementType e = ElementType::tet) {
  MeshParams p;
  p.region.mode = mode;
  p.region.iso1 = iso;
  p.region.iso2 = iso2;
  p.element = e;
  return p;
}

MeshParams params_for(const AnalyticCase& c, ElementType e = ElementType::tet) {
  return params_for(c.interval ? MeshMode::interval : MeshMode::interior, c.iso, c.iso2, e);
}

json run_check(const Mesh& m, const Volume& v, double iso, std::optional<double> iso2 = std::nullopt) {
  CheckOptions o;
  o.volume = &v;
  o.iso1 = iso;
  o.iso2 = iso2;
  return check_mesh(m, o);
}

json run_check(const Mesh& m, const AnalyticCase& c) {
  return run_check(m, c.volume, c.iso, c.interval ? std::optional<double>(c.iso2) : std::nullopt);
}

// The checker's JSON, shortened for failure messages: the counts and criteria, the first few
// boundary components, and examples only when invalid.
std::string summary(const json& r) {
  json s = json::object();
  for (const char* k : {"valid", "problems", "counts", "inverted", "zero_volume", "nonconforming_faces",
                        "nonconforming_detail", "duplicate_elements", "unused_vertices", "hanging_nodes", "volume",
                        "iso_distance_vox"})
    if (r.contains(k)) s[k] = r[k];
  if (r.contains("boundary")) {
    json b = r["boundary"];
    json comps = json::array();
    for (size_t i = 0; i < b["components"].size() && i < 4; ++i) comps.push_back(b["components"][i]);
    b["components_total"] = b["components"].size();
    b["components"] = comps;
    s["boundary"] = b;
  }
  if (!r.value("valid", false) && r.contains("examples")) s["examples"] = r["examples"];
  std::string t = s.dump();
  return t.size() > 3000 ? t.substr(0, 3000) + "..." : t;
}



std::string to_str(const std::vector<int>& v) {
  std::string s = "{";
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += std::to_string(v[i]);
  }
  s += '}';
  return s;
}

// Vertices used by stored boundary faces carrying one of `tags`.
std::vector<uint32_t> tagged_vertices(const Mesh& m, std::set<int> tags) {
  std::vector<char> use(m.num_vertices(), 0);
  for (size_t f = 0; f < m.num_tris(); ++f)
    if (tags.count(m.tri_tag[f]))
      for (int k = 0; k < 3; ++k) use[m.tris[3 * f + k]] = 1;
  for (size_t f = 0; f < m.num_quads(); ++f)
    if (tags.count(m.quad_tag[f]))
      for (int k = 0; k < 4; ++k) use[m.quads[4 * f + k]] = 1;
  std::vector<uint32_t> out;
  for (uint32_t i = 0; i < use.size(); ++i)
    if (use[i]) out.push_back(i);
  return out;
}

std::set<int> stored_tags(const Mesh& m) {
  std::set<int> t(m.tri_tag.begin(), m.tri_tag.end());
  t.insert(m.quad_tag.begin(), m.quad_tag.end());
  return t;
}

// Max exact distance (the case's distance_to_surface, physical = voxels at spacing 1) over the
// boundary vertices on tag-1/2 faces of an index-space mesh; -1 when the case has no closed form.
// `worst` receives the index position of the farthest vertex.
double max_exact_distance(const Mesh& m, const AnalyticCase& c, Vec3* worst = nullptr) {
  if (!c.distance_to_surface) return -1;
  double mx = 0;
  for (uint32_t v : tagged_vertices(m, {1, 2})) {
    const Vec3 p(m.x[v], m.y[v], m.z[v]);
    const double d = c.distance_to_surface(p);
    if (d > mx) {
      mx = d;
      if (worst) *worst = p;
    }
  }
  return mx;
}

std::string str(Vec3 p) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.4f, %.4f, %.4f)", p.x, p.y, p.z);
  return b;
}

// The checker's iso distance |F − α| / |∇F| (trilinear F, exact gradient of the interpolant),
// recomputed here split into vertices on the rim (also on a tag-3/4 face) and the others, to tell
// where a large maximum comes from. Index-space mesh.
struct IsoSplit {
  double inner = 0, rim = 0;
  Vec3 inner_at, rim_at;
};
IsoSplit iso_split(const Mesh& m, const Volume& v, double a1, std::optional<double> a2) {
  std::vector<uint8_t> mask(m.num_vertices(), 0);  // bit t-1 for tag t
  auto mark = [&](const std::vector<uint32_t>& conn, const std::vector<int32_t>& tag, int k) {
    for (size_t f = 0; f < tag.size(); ++f)
      for (int i = 0; i < k; ++i) mask[conn[k * f + i]] |= uint8_t(1u << (tag[f] - 1));
  };
  mark(m.tris, m.tri_tag, 3);
  mark(m.quads, m.quad_tag, 4);
  IsoSplit out;
  for (uint32_t i = 0; i < m.num_vertices(); ++i) {
    if (!(mask[i] & 3)) continue;
    const Vec3 p(m.x[i], m.y[i], m.z[i]);
    const double f = trilinear_value(v, p), g = norm(interpolant_gradient_index(v, p));
    if (g == 0) continue;
    double d = 1e300;
    if (mask[i] & 1) d = std::abs(f - a1) / g;
    if ((mask[i] & 2) && a2) d = std::min(d, std::abs(f - *a2) / g);
    const bool rim = mask[i] & 12;
    double& mx = rim ? out.rim : out.inner;
    if (d > mx) mx = d, (rim ? out.rim_at : out.inner_at) = p;
  }
  return out;
}

// How far (index units, max over vertices and axes) an index-space mesh reaches outside the
// volume's box [0, dims − 1]; 0 when it stays inside.
double max_outside_box(const Mesh& m, const Volume& v) {
  double out = 0;
  for (size_t i = 0; i < m.num_vertices(); ++i) {
    const double p[3] = {m.x[i], m.y[i], m.z[i]};
    for (int a = 0; a < 3; ++a) out = std::max({out, -p[a], p[a] - double(v.dims[a] - 1)});
  }
  return out;
}


void facts(const std::string& name, const json& r, const std::string& extra = "") {
  if (!facts_enabled()) return;
  std::vector<int> gl = genus_list(r);
  if (gl.size() > 8) gl.erase(std::remove(gl.begin(), gl.end(), 0), gl.end());  // long lists: the non-zero ones
  const std::string g = to_str(gl);
  std::fprintf(stderr, "[mesher] %-28s valid=%d inverted=%d zero=%d noncf=%d hang=%d closed=%d manifold=%d comps=%zu genus=%s "
               "iso_max=%.4g volume=%.6g tets=%d hexes=%d tris=%d quads=%d %s\n",
               name.c_str(), int(r.value("valid", false)), r["inverted"].get<int>(), r["zero_volume"].get<int>(),
               r["nonconforming_faces"].get<int>(), r["hanging_nodes"].get<int>(),
               int(r["boundary"].value("closed", false)), int(r["boundary"].value("manifold", false)),
               r["boundary"]["components"].size(), g.c_str(),
               r.contains("iso_distance_vox") && r["iso_distance_vox"]["max"].is_number()
                   ? r["iso_distance_vox"]["max"].get<double>() : -1.0,
               r["volume"].is_number() ? r["volume"].get<double>() : -1.0, r["counts"]["tets"].get<int>(),
               r["counts"]["hexes"].get<int>(), r["counts"]["triangles"].get<int>(), r["counts"]["quads"].get<int>(),
               extra.c_str());
}

// The volume-mesh validity criteria of the issue, one CHECK each so every failure is reported.
void check_valid(const json& r) {
  INFO(summary(r));
  check_valid_mesh(r);
}

void check_topology(const json& r, int components, const std::vector<int>& genus) {
  INFO(summary(r));
  CHECK(int(r["boundary"]["components"].size()) == components);
  if (!genus.empty()) {
    INFO("genus found " << to_str(genus_list(r)) << " expected " << to_str(genus));
    CHECK(genus_list(r) == genus);
  }
}

double iso_max(const json& r) {
  return r.contains("iso_distance_vox") && r["iso_distance_vox"]["max"].is_number()
             ? r["iso_distance_vox"]["max"].get<double>()
             : 1e9;
}

double rel_err(double a, double b) { return std::abs(a - b) / std::abs(b); }

struct Meshed {
  MeshResult result;
  json report;
};

Meshed mesh_case(const AnalyticCase& c, ElementType e = ElementType::tet) {
  Meshed m{mesh_volume(c.volume, params_for(c, e)), {}};
  m.report = run_check(m.result.mesh, c);
  return m;
}

// mesh_case, memoized for the run (tests that split one mesh's requirements into a must-pass and
// a may-fail case share it). Keyed by name, dims, isovalues and element.
const Meshed& mesh_case_cached(const AnalyticCase& c, ElementType e = ElementType::tet) {
  static std::map<std::string, Meshed> cache;
  uint64_t h = 1469598103934665603ull;  // FNV-1a over the samples' bits
  for (float f : c.volume.data) {
    uint32_t b;
    std::memcpy(&b, &f, 4);
    h = (h ^ b) * 1099511628211ull;
  }
  const std::string key = c.name + "/" + std::to_string(h) + "/" + std::to_string(c.iso) + "/" +
                          std::to_string(c.iso2) + "/" + to_string(e);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, mesh_case(c, e)).first;
  return it->second;
}

// The checks of an analytic case meshed with tets: validity, the truth's topology, tags, the exact
// distance of the tag-1/2 vertices (< 0.25 voxel), the checker's iso distance (< 0.25, asserted
// only on smooth fields: at a sharp edge |F − α|/|∇F| of the interpolated kink overestimates) and
// the volume within `vol_tol`.
void check_case(const AnalyticCase& c, double vol_tol, bool smooth = true) {
  const Meshed& m = mesh_case_cached(c);
  const json& r = m.report;
  Vec3 worst;
  const double exact = max_exact_distance(m.result.mesh, c, &worst);
  const double verr = rel_err(r["volume"].get<double>(), c.volume_exact);
  const IsoSplit split =
      iso_split(m.result.mesh, c.volume, c.iso, c.interval ? std::optional<double>(c.iso2) : std::nullopt);
  const std::string line = "exact_max=" + std::to_string(exact) + " at " + str(worst) +
                           " vol_err=" + std::to_string(verr) + " iso_inner=" + std::to_string(split.inner) +
                           " at " + str(split.inner_at) + " iso_rim=" + std::to_string(split.rim);
  facts(c.name, r, line);
  INFO(c.name << ": iso_max " << iso_max(r) << "; " << line << "; volume " << r["volume"] << " vs "
              << c.volume_exact);
  check_valid(r);
  if (c.components >= 0) check_topology(r, c.components, c.genus);
  if (c.interval) {
    const auto tags = stored_tags(m.result.mesh);
    CHECK(tags.count(1) == 1);
    CHECK(tags.count(2) == 1);
  }
  if (!c.cut_by_edge) CHECK(stored_tags(m.result.mesh).count(4) == 0);
  if (smooth) CHECK(iso_max(r) < 0.25);
  if (exact >= 0) CHECK(exact < 0.25);
  if (vol_tol > 0) CHECK(verr < vol_tol);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Topology and geometry on smooth analytic fields.

// The default mesh is adaptive (tol 0.25 voxel): its chords lose up to 2% of a 19-voxel sphere;
// test_leaf_selection.cpp holds the uniform mesh (tol 0) to 1%.
TEST_CASE("mesher: sphere 65^3 valid, genus 0, iso distance < 0.25, volume within 2%", "[mesher]") {
  check_case(make_sphere(65, 0.3 * 64), 0.02);
}

TEST_CASE("mesher: torus 65^3 valid, genus 1, iso distance < 0.25, volume within 2%", "[mesher]") {
  check_case(make_torus(65, 0.25 * 64, 0.1 * 64), 0.02);
}

TEST_CASE("mesher: genus-3 plate 49^3 valid, one component of genus 3", "[mesher]") {
  // The holes' rims are sharp edges (min of plate and cylinders): exact distance asserted, the
  // checker's iso distance only reported.
  check_case(make_genus3(49), 0.02, false);
}

TEST_CASE("mesher: nested spheres (interval) 49^3: two components tagged 1 and 2, genus {0,0}", "[mesher]") {
  const AnalyticCase c = make_shell(49, 0.15 * 48, 0.35 * 48);
  check_case(c, 0.02);
  const Meshed& m = mesh_case_cached(c);
  // The inner sphere (smaller) carries tag 1 (F = α1), the outer tag 2 (F = α2).
  const auto& comps = m.report["boundary"]["components"];
  REQUIRE(comps.size() == 2);
  CHECK(comps[0]["tag"] == 2);  // ordered by faces, descending: the outer sphere first
  CHECK(comps[1]["tag"] == 1);
  CHECK(mesh_pieces(m.result.mesh) == 1);
}

namespace {
AnalyticCase box_case() {
  const double e = 48;
  return make_box(49, {0.3 * e, 0.25 * e, 0.2 * e}, {0.3, 0.2, 0.1});
}
}  // namespace

TEST_CASE("mesher: box SDF 49^3 valid, genus 0, volume within 1%", "[mesher]") {
  const AnalyticCase c = box_case();
  const Meshed& m = mesh_case_cached(c);
  Vec3 worst;
  const double exact = max_exact_distance(m.result.mesh, c, &worst);
  const double verr = rel_err(m.report["volume"].get<double>(), c.volume_exact);
  facts(c.name, m.report, "exact_max=" + std::to_string(exact) + " at " + str(worst) + " vol_err=" + std::to_string(verr));
  INFO("box: exact max distance " << exact << " at " << str(worst) << ", iso_max " << iso_max(m.report)
                                  << ", vol err " << verr);
  check_valid(m.report);
  check_topology(m.report, 1, {0});
  CHECK(verr < 0.01);
}

TEST_CASE("mesher: box SDF 49^3 sharp edges reproduced (boundary within 0.1 voxel of the true box)",
          "[mesher]") {
  const AnalyticCase c = box_case();
  const Meshed& m = mesh_case_cached(c);
  Vec3 worst;
  const double exact = max_exact_distance(m.result.mesh, c, &worst);
  size_t far = 0, all = 0;
  for (uint32_t v : tagged_vertices(m.result.mesh, {1})) {
    ++all;
    far += c.distance_to_surface(Vec3(m.result.mesh.x[v], m.result.mesh.y[v], m.result.mesh.z[v])) >= 0.1;
  }
  INFO("box: exact max distance " << exact << " at " << str(worst) << "; " << far << " of " << all
                                  << " boundary vertices at >= 0.1 voxel");
  CHECK(exact < 0.1);
}

namespace {

// The trilinear in-region {lo ≤ F ≤ hi} of a volume, sampled on a grid `s` times finer than the
// volume's (the interpolant evaluated at every fine point), as an independent oracle for meshes
// of fields with no stated topology: its 6-connected pieces, and the Euler characteristic of the
// cubical complex of the fine in-points (a k-cell is in when all its corners are). For a compact
// 3-manifold region M, χ(∂M) = 2·χ(M), which the mesh's boundary Euler sum must equal.
struct DigitalTopology {
  int pieces = 0;
  long long euler = 0;
  double volume = 0;  // midpoint rule over the fine cells (index units)
};

DigitalTopology digital_topology(const Volume& v, double lo, double hi, int s) {
  const int64_t N[3] = {(v.dims[0] - 1) * s + 1, (v.dims[1] - 1) * s + 1, (v.dims[2] - 1) * s + 1};
  auto id = [&](int64_t i, int64_t j, int64_t k) { return size_t(i + N[0] * (j + N[1] * k)); };
  std::vector<char> in(size_t(N[0] * N[1] * N[2]));
  for (int64_t k = 0; k < N[2]; ++k)
    for (int64_t j = 0; j < N[1]; ++j)
      for (int64_t i = 0; i < N[0]; ++i) {
        const double f = trilinear_value(v, Vec3(double(i) / s, double(j) / s, double(k) / s));
        in[id(i, j, k)] = lo <= f && f <= hi;
      }
  auto at = [&](int64_t i, int64_t j, int64_t k) {
    return i >= 0 && j >= 0 && k >= 0 && i < N[0] && j < N[1] && k < N[2] && in[id(i, j, k)];
  };
  long long V = 0, E = 0, F = 0, C = 0;
  std::vector<uint32_t> parent(in.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  auto unite = [&](size_t a, size_t b) {
    const uint32_t ra = find(uint32_t(a)), rb = find(uint32_t(b));
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
  };
  for (int64_t k = 0; k < N[2]; ++k)
    for (int64_t j = 0; j < N[1]; ++j)
      for (int64_t i = 0; i < N[0]; ++i) {
        if (!at(i, j, k)) continue;
        ++V;
        const bool x = at(i + 1, j, k), y = at(i, j + 1, k), z = at(i, j, k + 1);
        if (x) ++E, unite(id(i, j, k), id(i + 1, j, k));
        if (y) ++E, unite(id(i, j, k), id(i, j + 1, k));
        if (z) ++E, unite(id(i, j, k), id(i, j, k + 1));
        const bool xy = x && y && at(i + 1, j + 1, k), xz = x && z && at(i + 1, j, k + 1),
                   yz = y && z && at(i, j + 1, k + 1);
        F += xy + xz + yz;
        if (xy && xz && yz && at(i + 1, j + 1, k + 1)) ++C;
      }
  std::set<uint32_t> roots;
  for (size_t p = 0; p < in.size(); ++p)
    if (in[p]) roots.insert(find(uint32_t(p)));
  size_t cells_in = 0;
  for (int64_t k = 0; k + 1 < N[2]; ++k)
    for (int64_t j = 0; j + 1 < N[1]; ++j)
      for (int64_t i = 0; i + 1 < N[0]; ++i) {
        const double f = trilinear_value(v, Vec3((i + 0.5) / s, (j + 0.5) / s, (k + 0.5) / s));
        cells_in += lo <= f && f <= hi;
      }
  return {int(roots.size()), V - E + F - C, double(cells_in) / double(s * s * s)};
}

// The volume of {lo ≤ F ≤ hi} over the image extent [−0.5, n − 0.5]³ with F clamped beyond the
// sample box (what ivmesh meshes), by the midpoint rule on cells `s` times finer than a voxel.
double extent_volume(const Volume& v, double lo, double hi, int s) {
  size_t in = 0;
  const int64_t N[3] = {v.dims[0] * s, v.dims[1] * s, v.dims[2] * s};
  for (int64_t k = 0; k < N[2]; ++k)
    for (int64_t j = 0; j < N[1]; ++j)
      for (int64_t i = 0; i < N[0]; ++i) {
        const double f = trilinear_value(v, Vec3((i + 0.5) / s - 0.5, (j + 0.5) / s - 0.5, (k + 0.5) / s - 0.5));
        in += lo <= f && f <= hi;
      }
  return double(in) / double(s * s * s);
}

// Validity and topology (geometry = false), or the geometry (geometry = true), of a periodic
// interval case against the trilinear oracle.
void check_periodic(const AnalyticCase& c, bool geometry) {
  const Meshed& m = mesh_case_cached(c);
  const json& r = m.report;
  const DigitalTopology truth = digital_topology(c.volume, c.iso, c.iso2, 4);
  const int pieces = mesh_pieces(m.result.mesh);
  const double verr = rel_err(r["volume"].get<double>(), c.volume_exact);
  const double terr = rel_err(r["volume"].get<double>(), truth.volume);
  const IsoSplit split = iso_split(m.result.mesh, c.volume, c.iso, c.iso2);
  const std::string line = "pieces " + std::to_string(pieces) + " (trilinear " + std::to_string(truth.pieces) +
                           "), boundary Euler " + std::to_string(euler_total(r)) + " (2 chi trilinear " +
                           std::to_string(2 * truth.euler) + "), volume " + std::to_string(r["volume"].get<double>()) +
                           " vs field " + std::to_string(c.volume_exact) + " (err " + std::to_string(verr) +
                           ") vs trilinear " + std::to_string(truth.volume) + " (err " + std::to_string(terr) +
                           "), iso distance inner " + std::to_string(split.inner) + " at " + str(split.inner_at) +
                           ", rim " + std::to_string(split.rim) + " at " + str(split.rim_at);
  if (!geometry) facts(c.name, r, line);
  INFO(c.name << ": " << line);
  if (!geometry) {
    check_valid(r);
    const auto tags = stored_tags(m.result.mesh);
    CHECK(tags.count(1) == 1);
    CHECK(tags.count(2) == 1);
    CHECK(tags.count(4) == 1);  // the sheets fill the box: cut by the volume edge
    CHECK(pieces == truth.pieces);
    CHECK(euler_total(r) == 2 * truth.euler);
  } else {
    // Closed on the image extent, half a voxel beyond the sample box, where the field is clamped.
    const double outside = max_outside_box(m.result.mesh, c.volume);
    const double ext = extent_volume(c.volume, c.iso, c.iso2, 4);
    const double eerr = rel_err(r["volume"].get<double>(), ext);
    INFO("vertices up to " << outside << " voxel outside the sample box; volume vs the clamped field over the "
                              "image extent " << ext << " (err " << eerr << ")");
    CHECK(outside <= 0.5 + 1e-9);
    CHECK(iso_max(r) < 0.25);
    CHECK(split.inner < 0.25);
    CHECK(split.rim < 0.25);
    CHECK(eerr < 0.02);
  }
}

}  // namespace

TEST_CASE("mesher: gyroid interval 41^3 valid, topology of the trilinear in-region", "[mesher]") {
  check_periodic(make_gyroid(cube_grid(41), 40 / 2.2, 0.35), false);
}

TEST_CASE("mesher: Schwarz P interval 41^3 valid, topology of the trilinear in-region", "[mesher]") {
  check_periodic(make_schwarz_p(cube_grid(41), 40 / 2.2, 0.45), false);
}

TEST_CASE("mesher: gyroid and Schwarz P interval 41^3: iso distance < 0.25, volume of the trilinear region",
          "[mesher]") {
  check_periodic(make_gyroid(cube_grid(41), 40 / 2.2, 0.35), true);
  check_periodic(make_schwarz_p(cube_grid(41), 40 / 2.2, 0.45), true);
}

TEST_CASE("mesher: the oracle of the periodic tests agrees with stated truths", "[mesher]") {
  // digital_topology on cases with a known answer: sphere χ = 1, torus χ = 0, shell χ = 2 (S² × I).
  CHECK(digital_topology(make_sphere(33, 10.2).volume, 0, 1e30, 2).euler == 1);
  const DigitalTopology t = digital_topology(make_torus(33, 9.3, 3.7).volume, 0, 1e30, 2);
  CHECK(t.euler == 0);
  CHECK(t.pieces == 1);
  CHECK(digital_topology(make_shell(33, 5.3, 12.2).volume, 5.3, 12.2, 2).euler == 2);
}

TEST_CASE("mesher: Fig. 11 ambiguous cell follows the trilinear interpolant (disks: 2 pieces, tunnel: 1)",
          "[mesher]") {
  for (bool tunnel : {false, true}) {
    for (bool padded : {true, false}) {
      const AnalyticCase c = padded ? make_fig11_padded(tunnel) : make_fig11_cell(tunnel);
      const Meshed& m = mesh_case_cached(c);
      const int pieces = mesh_pieces(m.result.mesh);
      // Geometry is only reported: on a 4^3 volume a dual-contouring vertex of a lone positive
      // sample sits near its cells' centres (the QEF of axis-aligned normals), far from the small
      // trilinear blob.
      facts(c.name, m.report,
            "pieces=" + std::to_string(pieces) + " volume_exact=" + std::to_string(c.volume_exact));
      INFO(c.name << ": pieces " << pieces << " expected " << c.pieces << ", volume " << m.report["volume"] << " vs "
                  << c.volume_exact);
      check_valid(m.report);
      check_topology(m.report, c.components, c.genus);
      CHECK(pieces == c.pieces);
      CHECK(stored_tags(m.result.mesh).count(1) == 1);
      CHECK(stored_tags(m.result.mesh).count(4) == (padded ? 0u : 1u));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Spacing, volume edge, exterior mode.

TEST_CASE("mesher: sphere with spacing (1, 1, 2.5) valid, physical volume within 2%", "[mesher]") {
  const Grid g{{57, 57, 25}, {1, 1, 2.5}};
  const double r = 20;
  const AnalyticCase c = make_sphere(g, r);
  MeshResult res = mesh_volume(c.volume, params_for(c));
  const json idx_report = run_check(res.mesh, c);  // index-space mesh: topology only
  Mesh phys = res.mesh;
  apply_physical_transform(phys, c.volume);
  const json r_phys = run_check(phys, c);  // the checker maps physical coordinates back for iso distance
  const double exact = 4.0 / 3.0 * M_PI * r * r * r;
  const double verr = rel_err(r_phys["volume"].get<double>(), exact);
  facts("sphere_aniso", r_phys, "vol_err=" + std::to_string(verr));
  INFO("physical volume " << r_phys["volume"] << " vs " << exact << " rel err " << verr << "; iso_max "
                          << iso_max(r_phys));
  check_valid(r_phys);
  check_topology(r_phys, 1, {0});
  CHECK(idx_report["valid"] == true);
  CHECK(verr < 0.02);
  // The transform scales z by 2.5: index-space volume × 2.5 = physical volume.
  CHECK(r_phys["volume"].get<double>() == Approx(2.5 * idx_report["volume"].get<double>()).epsilon(1e-9));
  CHECK(iso_max(r_phys) < 0.25 * 2.5);  // iso distance is in index units; z voxels are 2.5 long
}

namespace {

// A ball of radius 10 centred at (16, 16, 26.3) in a 33^3 grid: the volume's face z = 32 cuts a
// cap of height 4.3 off. The truth is the ball minus the cap.
struct CutSphere {
  Volume volume;
  MeshResult result;
  json report;
  double exact_volume = 0;
};

const CutSphere& cut_sphere() {
  static const CutSphere cs = [] {
    CutSphere s;
    const Vec3 ctr(16, 16, 26.3);
    const double r = 10;
    s.volume = sample_field(cube_grid(33), [&](Vec3 p) { return r - norm(p - ctr); });
    s.result = mesh_volume(s.volume, params_for(MeshMode::interior, 0));
    s.report = run_check(s.result.mesh, s.volume, 0);
    const double h = ctr.z + r - 32;
    s.exact_volume = 4.0 / 3.0 * M_PI * r * r * r - M_PI * h * h * (3 * r - h) / 3;
    return s;
  }();
  return cs;
}

}  // namespace

TEST_CASE("mesher: sphere cut by the volume edge is closed there (tags 1 and 4)", "[mesher]") {
  const CutSphere& s = cut_sphere();
  const json& rep = s.report;
  const auto tags = stored_tags(s.result.mesh);
  const IsoSplit split = iso_split(s.result.mesh, s.volume, 0, std::nullopt);
  double zmin = 1e9, zmax = -1e9;
  for (uint32_t i : tagged_vertices(s.result.mesh, {4})) zmin = std::min(zmin, s.result.mesh.z[i]), zmax = std::max(zmax, s.result.mesh.z[i]);
  const double verr = rel_err(rep["volume"].get<double>(), s.exact_volume);
  facts("sphere_cut", rep,
        "vol=" + std::to_string(rep["volume"].get<double>()) + " exact=" + std::to_string(s.exact_volume) +
            " vol_err=" + std::to_string(verr) + " tag4_z=[" + std::to_string(zmin) + "," + std::to_string(zmax) +
            "] iso_inner=" + std::to_string(split.inner) + " iso_rim=" + std::to_string(split.rim) + " at " +
            str(split.rim_at));
  INFO("volume " << rep["volume"] << " vs " << s.exact_volume << " rel err " << verr << "; tag-4 vertices z in ["
                 << zmin << ", " << zmax << "]; iso distance inner " << split.inner << ", rim " << split.rim);
  check_valid(rep);
  check_topology(rep, 1, {0});
  CHECK(tags.count(1) == 1);
  CHECK(tags.count(4) == 1);
  CHECK(tags.size() == 2);
  CHECK(split.inner < 0.25);
}

// ivmesh closes an object cut by the volume's edge on the image's extent, half a voxel beyond the
// last sample plane (the voxels' outer faces), where the field is the last plane's, clamped: the
// truth is the ball up to z = 32 plus its section at z = 32 extruded by half a voxel.
TEST_CASE("mesher: sphere cut by the volume edge: cap on the image extent, rim on the surface, volume within 2%",
          "[mesher]") {
  const CutSphere& s = cut_sphere();
  const Mesh& m = s.result.mesh;
  // Cap vertices (tag 4 only) lie on the plane z = 32.5; rim vertices (tags 1 and 4) on it too.
  double off = 0;
  for (uint32_t i : tagged_vertices(m, {4})) off = std::max(off, std::abs(m.z[i] - 32.5));
  const IsoSplit split = iso_split(m, s.volume, 0, std::nullopt);
  const double rho2 = 100 - (32 - 26.3) * (32 - 26.3);
  const double truth = s.exact_volume + 0.5 * M_PI * rho2;
  const double verr = rel_err(s.report["volume"].get<double>(), truth);
  const double outside = max_outside_box(m, s.volume);
  INFO("tag-4 vertices up to " << off << " from z = 32.5; rim iso distance " << split.rim << " at " << str(split.rim_at)
                               << "; volume " << s.report["volume"] << " vs " << truth << " rel err " << verr
                               << "; vertices up to " << outside << " voxel outside the sample box");
  CHECK(off < 1e-6);
  CHECK(outside <= 0.5 + 1e-9);
  CHECK(split.rim < 0.25);
  CHECK(iso_max(s.report) < 0.25);
  CHECK(verr < 0.02);  // adaptive default: chords (see the sphere 65 case)
}

TEST_CASE("mesher: exterior mode with an outer sphere and an outer box: tags 1 and 3", "[mesher]") {
  const AnalyticCase c = make_sphere(33, 8.3);
  for (OuterKind outer : {OuterKind::sphere, OuterKind::box}) {
    MeshParams p = params_for(MeshMode::exterior, 0);
    p.region.outer = outer;
    if (outer == OuterKind::sphere) p.region.sphere_radius = 14.2;
    MeshResult res = mesh_volume(c.volume, p);
    const json rep = run_check(res.mesh, c.volume, 0);
    const auto tags = stored_tags(res.mesh);
    const std::string name = outer == OuterKind::sphere ? "exterior_sphere" : "exterior_box";
    facts(name, rep);
    INFO(name << " volume " << rep["volume"]);
    check_valid(rep);
    check_topology(rep, 2, {0, 0});
    CHECK(tags.count(1) == 1);
    CHECK(tags.count(3) == 1);
    CHECK(tags.count(4) == 0);
    if (outer == OuterKind::sphere) {
      const double exact = 4.0 / 3.0 * M_PI * (std::pow(14.2, 3) - std::pow(8.3, 3));
      INFO("exterior sphere volume rel err " << rel_err(rep["volume"].get<double>(), exact));
      CHECK(rel_err(rep["volume"].get<double>(), exact) < 0.02);
    }
    // The inner surface still meets the iso distance bound (tag-1 vertices only are measured).
    CHECK(max_exact_distance(res.mesh, c) < 0.25);
  }
}

// ---------------------------------------------------------------------------------------------
// Parameters.

namespace {

void require_usage_error(const Volume& v, const MeshParams& p, const std::string& needle) {
  bool thrown = false;
  try {
    (void)mesh_volume(v, p);
  } catch (const Error& e) {
    thrown = true;
    INFO("message: " << e.what());
    CHECK(e.kind() == ErrorKind::usage);
    CHECK(std::string(e.what()).find(needle) != std::string::npos);
    CHECK(std::string(e.what()).find('\n') == std::string::npos);
  }
  CHECK(thrown);
}

}  // namespace

TEST_CASE("mesher: bad parameters are refused with a usage Error and a clear message", "[mesher]") {
  const AnalyticCase c = make_sphere(17, 5.2);  // F in about [-8.7, 5.2]
  require_usage_error(c.volume, params_for(MeshMode::interior, 100), "no surface");
  require_usage_error(c.volume, params_for(MeshMode::interior, -100), "no surface");
  require_usage_error(c.volume, params_for(MeshMode::surface, 100, 0, ElementType::tri), "no surface");
  require_usage_error(c.volume, params_for(MeshMode::interval, 1, 1), "iso2");
  require_usage_error(c.volume, params_for(MeshMode::interval, 1, 0.5), "iso2");
  require_usage_error(c.volume, params_for(MeshMode::interval, 50, 60), "no surface");
  require_usage_error(c.volume, params_for(MeshMode::surface, 0, 0, ElementType::tet), "surface");
  require_usage_error(c.volume, params_for(MeshMode::surface, 0, 0, ElementType::hex), "surface");
  // validate_params alone refuses the mode/element pair.
  CHECK_THROWS_AS(validate_params(params_for(MeshMode::surface, 0, 0, ElementType::tet)), Error);
}

// ---------------------------------------------------------------------------------------------
// Determinism.

namespace {

bool same_mesh(const Mesh& a, const Mesh& b) {
  return a.x == b.x && a.y == b.y && a.z == b.z && a.tets == b.tets && a.hexes == b.hexes && a.tris == b.tris &&
         a.quads == b.quads && a.tet_region == b.tet_region && a.hex_region == b.hex_region &&
         a.tri_tag == b.tri_tag && a.quad_tag == b.quad_tag;
}

struct ThreadsEnv {
  std::optional<std::string> saved;
  ThreadsEnv() {
    if (const char* e = std::getenv("IVMESH_THREADS")) saved = e;
  }
  void set(int n) { setenv("IVMESH_THREADS", std::to_string(n).c_str(), 1); }
  ~ThreadsEnv() {
    if (saved) setenv("IVMESH_THREADS", saved->c_str(), 1);
    else unsetenv("IVMESH_THREADS");
  }
};

}  // namespace

TEST_CASE("mesher: identical output on repeated runs and for 1, 2 and 3 threads", "[mesher]") {
  std::vector<std::pair<AnalyticCase, ElementType>> cases;
  cases.emplace_back(make_phantom_case(33), ElementType::tet);
  cases.emplace_back(make_gyroid(cube_grid(33), 32 / 2.2, 0.35), ElementType::tet);
  cases.emplace_back(make_torus(33, 9.3, 3.7), ElementType::hex);
  cases.emplace_back(make_sphere(33, 10.2), ElementType::quad);
  ThreadsEnv env;
  for (auto& [c, e] : cases) {
    MeshParams p = params_for(c, e);
    if (e == ElementType::quad) p.region.mode = MeshMode::surface;
    env.set(2);
    const MeshResult a = mesh_volume(c.volume, p);
    const MeshResult b = mesh_volume(c.volume, p);
    env.set(1);
    const MeshResult one = mesh_volume(c.volume, p);
    env.set(3);
    const MeshResult three = mesh_volume(c.volume, p);
    INFO(c.name << " element " << to_string(e));
    CHECK(a.mesh.num_vertices() > 0);
    CHECK(same_mesh(a.mesh, b.mesh));
    CHECK(same_mesh(a.mesh, one.mesh));
    CHECK(same_mesh(a.mesh, three.mesh));
  }
}

// ---------------------------------------------------------------------------------------------
// Hexahedra and surfaces.

TEST_CASE("mesher: hexahedra on sphere and torus: conforming, closed boundary with the right genus", "[mesher]") {
  // Orientation is asserted by the next test case (raw minimisers invert some hexes; the hex
  // untangle, extract/hex_untangle.hpp, moves them within their cells).
  for (const AnalyticCase& c : {make_sphere(33, 10.2), make_torus(33, 9.3, 3.7)}) {
    const Meshed& m = mesh_case_cached(c, ElementType::hex);
    const json& r = m.report;
    facts(c.name + "_hex", r,
          "scaled_jacobian_min=" + r["quality"]["scaled_jacobian"]["min"].dump() + " problems=" + r["problems"].dump());
    INFO(summary(r));
    CHECK(r["counts"]["hexes"].get<int>() > 0);
    CHECK(r["counts"]["tets"] == 0);
    CHECK(r["nonconforming_faces"] == 0);
    CHECK(r["duplicate_elements"] == 0);
    CHECK(r["unused_vertices"] == 0);
    CHECK(r["hanging_nodes"] == 0);
    CHECK(r["boundary"]["closed"] == true);
    CHECK(r["boundary"]["manifold"] == true);
    check_topology(r, c.components, c.genus);
    CHECK(rel_err(r["volume"].get<double>(), c.volume_exact) < 0.03);
    CHECK(iso_max(r) < 0.25);
  }
}

TEST_CASE("mesher: hexahedra on sphere and torus are all positively oriented", "[mesher]") {
  for (const AnalyticCase& c : {make_sphere(33, 10.2), make_torus(33, 9.3, 3.7)}) {
    const Meshed& m = mesh_case_cached(c, ElementType::hex);
    INFO(c.name << ": " << summary(m.report));
    CHECK(m.report["inverted"] == 0);
    CHECK(m.report["valid"] == true);
  }
}

TEST_CASE("mesher: surface mode tri and quad on the sphere: closed, manifold, genus 0, iso distance < 0.25",
          "[mesher]") {
  const AnalyticCase c = make_sphere(33, 10.2);
  for (ElementType e : {ElementType::tri, ElementType::quad}) {
    MeshResult res = mesh_volume(c.volume, params_for(MeshMode::surface, 0, 0, e));
    const json r = run_check(res.mesh, c.volume, 0);
    facts("sphere_surface_" + to_string(e), r);
    INFO(to_string(e) << ": " << summary(r));
    CHECK(res.mesh.num_tets() + res.mesh.num_hexes() == 0);
    if (e == ElementType::tri) {
      CHECK(res.mesh.num_tris() > 0);
      CHECK(res.mesh.num_quads() == 0);
    } else {
      CHECK(res.mesh.num_quads() > 0);
    }
    CHECK(r["valid"] == true);
    CHECK(r["boundary"]["closed"] == true);
    CHECK(r["boundary"]["manifold"] == true);
    CHECK(r["unused_vertices"] == 0);
    CHECK(r["duplicate_elements"] == 0);
    check_topology(r, 1, {0});
    CHECK(iso_max(r) < 0.25);
    CHECK(max_exact_distance(res.mesh, c) < 0.25);
    // The enclosed volume is the ball's, within the tet mesh's tolerance at this size.
    CHECK(rel_err(r["volume"].get<double>(), c.volume_exact) < 0.02);
  }
}

// ---------------------------------------------------------------------------------------------
// The bundled phantom.

TEST_CASE("mesher: phantom 65^3 valid, 2 components genus {0,1}, volume within 1%", "[mesher]") {
  const AnalyticCase c = make_phantom_case(65);
  const Meshed& m = mesh_case_cached(c);
  const PhantomTruth t = phantom_truth(65);
  const double verr = rel_err(m.report["volume"].get<double>(), t.volume);
  Vec3 worst;
  const double exact = max_exact_distance(m.result.mesh, c, &worst);
  facts("phantom65", m.report,
        "exact_max=" + std::to_string(exact) + " at " + str(worst) + " vol_err=" + std::to_string(verr));
  INFO("phantom: volume " << m.report["volume"] << " vs " << t.volume << " rel err " << verr << "; iso_max "
                          << iso_max(m.report) << " exact max " << exact);
  check_valid(m.report);
  check_topology(m.report, t.components, t.genus);
  CHECK(mesh_pieces(m.result.mesh) == t.pieces);
  CHECK(verr < 0.01);
  CHECK(c.volume_exact == Approx(t.volume));
}

TEST_CASE("mesher: phantom geometry near its sharp edges and thin fin", "[mesher]") {
  // The phantom is not a smooth field (block edges, fin): the 0.25-voxel bound of the issue is for
  // smooth fields; measured here and allowed to fail.
  const AnalyticCase c = make_phantom_case(65);
  const Meshed& m = mesh_case_cached(c);
  Vec3 worst;
  const double exact = max_exact_distance(m.result.mesh, c, &worst);
  INFO("phantom: iso_max " << iso_max(m.report) << " exact max " << exact << " at " << str(worst));
  CHECK(exact < 0.25);
}

// ---------------------------------------------------------------------------------------------
// Real volumes (shared/data), skipped when missing.

namespace {

std::string data_path(const std::string& file) {
#ifdef IVMESH_SHARED_DIR
  const std::string p = std::string(IVMESH_SHARED_DIR) + "/data/" + file;
#else
  const std::string p = "shared/data/" + file;
#endif
  std::ifstream f(p);
  return f.good() ? p : std::string();
}

// A sub-block [o, o+n) of v (clamped to the volume), with the origin moved so physical positions
// are unchanged.
Volume crop(const Volume& v, std::array<int64_t, 3> o, std::array<int64_t, 3> n) {
  for (int a = 0; a < 3; ++a) {
    n[a] = std::min(n[a], v.dims[a]);
    o[a] = std::clamp<int64_t>(o[a], 0, v.dims[a] - n[a]);
  }
  Volume c = make_volume(n[0], n[1], n[2]);
  c.spacing = v.spacing;
  c.direction = v.direction;
  c.origin = v.to_physical(double(o[0]), double(o[1]), double(o[2]));
  c.sample_type = v.sample_type;
  for (int64_t k = 0; k < n[2]; ++k)
    for (int64_t j = 0; j < n[1]; ++j)
      for (int64_t i = 0; i < n[0]; ++i) c.at(i, j, k) = v.at(o[0] + i, o[1] + j, o[2] + k);
  return c;
}

// The n³ block (on a 16-sample lattice of origins) whose share of samples ≥ iso is nearest ½:
// a deterministic crop that holds plenty of the surface.
Volume crop_around_surface(const Volume& v, double iso, int64_t n, std::array<int64_t, 3>* origin = nullptr) {
  std::array<int64_t, 3> best{0, 0, 0};
  double best_score = 2;
  const int64_t step = 16;
  for (int64_t oz = 0; oz + std::min(n, v.dims[2]) <= v.dims[2]; oz += step)
    for (int64_t oy = 0; oy + std::min(n, v.dims[1]) <= v.dims[1]; oy += step)
      for (int64_t ox = 0; ox + std::min(n, v.dims[0]) <= v.dims[0]; ox += step) {
        size_t in = 0, all = 0;
        for (int64_t k = oz; k < std::min(oz + n, v.dims[2]); k += 4)
          for (int64_t j = oy; j < std::min(oy + n, v.dims[1]); j += 4)
            for (int64_t i = ox; i < std::min(ox + n, v.dims[0]); i += 4) {
              ++all;
              in += v.at(i, j, k) >= iso;
            }
        const double score = std::abs(double(in) / double(all) - 0.5);
        if (score < best_score) best_score = score, best = {ox, oy, oz};
      }
  if (origin) *origin = best;
  return crop(v, best, {n, n, n});
}

json mesh_real(const std::string& name, const Volume& v, double iso, MeshResult* out = nullptr) {
  MeshResult res = mesh_volume(v, params_for(MeshMode::interior, iso));
  apply_physical_transform(res.mesh, v);
  json r = run_check(res.mesh, v, iso);
  facts(name, r);
  if (out) *out = std::move(res);
  return r;
}

}  // namespace

TEST_CASE("mesher: hydrogen orbital at 0.05 and 0.2: valid, 3 components genus {0,0,1}", "[mesher][data]") {
  const std::string path = data_path("hydrogen_orbital.nrrd");
  if (path.empty()) {
    WARN("shared/data/hydrogen_orbital.nrrd missing: skipped");
    return;
  }
  const Volume v = read_volume(path);
  for (double iso : {0.05, 0.2}) {
    const json r = mesh_real("hydrogen@" + std::to_string(iso), v, iso);
    INFO("hydrogen at " << iso << ": iso_max " << iso_max(r) << " Euler total " << euler_total(r));
    check_valid(r);
    check_topology(r, 3, {0, 0, 1});
    CHECK(euler_total(r) == 4);
    CHECK(iso_max(r) < 0.5);  // a smooth field: the boundary is close to F = iso everywhere
  }
}

namespace {

// Meshes a size^3 crop (64 by default) of a shared volume (the block around the surface, see crop_around_surface)
// at `iso` (label > 0: the mask vol == label at 0.5) and checks validity; skipped when missing.
void check_real_crop(const char* file, double iso, int label = 0, int64_t size = 64) {
  const std::string path = data_path(file);
  if (path.empty()) {
    WARN(std::string("shared/data/") + file + " missing: skipped");
    return;
  }
  static std::map<std::string, Volume> loaded;
  auto it = loaded.find(path);
  if (it == loaded.end()) it = loaded.emplace(path, read_volume(path)).first;
  Volume src = it->second;
  if (label > 0)
    for (float& f : src.data) f = f == float(label) ? 1.0f : 0.0f;
  std::array<int64_t, 3> at{};
  const Volume c = crop_around_surface(src, iso, size, &at);
  char name[128];
  std::snprintf(name, sizeof name, "%s@%g%s [%lld,%lld,%lld]+%lld", file, iso,
                label ? (" label " + std::to_string(label)).c_str() : "", (long long)at[0], (long long)at[1],
                (long long)at[2], (long long)size);
  const json r = mesh_real(name, c, iso);
  INFO(name << ": iso_max " << iso_max(r));
  check_valid(r);
  // Every boundary vertex stays within a cell diagonal (√3 voxels) of the isosurface: a dual vertex
  // lies in a cell the surface crosses, and repair must not drag it away. (The checker's distance is
  // an upper bound, so this cannot pass by underestimating.)
  CHECK(iso_max(r) < 1.75);
}

}  // namespace

TEST_CASE("mesher: CT head crops at -500.5 (skin) and 300.5 (bone) mesh valid", "[mesher][data]") {
  check_real_crop("ct_head_promed0051.nrrd", -500.5);
  check_real_crop("ct_head_promed0051.nrrd", 300.5);
}

TEST_CASE("mesher: MRI crop at 5.5 (skin) meshes valid", "[mesher][data]") {
  check_real_crop("mri_t1_colin27.nrrd", 5.5);
}

TEST_CASE("mesher: MRI crop at 100.5 (white matter) meshes valid", "[mesher][data]") {
  check_real_crop("mri_t1_colin27.nrrd", 100.5);
}

TEST_CASE("mesher: engine CT crops at 80.5 and 200.5 mesh valid", "[mesher][data]") {
  check_real_crop("ct_engine.nrrd", 80.5);
  check_real_crop("ct_engine.nrrd", 200.5);
}

TEST_CASE("mesher: frog label crop, skeleton mask (label 13) meshes valid", "[mesher][data]") {
  check_real_crop("frog_tissue_labels.nrrd", 0.5, 13);
}

TEST_CASE("mesher: frog label crop at 0.5 (all tissue) meshes valid", "[mesher][data]") {
  check_real_crop("frog_tissue_labels.nrrd", 0.5, 0, 48);
}
