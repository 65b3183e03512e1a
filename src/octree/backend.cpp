#include "octree/backend.hpp"
#include "octree/backend_internal.hpp"

#include <deque>
#include <limits>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "host/buffer.hpp"
#include "host/context.hpp"
#include "host/pipeline.hpp"
#include "host/recorder.hpp"
#include "octree/ref/compact.hpp"
#include "octree/ref/scan.hpp"

namespace ivmesh {

namespace {

using detail::k_poison;
constexpr uint64_t k_scan_items = 16;  // elements per invocation in shaders/scan.comp (ITEMS)

}  // namespace

namespace detail {

// Records a multi-level exclusive scan of `in` (n elements) into `out`, plus `carry` on every output
// (windows of a longer array continue the previous windows' total); returns the buffer whose
// element 0 will hold the total of these n. Scratch buffers stay in `scratch` until the submission ends.
const host::Buffer& record_scan(host::Context& ctx, host::Recorder& rec, const host::BufferRange& in,
                                const host::BufferRange& out, uint32_t n, std::deque<host::Buffer>& scratch,
                                bool poison, uint32_t carry) {
  if (n == 0) throw internal_error("vulkan: scan of an empty array");
  auto& pipe = ctx.pipeline("scan", 3, 12);
  const uint64_t block = k_scan_items * pipe.workgroup_size();
  const uint64_t groups = (uint64_t(n) + block - 1) / block;
  host::Buffer& sums = scratch.emplace_back(ctx, groups * 4, "scan block sums");
  if (poison) {
    rec.fill(out, k_poison);
    rec.fill(sums, k_poison);
  }
  const uint32_t p0[3] = {n, 0, carry};
  rec.dispatch(pipe, {in, out, &sums}, p0, groups * pipe.workgroup_size(), "scan");
  if (groups == 1) return sums;
  host::Buffer& scanned = scratch.emplace_back(ctx, groups * 4, "scanned block sums");
  const host::Buffer& top = record_scan(ctx, rec, &sums, &scanned, uint32_t(groups), scratch, poison);
  const uint32_t p1[3] = {n, 1, 0};
  rec.dispatch(pipe, {in, out, &scanned}, p1, groups * pipe.workgroup_size(), "scan");
  return top;
}

}  // namespace detail

namespace {
using detail::add_timings;
using detail::read_u32;
using detail::record_scan;

struct ClassifyPush {
  uint32_t nx, ny, ncells, interval;
  float alpha1, alpha2;
};
struct CompactPush {
  uint32_t n, base, interval, phase, out_base;
};

// The result arrays of classify for v's cells (none when v has no cell), to be filled.
ClassifyResult classify_arrays(const Volume& v, const ref::ClassifyParams& params) {
  ClassifyResult r;
  const size_t cells = ref::cell_count(v.dims[0], v.dims[1], v.dims[2]);
  if (cells == 0) return r;
  r.cells = {v.dims[0] - 1, v.dims[1] - 1, v.dims[2] - 1};
  r.code1.resize(cells);
  if (params.interval) r.code2.resize(cells);
  r.fmin.resize(cells);
  r.fmax.resize(cells);
  return r;
}

}  // namespace

ClassifyResult detail::classify_device(host::Context& ctx, const Volume& v, const ref::ClassifyParams& params,
                               BackendChoice& choice) {
  ClassifyResult r = classify_arrays(v, params);
  const int64_t nx = v.dims[0], ny = v.dims[1], nz = v.dims[2];
  if (r.code1.empty()) return r;

  // z-slabs of cells whose sample planes (cell planes + 1: one plane of overlap) fit one buffer.
  const uint64_t plane_bytes = uint64_t(nx) * uint64_t(ny) * 4;
  const uint64_t planes_fit = ctx.chunk_bytes() / plane_bytes;
  if (planes_fit < 2)
    throw device_error("vulkan: two sample planes of " + std::to_string(nx) + "x" + std::to_string(ny) +
                         " exceed the device's storage-buffer limit (" + std::to_string(ctx.chunk_bytes()) +
                         " bytes); use --backend cpu");
  const int64_t slab_planes = int64_t(planes_fit - 1);
  const uint64_t plane_cells = uint64_t(nx - 1) * uint64_t(ny - 1);
  const bool poison = choice.poison_outputs;
  auto& classify = ctx.pipeline("classify", 5, sizeof(ClassifyPush));
  auto& compact = ctx.pipeline("compact", 5, sizeof(CompactPush));
  host::Buffer dummy(ctx, 4, "an unused binding");
  std::vector<std::vector<uint32_t>> active_parts;

  for (int64_t k0 = 0; k0 < nz - 1; k0 += slab_planes) {
    const int64_t nk = std::min<int64_t>(slab_planes, nz - 1 - k0);
    const uint32_t n = uint32_t(plane_cells * uint64_t(nk));
    const uint64_t base = plane_cells * uint64_t(k0);
    ++choice.chunks;

    host::Buffer samples(ctx, plane_bytes * uint64_t(nk + 1), "volume samples");
    samples.upload(v.data.data() + size_t(plane_bytes / 4) * size_t(k0), plane_bytes * uint64_t(nk + 1));
    const uint64_t code_bytes = (uint64_t(n) + 3) & ~uint64_t(3);
    host::Buffer code1(ctx, code_bytes, "code1");
    host::Buffer code2 = params.interval ? host::Buffer(ctx, code_bytes, "code2") : host::Buffer();
    host::Buffer fmin(ctx, uint64_t(n) * 4, "fmin"), fmax(ctx, uint64_t(n) * 4, "fmax");
    host::Buffer flags(ctx, uint64_t(n) * 4, "active flags"), offsets(ctx, uint64_t(n) * 4, "scan offsets");
    const host::Buffer& c2 = params.interval ? code2 : dummy;

    // count and scan: classify, flag the active cells, scan the flags; the total stays on the device.
    std::deque<host::Buffer> scratch;
    host::Recorder rec(ctx);
    if (poison) {
      rec.fill(code1, k_poison);
      if (params.interval) rec.fill(code2, k_poison);
      rec.fill(fmin, k_poison);
      rec.fill(fmax, k_poison);
      rec.fill(flags, k_poison);
    }
    const ClassifyPush cp{uint32_t(nx), uint32_t(ny), n, params.interval ? 1u : 0u, params.alpha1, params.alpha2};
    rec.dispatch(classify, {&samples, &code1, &c2, &fmin, &fmax}, &cp, (uint64_t(n) + 3) / 4, "classify");
    const CompactPush flag_push{n, uint32_t(base), params.interval ? 1u : 0u, 0, 0};
    rec.dispatch(compact, {&code1, &c2, &flags, &dummy, &dummy}, &flag_push, n, "compact");
    const host::Buffer& total = record_scan(ctx, rec, &flags, &offsets, n, scratch, poison);
    rec.submit_and_wait("classify");
    add_timings(choice, rec);

    // then write: the output is sized by the count read back from the device.
    const uint32_t count = read_u32(total);
    if (count > n) throw device_error("vulkan: scan total " + std::to_string(count) + " exceeds " + std::to_string(n) + " cells");
    host::Buffer out(ctx, uint64_t(count) * 4, "active cell indices");
    host::Recorder rec2(ctx);
    if (poison) rec2.fill(out, k_poison);
    const CompactPush write_push{n, uint32_t(base), params.interval ? 1u : 0u, 1, 0};
    rec2.dispatch(compact, {&code1, &c2, &flags, &offsets, &out}, &write_push, n, "compact");
    rec2.submit_and_wait("compact");
    add_timings(choice, rec2);

    code1.download(r.code1.data() + base, n);
    if (params.interval) code2.download(r.code2.data() + base, n);
    fmin.download(r.fmin.data() + base, uint64_t(n) * 4);
    fmax.download(r.fmax.data() + base, uint64_t(n) * 4);
    auto& part = active_parts.emplace_back(count);
    out.download(part.data(), uint64_t(count) * 4);
  }
  size_t total = 0;
  for (const auto& p : active_parts) total += p.size();
  r.active.reserve(total);
  for (const auto& p : active_parts) r.active.insert(r.active.end(), p.begin(), p.end());
  return r;
}

ClassifyResult detail::classify_cpu(const Volume& v, const ref::ClassifyParams& params) {
  ClassifyResult r = classify_arrays(v, params);
  const int64_t nx = v.dims[0], ny = v.dims[1], nz = v.dims[2];
  if (r.code1.empty()) return r;
  const int slabs = thread_count();
  ref::classify(v.data, nx, ny, nz, params, r.code1, r.code2, r.fmin, r.fmax, slabs);
  r.active = ref::active_cells(r.code1, r.code2, params.interval, 0, slabs);
  return r;
}

ClassifyResult run_classify(const Volume& volume, const ref::ClassifyParams& params, BackendChoice& choice) {
  const size_t cells = ref::cell_count(volume.dims[0], volume.dims[1], volume.dims[2]);
  if (cells > std::numeric_limits<uint32_t>::max())
    throw resource_error("classify: " + std::to_string(cells) +
                         " cells exceed the 2^32-1 that uint32 cell indices can address");
  if (volume.data.size() < volume.size()) throw internal_error("classify: volume data shorter than its dims");
  ClassifyResult r;
  detail::run_backend(
      choice, [&](host::Context& ctx) { r = detail::classify_device(ctx, volume, params, choice); },
      [&] { r = detail::classify_cpu(volume, params); });
  return r;
}

uint32_t run_scan(std::span<const uint32_t> in, std::vector<uint32_t>& out, BackendChoice& choice) {
  if (in.size() > std::numeric_limits<uint32_t>::max())
    throw resource_error("scan: more than 2^32-1 elements");
  out.assign(in.size(), 0);
  uint32_t total_all = 0;
  detail::run_backend(
      choice,
      [&](host::Context& ctx) {
        // Chunks of at most one buffer each, scanned on the device; a chunk's carry-in is the sum
        // of the previous chunks' device totals, added on the host after download.
        const size_t chunk = size_t(ctx.chunk_bytes() / 4);
        uint32_t carry = 0;
        for (size_t b = 0; b < in.size(); b += chunk) {
          const uint32_t n = uint32_t(std::min(chunk, in.size() - b));
          ++choice.chunks;
          host::Buffer src(ctx, uint64_t(n) * 4, "scan input"), dst(ctx, uint64_t(n) * 4, "scan output");
          src.upload(in.data() + b, uint64_t(n) * 4);
          std::deque<host::Buffer> scratch;
          host::Recorder rec(ctx);
          const host::Buffer& total = record_scan(ctx, rec, &src, &dst, n, scratch, choice.poison_outputs);
          rec.submit_and_wait("scan");
          add_timings(choice, rec);
          dst.download(out.data() + b, uint64_t(n) * 4);
          if (carry)
            for (size_t i = b; i < b + n; ++i) out[i] += carry;
          carry += read_u32(total);
        }
        total_all = carry;
      },
      [&] { total_all = ref::scan(in, out, thread_count()); });
  return total_all;
}

}  // namespace ivmesh
