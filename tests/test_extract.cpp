// The uniform mesher (paper §4.1, §4.3, §5) on analytic volumes made here: validity by the
// independent checker, topology against the analytic truth, geometry against the exact surface.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>

#include "check/checker.hpp"
#include "core/field.hpp"
#include "extract/mesher.hpp"
#include "mesh_validity.hpp"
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

MeshResult mesh(const Volume& v, MeshMode mode, double iso, double iso2 = 0, ElementType e = ElementType::tet) {
  MeshParams p;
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

TEST_CASE("the uniform fast path makes the same tets as the general path", "[extract]") {
  const Volume v = make_phantom(41);
  const MeshResult fast = mesh(v, MeshMode::interior, 0.0);
  ::setenv("IVMESH_NO_FAST_PATH", "1", 1);
  const MeshResult general = mesh(v, MeshMode::interior, 0.0);
  ::unsetenv("IVMESH_NO_FAST_PATH");
  REQUIRE(fast.mesh.num_tets() == general.mesh.num_tets());
  CHECK(tet_set(fast.mesh) == tet_set(general.mesh));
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
