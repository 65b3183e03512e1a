// run_octree: the backend choice and the CPU path (the twins in src/octree/ref/, split over
// thread_count() slabs; results do not depend on the split). The device path: octree_device.cpp.
#include <chrono>

#include "core/error.hpp"
#include "core/memory.hpp"
#include "core/parallel.hpp"
#include "octree/backend_internal.hpp"
#include "octree/octree.hpp"
#include "octree/octree_internal.hpp"
#include "octree/ref/compact.hpp"
#include "octree/ref/error_eq5.hpp"
#include "octree/ref/morton.hpp"
#include "octree/ref/qef_leaf.hpp"
#include "octree/ref/qef_solve.hpp"
#include "octree/ref/reduce_level.hpp"
#include "octree/ref/scan.hpp"
#include "core/stopwatch.hpp"

namespace ivmesh {

namespace {

// What only the reduction to the next level reads.
void drop_sums(OctreeLevel& L) {
  L.qef = {}, L.fmin = {}, L.fmax = {}, L.err = {};
}

void octree_cpu(const Volume& v, const OctreeRequest& req, OctreeResult& r) {
  const int slabs = thread_count();
  const auto& fp = req.field;
  auto t0 = std::chrono::steady_clock::now();
  const int64_t nx = v.dims[0], ny = v.dims[1], nz = v.dims[2];
  OctreeLevel& L0 = r.levels.emplace_back();
  const ref::ClassifyParams cp{fp.alpha1, fp.alpha2, fp.interval};
  if (req.keep_classify) {
    r.classify = detail::classify_cpu(v, cp);
    L0.key = ref::morton_keys(r.classify.code1, r.classify.code2, fp.interval, nx - 1, ny - 1, nz - 1, slabs);
  } else {
    L0.key = ref::morton_keys_from_samples(v.data, nx, ny, nz, cp, slabs);
  }
  r.host_ms["classify"] = ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  const size_t n = L0.key.size();
  // resize_huge throughout: the zero-fill of fresh arrays runs on one thread, and its page faults
  // (not the kernels) were what kept two threads from scaling.
  for (auto* a : {&L0.code1, &L0.code2}) resize_huge(*a, n);
  resize_huge(L0.fmin, n), resize_huge(L0.fmax, n);
  auto& H = r.hermite;
  resize_huge(H.ecount, n), resize_huge(H.eoff, n);
  ref::hermite_cells(v.data, nx, ny, fp, L0.key, L0.code1, L0.code2, L0.fmin, L0.fmax, H.ecount, slabs);
  const uint32_t slots = ref::scan(H.ecount, H.eoff, slabs);
  for (auto* a : {&H.px, &H.py, &H.pz, &H.qx, &H.qy, &H.qz}) resize_huge(*a, slots);
  ref::hermite(v.data, nx, ny, nz, fp, L0.key, L0.code1, L0.code2, H.eoff, H.px, H.py, H.pz, H.qx, H.qy, H.qz, slabs);
  resize_huge(L0.qef, n * ref::kQefStride);
  ref::qef_leaf(H.eoff, H.ecount, H.px, H.py, H.pz, H.qx, H.qy, H.qz, fp, L0.qef, slabs);
  if (!req.keep_scratch) H = OctreeHermite{};
  resize_huge(L0.err, n);
  for (auto* a : {&L0.x, &L0.y, &L0.z}) resize_huge(*a, n);
  ref::qef_solve(L0.qef, 1.0, fp, L0.x, L0.y, L0.z, slabs);
  r.host_ms["level0"] = ms_since(t0);
  if (!req.all_levels) return;

  t0 = std::chrono::steady_clock::now();
  const int top = ref::octree_levels(nx - 1, ny - 1, nz - 1);
  for (int l = 0; l < top && !r.levels.back().key.empty(); ++l) {
    const OctreeLevel& c = r.levels[size_t(l)];
    const size_t nc = c.key.size();
    std::vector<uint32_t> heads, offsets;
    resize_huge(heads, nc), resize_huge(offsets, nc);
    ref::reduce_heads(c.key, heads, slabs);
    const uint32_t np = ref::scan(heads, offsets, slabs);
    std::vector<uint32_t> starts;
    resize_huge(starts, np);
    ref::compact(heads, offsets, 0, starts, slabs);
    OctreeLevel P;
    P.level = l + 1;
    for (auto* a : {&P.key, &P.code1, &P.code2, &P.mid1, &P.mid2, &P.safe}) resize_huge(*a, np);
    resize_huge(P.fmin, np), resize_huge(P.fmax, np), resize_huge(P.qef, size_t(np) * ref::kQefStride);
    std::vector<double> errc;
    resize_huge(errc, np);
    ref::reduce_level({c.key, c.code1, c.code2, c.fmin, c.fmax, c.qef, c.err}, starts, double(int64_t(1) << l), fp,
                      {P.key, P.code1, P.code2, P.mid1, P.mid2, P.safe, P.fmin, P.fmax, P.qef, errc}, slabs);
    resize_huge(P.err, np);
    ref::error_eq5(v.data, nx, ny, nz, l + 1, P.key, errc, P.err, slabs);
    for (auto* a : {&P.x, &P.y, &P.z}) resize_huge(*a, np);
    ref::qef_solve(P.qef, double(int64_t(1) << (l + 1)), fp, P.x, P.y, P.z, slabs);
    r.levels.push_back(std::move(P));
    if (l == 0 && !req.keep_scratch) drop_sums(r.levels[0]);
  }
  r.host_ms["levels"] = ms_since(t0);
}

}  // namespace

OctreeResult run_octree(const Volume& volume, const OctreeRequest& request, BackendChoice& choice) {
  for (int a = 0; a < 3; ++a)
    if (volume.dims[a] < 2) throw usage_error("octree: the volume needs at least 2 samples along each axis");
  for (int a = 0; a < 3; ++a)
    if (volume.dims[a] - 1 > int64_t(ref::kMortonMaxCells))
      throw resource_error("octree: " + std::to_string(volume.dims[a]) +
                           " samples along an axis exceed the 1025 that 10-bit Morton keys address");
  if (volume.data.size() < volume.size()) throw internal_error("octree: volume data shorter than its dims");
  OctreeResult r;
  r.cells = {volume.dims[0] - 1, volume.dims[1] - 1, volume.dims[2] - 1};
  detail::run_backend(
      choice,
      [&](host::Context& ctx) {
        r = OctreeResult{};
        r.cells = {volume.dims[0] - 1, volume.dims[1] - 1, volume.dims[2] - 1};
        detail::octree_device(ctx, volume, request, choice, r);
      },
      [&] {
        r = OctreeResult{};
        r.cells = {volume.dims[0] - 1, volume.dims[1] - 1, volume.dims[2] - 1};
        octree_cpu(volume, request, r);
      });
  if (!request.keep_scratch) {  // the device path downloads everything
    r.hermite = OctreeHermite{};
    if (r.levels.size() > 1) drop_sums(r.levels[0]);
  }
  return r;
}

}  // namespace ivmesh
