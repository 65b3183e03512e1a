// The octree build on the CPU path (src/octree/octree.cpp and the twins in src/octree/ref/): results
// independent of the thread count, and the kernels' definitions checked against direct
// computations (QEF shift in reduce_level, Eq. 5 on a linear field, the minimiser of a corner).
#include <catch2/catch.hpp>

#include "core/qef.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include "octree/octree.hpp"
#include "octree/ref/morton.hpp"
#include "octree/ref/qef_leaf.hpp"
#include "octree/ref/qef_solve.hpp"
#include "octree/ref/reduce_level.hpp"
#include "synth/analytic.hpp"
#include "synth/noise.hpp"
#include "synth/phantom.hpp"

using namespace ivmesh;

namespace {

OctreeResult build_cpu(const Volume& v, float iso, const char* threads) {
  setenv("IVMESH_THREADS", threads, 1);
  OctreeRequest req;
  req.field.alpha1 = iso;
  for (int a = 0; a < 3; ++a) req.field.spacing[a] = v.spacing[a];
  BackendChoice cpu;
  cpu.requested = Backend::cpu;
  OctreeResult r = run_octree(v, req, cpu);
  unsetenv("IVMESH_THREADS");
  return r;
}

template <class T>
bool same(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

}  // namespace

TEST_CASE("octree CPU path: the same bits with 1, 2 and 3 threads", "[octree]") {
  const Volume v = make_phantom(41);
  const OctreeResult a = build_cpu(v, 0.f, "1"), b = build_cpu(v, 0.f, "2"), c = build_cpu(v, 0.f, "3");
  for (const OctreeResult* o : {&b, &c}) {
    CHECK(same(a.hermite.px, o->hermite.px));
    CHECK(same(a.hermite.qz, o->hermite.qz));
    REQUIRE(a.levels.size() == o->levels.size());
    for (size_t l = 0; l < a.levels.size(); ++l) {
      INFO("level " << l);
      CHECK(same(a.levels[l].key, o->levels[l].key));
      CHECK(same(a.levels[l].qef, o->levels[l].qef));
      CHECK(same(a.levels[l].err, o->levels[l].err));
      CHECK(same(a.levels[l].x, o->levels[l].x));
      CHECK(same(a.levels[l].mid1, o->levels[l].mid1));
    }
  }
  // Levels up to the root (2^6 ≥ 40 cells), keys sorted and parents' keys the children's >> 3.
  CHECK(a.levels.size() == 7);
  CHECK(a.levels.back().key.size() == 1);
  for (const auto& L : a.levels) CHECK(std::is_sorted(L.key.begin(), L.key.end()));
}

TEST_CASE("reduce_level: moved QEF sums equal the sums taken at the parent's corner", "[octree]") {
  const AnalyticCase s = make_sphere(Grid{{33, 33, 33}, {1.0, 1.25, 0.8}}, 11.0);
  OctreeRequest req;
  req.field.alpha1 = float(s.iso);
  for (int a = 0; a < 3; ++a) req.field.spacing[a] = s.volume.spacing[a];
  BackendChoice cpu;
  cpu.requested = Backend::cpu;
  const OctreeResult r = run_octree(s.volume, req, cpu);
  const auto& L0 = r.levels[0];
  const int lev = 2;  // compare level 2 against the level-0 slots directly
  const auto& L = r.levels[lev];
  size_t c0 = 0;
  for (size_t p = 0; p < L.key.size(); ++p) {
    double q[ref::kQefStride] = {};
    uint32_t pi, pj, pk;
    ref::morton_decode(L.key[p], pi, pj, pk);
    for (; c0 < L0.key.size() && (L0.key[c0] >> (3 * lev)) == L.key[p]; ++c0) {
      uint32_t i, j, k;
      ref::morton_decode(L0.key[c0], i, j, k);
      const double off[3] = {double(i - (pi << lev)), double(j - (pj << lev)), double(k - (pk << lev))};
      for (uint32_t sl = r.hermite.eoff[c0]; sl < r.hermite.eoff[c0] + r.hermite.ecount[c0]; ++sl) {
        const double x = (r.hermite.px[sl] + off[0]) * req.field.spacing[0];
        const double y = (r.hermite.py[sl] + off[1]) * req.field.spacing[1];
        const double z = (r.hermite.pz[sl] + off[2]) * req.field.spacing[2];
        const double nx = r.hermite.qx[sl], ny = r.hermite.qy[sl], nz = r.hermite.qz[sl];
        const double d = nx * x + ny * y + nz * z;
        const double t[ref::kQefStride] = {nx * nx, nx * ny, nx * nz, ny * ny, ny * nz, nz * nz, nx * d,
                                           ny * d,  nz * d,  d * d,   x,       y,       z,       1.0};
        for (int k2 = 0; k2 < ref::kQefStride; ++k2) q[k2] += t[k2];
      }
    }
    for (int k2 = 0; k2 < ref::kQefStride; ++k2)
      REQUIRE(L.qef[p * ref::kQefStride + size_t(k2)] == Approx(q[k2]).margin(1e-9).epsilon(1e-11));
  }
  CHECK(c0 == L0.key.size());
}

TEST_CASE("error_eq5 is zero on a linear field; Ju's test on simple sign masks", "[octree]") {
  Volume v = make_volume(17, 17, 17);
  for (int64_t k = 0; k < 17; ++k)
    for (int64_t j = 0; j < 17; ++j)
      for (int64_t i = 0; i < 17; ++i) v.at(i, j, k) = float(i + 2 * j + 3 * k) - 40.5f;
  const OctreeResult r = build_cpu(v, 0.f, "2");
  REQUIRE(r.levels.size() == 5);
  for (size_t l = 1; l < r.levels.size(); ++l)
    for (double e : r.levels[l].err) CHECK(e == 0.0);
  // A plane: every level passes the sign test.
  for (size_t l = 1; l < r.levels.size(); ++l)
    for (uint32_t s : r.levels[l].safe) CHECK((s & 1u) == 1u);
  CHECK(ref::topology_safe(0));
  CHECK(ref::topology_safe((1u << 27) - 1));
  CHECK_FALSE(ref::topology_safe(1u << 13));  // an in centre, all corners out
  CHECK(ref::topology_safe(1u << 0 | 1u << 1));  // corner 0 and the x edge midpoint next to it
}

TEST_CASE("qef_solve: three planes give their corner; one plane keeps the mass point's offset", "[octree]") {
  // Planes x = 0.3, y = 0.6, z = 0.2 (normals along the axes), two points on each.
  double q[ref::kQefStride] = {};
  auto add = [&](double px, double py, double pz, double nx, double ny, double nz) {
    const double d = nx * px + ny * py + nz * pz;
    const double t[ref::kQefStride] = {nx * nx, nx * ny, nx * nz, ny * ny, ny * nz, nz * nz, nx * d,
                                       ny * d,  nz * d,  d * d,   px,      py,      pz,      1.0};
    for (int k = 0; k < ref::kQefStride; ++k) q[k] += t[k];
  };
  add(0.3, 0.1, 0.9, 1, 0, 0), add(0.3, 0.8, 0.5, 1, 0, 0);
  add(0.2, 0.6, 0.4, 0, 1, 0), add(0.7, 0.6, 0.1, 0, 1, 0);
  add(0.5, 0.5, 0.2, 0, 0, 1), add(0.9, 0.3, 0.2, 0, 0, 1);
  const double sp[3] = {1, 1, 1};
  double x[3];
  ref::qef_solve_one(q, 1.0, sp, x);
  CHECK(x[0] == Approx(0.3).margin(1e-12));
  CHECK(x[1] == Approx(0.6).margin(1e-12));
  CHECK(x[2] == Approx(0.2).margin(1e-12));
  // One plane: the minimiser is the mass point moved onto the plane.
  double p1[ref::kQefStride] = {};
  std::swap(q, p1);
  add(0.4, 0.2, 0.3, 0, 0, 1), add(0.6, 0.8, 0.3, 0, 0, 1);
  ref::qef_solve_one(q, 1.0, sp, x);
  CHECK(x[0] == Approx(0.5).margin(1e-12));
  CHECK(x[1] == Approx(0.5).margin(1e-12));
  CHECK(x[2] == Approx(0.3).margin(1e-12));
  // No data: the clamp floor.
  double none[ref::kQefStride] = {};
  ref::qef_solve_one(none, 2.0, sp, x);
  CHECK(x[0] == 2e-4);
}


TEST_CASE("qef_solve and Qef::solve_in_box: a corner outside the cell gives the constrained minimiser", "[octree]") {
  // Planes x = 1.3 (outside the unit cell), y = 0.6, z = 0.2: the constrained minimum over the cell
  // shrunk by the margin has x on the box's high face and y, z on their planes.
  double q[ref::kQefStride] = {};
  Qef core;
  auto add = [&](double px, double py, double pz, double nx, double ny, double nz) {
    const double d = nx * px + ny * py + nz * pz;
    const double t[ref::kQefStride] = {nx * nx, nx * ny, nx * nz, ny * ny, ny * nz, nz * nz, nx * d,
                                       ny * d,  nz * d,  d * d,   px,      py,      pz,      1.0};
    for (int k = 0; k < ref::kQefStride; ++k) q[k] += t[k];
    core.add(Vec3(px, py, pz), Vec3(nx, ny, nz));
  };
  add(1.3, 0.1, 0.9, 1, 0, 0), add(1.3, 0.8, 0.5, 1, 0, 0);
  add(0.2, 0.6, 0.4, 0, 1, 0), add(0.7, 0.6, 0.1, 0, 1, 0);
  add(0.5, 0.5, 0.2, 0, 0, 1), add(0.9, 0.3, 0.2, 0, 0, 1);
  const double sp[3] = {1, 1, 1};
  double x[3];
  ref::qef_solve_one(q, 1.0, sp, x);
  const double hi = 1.0 - ref::kCellMargin;
  CHECK(x[0] == Approx(hi).margin(1e-12));
  CHECK(x[1] == Approx(0.6).margin(1e-12));
  CHECK(x[2] == Approx(0.2).margin(1e-12));
  const Vec3 c = core.solve_in_box(Vec3(0, 0, 0), Vec3(hi, hi, hi));
  CHECK(c.x == Approx(hi).margin(1e-12));
  CHECK(c.y == Approx(0.6).margin(1e-12));
  CHECK(c.z == Approx(0.2).margin(1e-12));
  // No point of the box does better (a grid over it).
  const double e = core.error(c);
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 10; ++j)
      for (int k = 0; k <= 10; ++k) CHECK(core.error(Vec3(hi * i / 10, hi * j / 10, hi * k / 10)) >= e - 1e-12);
}

