// The octree kernels (morton, hermite, qef_leaf, reduce_level, error_eq5, qef_solve) on a Vulkan
// device against their CPU twins, every array of every level with exact (bitwise) equality, on
// lavapipe (forced through VK_DRIVER_FILES unless the environment names a driver). Device outputs
// are poisoned with 0xDEADBEEF before each dispatch. Skips (WARN) when no Vulkan device exists.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/volume.hpp"
#include "io/volume_reader.hpp"
#include "octree/backend.hpp"
#include "vulkan_env.hpp"
#include "octree/octree.hpp"
#include "synth/analytic.hpp"
#include "synth/noise.hpp"
#include "synth/phantom.hpp"

using namespace ivmesh;

namespace {

bool have_vulkan() { return test::have_vulkan("Vulkan octree comparison"); }

template <class T>
void require_same(const std::vector<T>& got, const std::vector<T>& want, const std::string& what) {
  INFO(what << ": " << got.size() << " vs " << want.size() << " elements");
  REQUIRE(got.size() == want.size());
  size_t first = got.size();
  for (size_t i = 0; i < got.size() && first == got.size(); ++i)
    if (std::memcmp(&got[i], &want[i], sizeof(T)) != 0) first = i;
  INFO("first difference at " << first);
  CHECK(first == got.size());
}

void require_equal(const OctreeResult& g, const OctreeResult& c) {
  require_same(g.classify.code1, c.classify.code1, "classify code1");
  require_same(g.classify.fmin, c.classify.fmin, "classify fmin");
  require_same(g.hermite.ecount, c.hermite.ecount, "ecount");
  require_same(g.hermite.eoff, c.hermite.eoff, "eoff");
  require_same(g.hermite.px, c.hermite.px, "hermite px");
  require_same(g.hermite.py, c.hermite.py, "hermite py");
  require_same(g.hermite.pz, c.hermite.pz, "hermite pz");
  require_same(g.hermite.qx, c.hermite.qx, "hermite qx");
  require_same(g.hermite.qy, c.hermite.qy, "hermite qy");
  require_same(g.hermite.qz, c.hermite.qz, "hermite qz");
  REQUIRE(g.levels.size() == c.levels.size());
  for (size_t l = 0; l < g.levels.size(); ++l) {
    const auto &a = g.levels[l], &b = c.levels[l];
    const std::string at = "level " + std::to_string(l) + " ";
    require_same(a.key, b.key, at + "key");
    require_same(a.code1, b.code1, at + "code1");
    require_same(a.code2, b.code2, at + "code2");
    require_same(a.mid1, b.mid1, at + "mid1");
    require_same(a.mid2, b.mid2, at + "mid2");
    require_same(a.safe, b.safe, at + "safe");
    require_same(a.fmin, b.fmin, at + "fmin");
    require_same(a.fmax, b.fmax, at + "fmax");
    require_same(a.qef, b.qef, at + "qef");
    require_same(a.err, b.err, at + "err");
    require_same(a.x, b.x, at + "x");
    require_same(a.y, b.y, at + "y");
    require_same(a.z, b.z, at + "z");
  }
}

// Runs both backends (the device one with windows of at most max_chunk_bytes, 0: the device's
// limit); returns the number of level-0 cells, and the device run's extra chunks in *chunks.
size_t compare(const Volume& v, float a1, float a2 = 0, bool interval = false, uint64_t max_chunk_bytes = 0,
               size_t* chunks = nullptr) {
  OctreeRequest req;
  req.keep_classify = true;
  req.field.alpha1 = a1, req.field.alpha2 = a2, req.field.interval = interval;
  for (int a = 0; a < 3; ++a) req.field.spacing[a] = v.spacing[a];
  BackendChoice cpu;
  cpu.requested = Backend::cpu;
  const OctreeResult want = run_octree(v, req, cpu);
  BackendChoice vk;
  vk.requested = Backend::vulkan;
  vk.poison_outputs = true;
  vk.max_chunk_bytes = max_chunk_bytes;
  const OctreeResult got = run_octree(v, req, vk);
  REQUIRE(vk.used == Backend::vulkan);
  if (chunks) *chunks = vk.chunks;
  require_equal(got, want);
  CHECK(want.levels.back().key.size() <= 1);  // reduced to the root
  return want.levels.at(0).key.size();
}

Volume crop(const Volume& v, std::array<int64_t, 3> lo, std::array<int64_t, 3> n) {
  Volume c = make_volume(n[0], n[1], n[2]);
  c.spacing = v.spacing;
  for (int64_t k = 0; k < n[2]; ++k)
    for (int64_t j = 0; j < n[1]; ++j)
      for (int64_t i = 0; i < n[0]; ++i) c.at(i, j, k) = v.at(lo[0] + i, lo[1] + j, lo[2] + k);
  return c;
}

}  // namespace

