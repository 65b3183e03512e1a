// The Vulkan backend against the CPU twins, element by element with exact equality, on lavapipe
// (forced through VK_DRIVER_FILES unless the environment already names a driver). Device outputs
// are poisoned with 0xDEADBEEF before each dispatch, so an element no invocation wrote shows up.
// Skips (WARN) only when no Vulkan device exists at all.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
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
#include "octree/ref/classify.hpp"
#include "octree/ref/compact.hpp"
#include "octree/ref/scan.hpp"

using namespace ivmesh;

namespace {

bool have_vulkan() { return test::have_vulkan("Vulkan comparison"); }

BackendChoice vulkan_choice() {
  BackendChoice c;
  c.requested = Backend::vulkan;
  c.poison_outputs = true;
  return c;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

size_t first_difference(const std::vector<float>& a, const std::vector<float>& b) {
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(float)) != 0) return i;
  return std::min(a.size(), b.size());
}

void require_equal(const ClassifyResult& g, const ClassifyResult& c) {
  REQUIRE(g.cells == c.cells);
  CHECK(g.code1 == c.code1);
  CHECK(g.code2 == c.code2);
  INFO("first fmin difference at " << first_difference(g.fmin, c.fmin));
  CHECK(same_bits(g.fmin, c.fmin));
  INFO("first fmax difference at " << first_difference(g.fmax, c.fmax));
  CHECK(same_bits(g.fmax, c.fmax));
  CHECK(g.active.size() == c.active.size());
  CHECK(g.active == c.active);
}

// Classifies on both backends and compares; returns the Vulkan choice (for chunk counts etc.).
BackendChoice compare(const Volume& v, const ref::ClassifyParams& p, uint64_t max_chunk_bytes = 0) {
  BackendChoice cpu;
  cpu.requested = Backend::cpu;
  const ClassifyResult want = run_classify(v, p, cpu);
  BackendChoice vk = vulkan_choice();
  vk.max_chunk_bytes = max_chunk_bytes;
  const ClassifyResult got = run_classify(v, p, vk);
  REQUIRE(vk.used == Backend::vulkan);
  require_equal(got, want);
  return vk;
}

Volume sphere(int64_t nx, int64_t ny, int64_t nz, float r) {
  Volume v = make_volume(nx, ny, nz);
  for (int64_t k = 0; k < nz; ++k)
    for (int64_t j = 0; j < ny; ++j)
      for (int64_t i = 0; i < nx; ++i) {
        const float x = float(i) - 0.5f * float(nx - 1), y = float(j) - 0.5f * float(ny - 1),
                    z = float(k) - 0.5f * float(nz - 1);
        v.at(i, j, k) = std::sqrt(x * x + y * y + z * z) - r;
      }
  return v;
}

Volume noise(int64_t nx, int64_t ny, int64_t nz, std::mt19937& rng) {
  Volume v = make_volume(nx, ny, nz);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  const float ties[] = {-0.f, 0.f, 0.25f, -0.25f};
  for (auto& s : v.data) s = (rng() % 4 == 0) ? ties[rng() % 4] : u(rng);
  return v;
}

struct ForcedFailure {
  explicit ForcedFailure(const char* mode) { setenv("IVMESH_FORCE_DEVICE_FAILURE", mode, 1); }
  ~ForcedFailure() { unsetenv("IVMESH_FORCE_DEVICE_FAILURE"); }
};

}  // namespace

TEST_CASE("vulkan classify equals the CPU twin on a sphere SDF", "[vulkan]") {
  if (!have_vulkan()) return;
  const Volume v = sphere(41, 37, 45, 14.2f);
  compare(v, {0.f, 0.f, false});
  compare(v, {-3.f, 3.f, true});
  const auto vk = compare(v, {0.5f, 1e9f, true});
  CHECK(vk.chunks == 1);
  CHECK(vk.device_ms.count("classify") == 1);
}

TEST_CASE("vulkan classify equals the CPU twin on random noise and odd sizes", "[vulkan]") {
  if (!have_vulkan()) return;
  const unsigned seed = std::random_device{}();
  WARN("noise seed " << seed);
  INFO("noise seed " << seed);
  std::mt19937 rng(seed);
  const int64_t dims[][3] = {{17, 9, 33}, {2, 2, 2}, {2, 3, 2}, {31, 2, 5}, {64, 64, 17}, {5, 129, 3}};
  for (const auto& d : dims) {
    INFO("dims " << d[0] << "x" << d[1] << "x" << d[2]);
    const Volume v = noise(d[0], d[1], d[2], rng);
    compare(v, {0.f, 0.f, false});
    compare(v, {-0.25f, 0.25f, true});
  }
  // A random size too.
  std::uniform_int_distribution<int64_t> size(2, 40);
  const int64_t nx = size(rng), ny = size(rng), nz = size(rng);
  INFO("dims " << nx << "x" << ny << "x" << nz);
  compare(noise(nx, ny, nz, rng), {0.1f, 0.6f, true});
}