TEST_CASE("octree CPU timing: phantom 257, 1 and 2 threads", "[.bench][octree]") {
  const Volume v = make_phantom(257);
  for (const char* t : {"1", "2", "1", "2"}) {
    const auto t0 = std::chrono::steady_clock::now();
    const OctreeResult r = build_cpu(v, 0.f, t);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    WARN(t << " thread(s): " << ms << " ms (classify " << r.host_ms.at("classify") << ", level0 "
           << r.host_ms.at("level0") << ", levels " << r.host_ms.at("levels") << "); level-0 cells "
           << r.levels[0].key.size());
  }
}

TEST_CASE("morton keys straight from the samples equal the keys from classify's codes", "[octree]") {
  const uint64_t seed = 20240611;
  const Volume v = make_smoothed_noise(seed, {37, 29, 41}, 1.2);
  for (const ref::ClassifyParams p : {ref::ClassifyParams{0.f, 0.f, false}, ref::ClassifyParams{-0.1f, 0.1f, true}}) {
    BackendChoice cpu;
    cpu.requested = Backend::cpu;
    const ClassifyResult c = run_classify(v, p, cpu);
    for (int slabs : {1, 2, 5}) {
      const auto want = ref::morton_keys(c.code1, c.code2, p.interval, 36, 28, 40, slabs);
      CHECK(ref::morton_keys_from_samples(v.data, 37, 29, 41, p, slabs) == want);
      CHECK(want.size() == c.active.size());
    }
  }
}