TEST_CASE("vulkan octree equals the CPU twins on the phantom at two sizes", "[vulkan][octree]") {
  if (!have_vulkan()) return;
  CHECK(compare(make_phantom(33), 0.f) > 100);
  CHECK(compare(make_phantom(65), 0.f) > 1000);
}

TEST_CASE("vulkan octree equals the CPU twins on the analytic volumes", "[vulkan][octree]") {
  if (!have_vulkan()) return;
  for (const AnalyticCase& c : analytic_catalogue(33)) {
    INFO(c.name);
    compare(c.volume, float(c.iso), float(c.iso2), c.interval);
  }
  // Anisotropic spacing and a non-cube grid.
  const AnalyticCase s = make_sphere(Grid{{29, 21, 37}, {1.0, 1.5, 0.75}}, 7.0);
  compare(s.volume, float(s.iso));
}

TEST_CASE("vulkan octree equals the CPU twins on random noise volumes", "[vulkan][octree]") {
  if (!have_vulkan()) return;
  const uint64_t seed = std::random_device{}();
  WARN("octree noise seed " << seed);
  INFO("octree noise seed " << seed);
  std::mt19937_64 rng(seed);
  const std::array<int64_t, 3> dims[] = {{17, 9, 33}, {2, 2, 2}, {31, 2, 5}, {40, 40, 20}};
  for (const auto& d : dims) {
    INFO("dims " << d[0] << "x" << d[1] << "x" << d[2]);
    const Volume v = make_smoothed_noise(rng(), d, 1.5);
    compare(v, 0.f);
    compare(v, -0.1f, 0.1f, true);
  }
  // Unsmoothed noise with exact ties on the isovalue.
  Volume v = make_volume(23, 19, 21);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (auto& s : v.data) s = (rng() % 5 == 0) ? 0.f : u(rng);
  compare(v, 0.f);
}

TEST_CASE("vulkan octree equals the CPU twins on real volumes (crops)", "[vulkan][octree]") {
  if (!have_vulkan()) return;
  const std::filesystem::path dir = std::filesystem::path(IVMESH_SHARED_DIR) / "data";
  struct Case {
    const char* file;
    float iso;
  };
  const Case cases[] = {{"ct_engine.nrrd", 80.5f}, {"ct_head_promed0051.nrrd", 300.5f},
                        {"mri_t1_colin27.nrrd", 60.5f}, {"hydrogen_orbital.nrrd", 0.001f},
                        {"frog_tissue_labels.nrrd", 0.5f}};
  int ran = 0;
  for (const auto& c : cases) {
    const auto path = dir / c.file;
    if (!std::filesystem::exists(path)) continue;
    INFO(c.file);
    const Volume v = read_volume(path.string());
    std::array<int64_t, 3> n, lo;
    for (int a = 0; a < 3; ++a) n[a] = std::min<int64_t>(v.dims[a], 48), lo[a] = (v.dims[a] - n[a]) / 2;
    compare(crop(v, lo, n), c.iso);
    ++ran;
  }
  if (ran == 0) WARN("no volumes in " << dir.string() << ": skipped");
}