TEST_CASE("vulkan classify splits volumes into z-slabs at the buffer limit", "[vulkan]") {
  if (!have_vulkan()) return;
  const unsigned seed = std::random_device{}();
  INFO("noise seed " << seed);
  std::mt19937 rng(seed);
  // A small forced limit: 3 sample planes a buffer, so 2 cell planes a slab, 16 slabs.
  const Volume v = noise(17, 9, 33, rng);
  const auto vk = compare(v, {0.f, 0.f, true}, 17 * 9 * 4 * 3);
  CHECK(vk.chunks == 16);
  // An uneven split: 5 cell planes a slab, the last one short.
  CHECK(compare(v, {0.f, 0.f, false}, 17 * 9 * 4 * 6 + 8).chunks == 7);
  // Two planes must fit one buffer, else a device Error (auto would fall back).
  BackendChoice tiny = vulkan_choice();
  tiny.max_chunk_bytes = 17 * 9 * 4;
  CHECK_THROWS_AS(run_classify(v, {0.f, 0.f, false}, tiny), Error);
}

TEST_CASE("vulkan classify of a volume larger than maxStorageBufferRange", "[.slow][vulkan]") {
  if (!have_vulkan()) return;
  // 400x400x250 floats = 160 MB > lavapipe's 128 MiB: mostly constant, one sphere in the middle.
  Volume v = make_volume(400, 400, 250);
  std::fill(v.data.begin(), v.data.end(), 10.f);
  for (int64_t k = 100; k < 150; ++k)
    for (int64_t j = 175; j < 225; ++j)
      for (int64_t i = 175; i < 225; ++i)
        v.at(i, j, k) = std::sqrt(float((i - 200) * (i - 200) + (j - 200) * (j - 200) + (k - 125) * (k - 125))) - 20.f;
  const auto t0 = std::chrono::steady_clock::now();
  const auto vk = compare(v, {0.f, 0.f, false});
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WARN("400x400x250 (" << v.size() * 4 / 1000000 << " MB) in " << vk.chunks << " slabs, both backends "
                       << s << " s");
  CHECK(vk.chunks >= 2);
}

TEST_CASE("vulkan classify equals the CPU twin on a real volume", "[vulkan]") {
  if (!have_vulkan()) return;
  const std::string path = std::string(IVMESH_SHARED_DIR) + "/data/hydrogen_orbital.nrrd";
  if (!std::filesystem::exists(path)) {
    WARN("no " << path << ": skipping");
    return;
  }
  const Volume v = read_volume(path);
  float lo = v.data[0], hi = v.data[0];
  for (float s : v.data) lo = std::min(lo, s), hi = std::max(hi, s);
  const float mid = lo + 0.1f * (hi - lo);
  compare(v, {mid, mid, false});
  compare(v, {mid, lo + 0.5f * (hi - lo), true});
  compare(v, {v.data[v.size() / 2], v.data[v.size() / 2], true}, uint64_t(64) * 64 * 4 * 9);
}

TEST_CASE("vulkan scan equals the CPU twin, multi-level and chunked", "[vulkan]") {
  if (!have_vulkan()) return;
  const unsigned seed = std::random_device{}();
  INFO("seed " << seed);
  std::mt19937 rng(seed);
  for (size_t n : {size_t(1), size_t(1023), size_t(1024), size_t(1025), size_t(70000), size_t(1100000)}) {
    INFO("n " << n);
    std::vector<uint32_t> in(n);
    for (auto& x : in) x = n > 70000 ? uint32_t(rng() & 1) : uint32_t(rng());  // full range wraps
    std::vector<uint32_t> want(n), got;
    const uint32_t total = ref::scan(in, want, 1);
    BackendChoice vk = vulkan_choice();
    CHECK(run_scan(in, got, vk) == total);
    CHECK(got == want);
    if (n == 70000) {
      vk.max_chunk_bytes = 16384;  // 4096 elements a chunk
      CHECK(run_scan(in, got, vk) == total);
      CHECK(got == want);
      CHECK(vk.chunks == 18);
    }
  }
}

// auto falls back to the CPU path with the same arrays and a one-line note containing `text`.
void expect_cpu_fallback(const Volume& v, const ref::ClassifyParams& p, BackendChoice aut, const char* text,
                         const ClassifyResult& want) {
  aut.requested = Backend::automatic;
  const ClassifyResult got = run_classify(v, p, aut);
  CHECK(aut.used == Backend::cpu);
  INFO(aut.note);
  CHECK(aut.note.find(text) != std::string::npos);
  CHECK(aut.note.find("using the CPU path") != std::string::npos);
  CHECK(aut.note.find('\n') == std::string::npos);
  require_equal(got, want);
}

