// Leaf selection's bottom-up merge (select_merge) on a Vulkan device against its CPU twin: every
// level's bytes bitwise equal, with outputs poisoned with 0xDEADBEEF and with forced small
// windows (chunk boundaries inside a plane and inside a word of 4 cells), and select_leaves' leaf levels equal on both backends. On lavapipe (forced through
// VK_DRIVER_FILES unless the environment names a driver); skips (WARN) without a Vulkan device.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "extract/mesher.hpp"
#include "extract/regular_minimizers.hpp"
#include "octree/leaf_selection.hpp"
#include "octree/sampler.hpp"
#include "octree/select_device.hpp"
#include "synth/analytic.hpp"
#include "synth/phantom.hpp"
#include "vulkan_env.hpp"

using namespace ivmesh;

namespace {

bool have_vulkan() { return test::have_vulkan("Vulkan leaf selection comparison"); }

struct Case {
  const Volume& volume;
  RegionSpec region;
  SelectionParams params;
};

// Blocked and merged cells above level 0, so a comparison is not of trivial bytes.
void require_mixed(const SelectMasks& m) {
  size_t blocked = 0, merged = 0;
  for (size_t l = 1; l < m.size(); ++l)
    for (uint8_t w : m[l]) ((w & ref::kSelBlocked) ? blocked : merged) += 1;
  INFO("blocked " << blocked << " merged " << merged);
  CHECK(blocked > 0);
  CHECK(merged > 0);
}

void require_same(const SelectMasks& got, const SelectMasks& want) {
  REQUIRE(got.size() == want.size());
  for (size_t l = 0; l < got.size(); ++l) {
    INFO("level " << l << ": " << got[l].size() << " vs " << want[l].size() << " cells");
    REQUIRE(got[l].size() == want[l].size());
    size_t first = got[l].size();
    for (size_t i = 0; i < got[l].size() && first == got[l].size(); ++i)
      if (got[l][i] != want[l][i]) first = i;
    INFO("first difference at " << first);
    CHECK(first == got[l].size());
  }
}

// Both backends' masks and leaf levels for one case; the device run's dispatches in *chunks.
void compare(const Case& c, uint64_t max_chunk_bytes = 0, size_t* chunks = nullptr) {
  const RegionSpec region = validate_region(c.region, c.volume);
  const FieldSampler sampler(c.volume, region);
  BackendChoice cpu;
  cpu.requested = Backend::cpu;
  const RegionOctree o = region_octree(c.volume, region, true, cpu);
  REQUIRE(o.ran);
  const SelectMergeInput in = select_merge_input(sampler, o.octree, c.params, o.out1_surface);
  const SelectMasks want = run_select_merge(in, cpu);
  require_mixed(want);
  BackendChoice vk;
  vk.requested = Backend::vulkan;
  vk.poison_outputs = true;
  vk.max_chunk_bytes = max_chunk_bytes;
  const SelectMasks got = run_select_merge(in, vk);
  REQUIRE(vk.used == Backend::vulkan);
  CHECK(vk.device_ms.count("select_merge") == 1);
  if (chunks) *chunks = vk.chunks;
  require_same(got, want);
  const LeafSelection a = select_leaves(sampler, o.octree, c.params, o.out1_surface, cpu);
  const LeafSelection b = select_leaves(sampler, o.octree, c.params, o.out1_surface, vk);
  CHECK(vk.used == Backend::vulkan);
  CHECK(a.levels == b.levels);
  CHECK(a.chosen == b.chosen);
}

SelectionParams tol(double t) {
  SelectionParams p;
  p.tol = t;
  return p;
}

}  // namespace

TEST_CASE("vulkan select_merge equals the CPU twin on the phantom, interior and interval", "[vulkan][selection]") {
  if (!have_vulkan()) return;
  const Volume v = make_phantom(65);
  RegionSpec interior;
  compare({v, interior, tol(MeshParams::kDefaultTol)});
  SelectionParams eq5 = tol(2);
  eq5.error = ErrorMeasure::eq5;
  compare({v, interior, eq5});
  RegionSpec interval;
  interval.mode = MeshMode::interval, interval.iso1 = -1.5, interval.iso2 = 1.5;
  compare({v, interval, tol(1)});
}

TEST_CASE("vulkan select_merge equals the CPU twin on analytic volumes, with size limits", "[vulkan][selection]") {
  if (!have_vulkan()) return;
  const AnalyticCase torus = make_torus(Grid{{45, 37, 29}, {1.0, 1.25, 1.5}}, 11.0, 4.0);
  RegionSpec r;
  r.iso1 = torus.iso;
  compare({torus.volume, r, tol(0.5)});
  SelectionParams sized = tol(1);
  sized.max_size = 4, sized.min_size = 2;
  sized.refine.push_back({Vec3(0, 0, 0), Vec3(20, 20, 20), 1.0});
  compare({torus.volume, r, sized});
}

TEST_CASE("vulkan select_merge in small forced windows equals the CPU twin", "[vulkan][selection]") {
  if (!have_vulkan()) return;
  // 65^3 cells: planes of 65x65 and 33x33 cells, so chunk boundaries fall inside words of 4 cells.
  const Volume v = make_phantom(66);
  size_t chunks = 0;
  compare({v, RegionSpec{}, tol(MeshParams::kDefaultTol)}, 20 << 10, &chunks);
  CHECK(chunks > 48);  // levels 0 and 1 in chunks of 2 and 1 planes
}

TEST_CASE("vulkan select_merge: a window smaller than one plane is a device Error, auto falls back",
          "[vulkan][selection]") {
  if (!have_vulkan()) return;
  const Volume v = make_phantom(65);
  const RegionSpec region = validate_region(RegionSpec{}, v);
  const FieldSampler sampler(v, region);
  BackendChoice cpu;
  cpu.requested = Backend::cpu;
  const RegionOctree o = region_octree(v, region, true, cpu);
  const SelectMergeInput in = select_merge_input(sampler, o.octree, tol(MeshParams::kDefaultTol), o.out1_surface);
  BackendChoice vk;
  vk.requested = Backend::vulkan;
  vk.max_chunk_bytes = 8 << 10;
  try {
    run_select_merge(in, vk);
    FAIL("expected a device Error");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::device);
    CHECK(std::string(e.what()).find("select_merge") != std::string::npos);
  }
  BackendChoice aut;
  aut.requested = Backend::automatic;
  aut.device = 0;  // an explicit device: auto uses lavapipe too
  aut.max_chunk_bytes = 8 << 10;
  const SelectMasks got = run_select_merge(in, aut);
  CHECK(aut.used == Backend::cpu);
  CHECK(aut.note.find("using the CPU path") != std::string::npos);
  require_same(got, run_select_merge(in, cpu));
}