// The split paths at CI sizes: a forced window of a few hundred KiB (lavapipe's is 128 MiB) makes
// every kernel run in chunks (classify slabs, Morton sub-cubes over code windows, hermite over z
// windows with halos, windowed scans and compacts, reduce_level over child windows, error_eq5
// over decimated views), and the arrays must still equal the CPU twins bit for bit.
TEST_CASE("vulkan octree in small forced windows equals the CPU twins", "[vulkan][octree]") {
  if (!have_vulkan()) return;
  size_t chunks = 0;
  // 101³ phantom: a sample plane is 40 KiB, so 256 KiB windows hold 6 planes (hermite needs 4).
  CHECK(compare(make_phantom(101), 0.f, 0, false, 256 << 10, &chunks) > 10000);
  CHECK(chunks > 500);
  const uint64_t seed = std::random_device{}();
  WARN("chunked octree noise seed " << seed);
  INFO("chunked octree noise seed " << seed);
  std::mt19937_64 rng(seed);
  // Rough noise: level 0 holds about a third of the cells, more than one 256 KiB window of uint32
  // (65,472 after alignment), so the scans and compacts split too.
  const Volume noise = make_smoothed_noise(rng(), {66, 64, 70}, 2.0);
  CHECK(compare(noise, 0.f, 0, false, 256 << 10, &chunks) > 70000);
  CHECK(chunks > 100);
  compare(noise, -0.1f, 0.1f, true, 256 << 10, &chunks);
  CHECK(chunks > 100);
  // A limit just above the minimum that is a multiple of no alignment, on a non-cube grid.
  const Volume odd = make_smoothed_noise(rng(), {23, 31, 27}, 1.5);
  compare(odd, 0.f, 0, false, 23 * 31 * 4 * 4 + 20, &chunks);
  CHECK(chunks > 100);
}

TEST_CASE("vulkan octree: a window too small for one cell is a device Error, auto falls back", "[vulkan][octree]") {
  if (!have_vulkan()) return;
  const Volume v = make_phantom(101);  // classify's 2 planes fit 100 KiB, hermite's 4 do not
  OctreeRequest req;
  BackendChoice vk;
  vk.requested = Backend::vulkan;
  vk.max_chunk_bytes = 100 << 10;
  try {
    run_octree(v, req, vk);
    FAIL("expected a device Error");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::device);
    CHECK(std::string(e.what()).find("sample planes") != std::string::npos);
  }
  BackendChoice cpu;
  cpu.requested = Backend::cpu;
  const OctreeResult want = run_octree(v, req, cpu);
  BackendChoice aut;
  aut.requested = Backend::automatic;
  aut.device = 0;  // an explicit device: auto uses lavapipe too
  aut.max_chunk_bytes = 100 << 10;
  const OctreeResult got = run_octree(v, req, aut);
  CHECK(aut.used == Backend::cpu);
  CHECK(aut.note.find("using the CPU path") != std::string::npos);
  require_equal(got, want);
}

TEST_CASE("vulkan octree: any forced window either equals the CPU twins or is a device Error", "[vulkan][octree]") {
  if (!have_vulkan()) return;
  const Volume v = make_phantom(21);
  OctreeRequest req;
  req.keep_classify = true;
  BackendChoice cpu;
  cpu.requested = Backend::cpu;
  const OctreeResult want = run_octree(v, req, cpu);
  int ran = 0;
  for (uint64_t limit : {uint64_t(1), uint64_t(16), uint64_t(3000), uint64_t(8000), uint64_t(9001), uint64_t(12000),
                         uint64_t(20000), uint64_t(33333), uint64_t(70000)}) {
    INFO("max_chunk_bytes " << limit);
    BackendChoice vk;
    vk.requested = Backend::vulkan;
    vk.poison_outputs = true;
    vk.max_chunk_bytes = limit;
    try {
      const OctreeResult got = run_octree(v, req, vk);
      require_equal(got, want);
      ++ran;
    } catch (const Error& e) {
      INFO(e.what());
      CHECK(e.kind() == ErrorKind::device);  // never an internal error from an oversized binding
    }
  }
  CHECK(ran >= 4);
}

TEST_CASE("vulkan octree with level arrays beyond maxStorageBufferRange", "[.slow][vulkan][octree]") {
  if (!have_vulkan()) return;
  // Rough 200³ noise: about 2.6 M level-0 cells, so the QEF sums (112 bytes a cell, ~290 MB) and
  // the slot arrays exceed lavapipe's 128 MiB window at its real limit, not only through the hook.
  const Volume v = make_smoothed_noise(12345, {200, 200, 200}, 2.0);
  size_t chunks = 0;
  const size_t n = compare(v, 0.f, 0, false, 0, &chunks);
  WARN(n << " level-0 cells, " << chunks << " extra chunks");
  CHECK(n * 112 > (size_t(128) << 20));
}