TEST_CASE("vulkan: forced device failures: an Error for vulkan, a one-line CPU fallback for auto, also when "
          "auto's probe child fails or dies",
          "[vulkan]") {
  if (!have_vulkan()) return;
  const Volume v = sphere(19, 21, 23, 7.5f);
  const ref::ClassifyParams p{0.f, 0.f, false};
  BackendChoice cpu;
  cpu.requested = Backend::cpu;
  const ClassifyResult want = run_classify(v, p, cpu);
  const std::pair<const char*, const char*> modes[] = {{"noloader", "cannot load the Vulkan loader"},
                                                       {"nodevice", "no Vulkan device"},
                                                       {"oom", "out of device memory"},
                                                       {"lost", "device lost"}};
  for (const auto& [mode, text] : modes) {
    INFO("IVMESH_FORCE_DEVICE_FAILURE=" << mode);
    ForcedFailure forced(mode);
    BackendChoice vk = vulkan_choice();
    try {
      run_classify(v, p, vk);
      FAIL("no error");
    } catch (const Error& e) {
      const std::string m = e.what();
      INFO(m);
      CHECK(e.kind() == ErrorKind::device);
      CHECK(m.find(text) != std::string::npos);
      CHECK(m.find('\n') == std::string::npos);
    }
    BackendChoice aut;
    aut.device = 0;  // lavapipe explicitly, so auto would otherwise use it
    expect_cpu_fallback(v, p, aut, text, want);
    // Plain auto (no device named) opens the context in a child first (host/probe.hpp): a failure
    // there comes back with its kind and one-line message.
    if (std::string(mode) == "noloader" || std::string(mode) == "nodevice") expect_cpu_fallback(v, p, {}, text, want);
  }
  {  // a driver that kills the process opening the device takes the probe's child only
    ForcedFailure forced("crash");
    expect_cpu_fallback(v, p, {}, "the driver crashed (signal 9)", want);
  }
  // After the forced failures the device works again.
  compare(v, p);
}

TEST_CASE("vulkan backend choice: auto skips CPU devices, --device and IVMESH_DEVICE choose", "[vulkan]") {
  if (!have_vulkan()) return;
  const auto devices = list_devices();
  bool only_cpu = true;
  for (const auto& d : devices) only_cpu = only_cpu && d.find("(CPU device)") != std::string::npos;
  const Volume v = sphere(9, 9, 9, 3.f);
  BackendChoice aut;
  run_classify(v, {0.f, 0.f, false}, aut);
  if (only_cpu) {
    CHECK(aut.used == Backend::cpu);
    CHECK(aut.note.find("no hardware GPU") != std::string::npos);
  } else {
    CHECK(aut.used == Backend::vulkan);
  }
  setenv("IVMESH_DEVICE", "0", 1);
  BackendChoice env;
  run_classify(v, {0.f, 0.f, false}, env);
  unsetenv("IVMESH_DEVICE");
  CHECK(env.used == Backend::vulkan);
  CHECK(env.note.empty());
  BackendChoice bad = vulkan_choice();
  bad.device = int(devices.size());
  CHECK_THROWS_WITH(run_classify(v, {0.f, 0.f, false}, bad), Catch::Contains("does not exist"));
  CHECK(parse_backend("auto") == Backend::automatic);
  CHECK_THROWS_AS(parse_backend("gpu"), Error);
}

TEST_CASE("vulkan classify timings: lavapipe vs the CPU twin", "[.bench][vulkan]") {
  if (!have_vulkan()) return;
  for (int64_t n : {129, 257}) {
    const Volume v = sphere(n, n, n, 0.35f * float(n));
    const size_t cells = ref::cell_count(n, n, n);
    std::vector<uint8_t> c1(cells), c2;
    std::vector<float> mn(cells), mx(cells);
    for (int threads : {1, 2}) {
      double best = 1e9;
      for (int rep = 0; rep < 3; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        ref::classify(v.data, n, n, n, {0.f, 0.f, false}, c1, c2, mn, mx, threads);
        best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      }
      WARN(n << "^3 ref::classify " << threads << " thread(s): " << best << " ms");
    }
    BackendChoice vk = vulkan_choice();
    vk.poison_outputs = false;
    run_classify(v, {0.f, 0.f, false}, vk);  // warm-up: pipelines
    vk.device_ms.clear();
    const auto t0 = std::chrono::steady_clock::now();
    run_classify(v, {0.f, 0.f, false}, vk);
    const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    WARN(n << "^3 vulkan (" << vk.device_name << "): classify kernel " << vk.device_ms["classify"]
           << " ms, compact " << vk.device_ms["compact"] << " ms, scan " << vk.device_ms["scan"]
           << " ms; whole run_classify with transfers " << wall << " ms");
  }
}
