#include "octree/select_device.hpp"

#include <algorithm>
#include <deque>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "host/buffer.hpp"
#include "host/context.hpp"
#include "host/pipeline.hpp"
#include "host/recorder.hpp"
#include "device/device_internal.hpp"

namespace ivmesh {
namespace {

using detail::k_poison;

struct SelectPush {
  uint32_t manifold[8];
  uint32_t nvx, nvy, nvz, dx, dy, cx, cy, s, phase, out1_surface, below_min, cells, n, first, in_base, flag_base,
      out_base;
};

uint64_t level_cells(const ref::SelectParams& p, int m) {
  return uint64_t(ref::select_cells(p.nv[0], m)) * ref::select_cells(p.nv[1], m) * ref::select_cells(p.nv[2], m);
}

SelectMasks select_cpu(const SelectMergeInput& in) {
  const int slabs = thread_count();
  SelectMasks out(size_t(in.top + 1));
  for (int m = 0; m <= in.top; ++m) {
    out[size_t(m)].resize(size_t(level_cells(in.params, m)));
    if (m == 0) ref::select_level0(in.states, in.params, out[0], slabs);
    else ref::select_merge(out[size_t(m - 1)], in.flags[size_t(m)], m, in.below_min[size_t(m)] != 0, in.params,
                           out[size_t(m)], slabs);
  }
  return out;
}

// A device buffer of whole words holding `bytes` (the kernel reads byte arrays 4 to a word).
host::Buffer word_buffer(host::Context& ctx, uint64_t bytes, const std::string& label) {
  const uint64_t b = std::max<uint64_t>((bytes + 3) & ~uint64_t(3), 16);
  if (b > ctx.max_allocation_bytes())
    throw device_error("vulkan: " + label + " needs " + std::to_string(b) + " bytes, more than one allocation may hold (" +
                       std::to_string(ctx.max_allocation_bytes()) + ") on " + ctx.info.name + "; use --backend cpu");
  return host::Buffer(ctx, b, label);
}

// z planes of level-m cells per chunk so that every window fits one storage buffer (a window may
// start one alignment early and end on a whole word). A chunk of `per` planes is a range of whole
// output words, so its cells reach into at most per + 1 planes: as many flags bytes, phase 0 one
// sample plane more, phase 1 two child planes each.
uint32_t planes_per_chunk(const host::Context& ctx, int m, uint64_t cell_plane, uint64_t in_plane) {
  const uint64_t budget = ctx.chunk_bytes() > ctx.offset_alignment() + 8 ? ctx.chunk_bytes() - ctx.offset_alignment() - 8 : 0;
  uint64_t k = budget / cell_plane;  // (per + 1) planes of flags bytes, more than the output's
  if (m == 0) k = std::min(k, budget / in_plane > 0 ? budget / in_plane - 1 : 0);
  else k = std::min(k, budget / (2 * in_plane));
  if (k < 2)
    throw device_error("vulkan: one storage-buffer window (" + std::to_string(ctx.chunk_bytes()) +
                       " bytes) holds too few planes of select_merge's level " + std::to_string(m) + "; use --backend cpu");
  return uint32_t(std::min<uint64_t>(k - 1, std::numeric_limits<uint32_t>::max()));
}

// Records level m's dispatches (phase 0 for m = 0) from `src` (sample states or the child bytes).
void record_level(host::Context& ctx, host::Recorder& rec, const SelectMergeInput& in, int m, const host::Buffer& src,
                  const host::Buffer& flags, const host::Buffer& out, BackendChoice& choice) {
  const ref::SelectParams& p = in.params;
  const uint32_t dx = ref::select_cells(p.nv[0], m), dy = ref::select_cells(p.nv[1], m), dz = ref::select_cells(p.nv[2], m);
  const uint32_t cx = m == 0 ? p.nv[0] + 3 : ref::select_cells(p.nv[0], m - 1);
  const uint32_t cy = m == 0 ? p.nv[1] + 3 : ref::select_cells(p.nv[1], m - 1);
  const uint32_t cz = m == 0 ? p.nv[2] + 3 : ref::select_cells(p.nv[2], m - 1);
  const uint64_t plane = uint64_t(dx) * dy, in_plane = uint64_t(cx) * cy, cells = plane * dz;
  const uint32_t per = planes_per_chunk(ctx, m, plane, in_plane);
  auto& pipe = ctx.pipeline("select_merge", 3, sizeof(SelectPush));
  SelectPush sp{};
  std::copy(p.manifold.begin(), p.manifold.end(), sp.manifold);
  sp.nvx = p.nv[0], sp.nvy = p.nv[1], sp.nvz = p.nv[2], sp.dx = dx, sp.dy = dy, sp.cx = cx, sp.cy = cy;
  sp.s = 1u << m, sp.phase = m == 0 ? 0 : 1, sp.out1_surface = p.out1_surface;
  sp.below_min = m > 0 && in.below_min[size_t(m)] ? 1 : 0;
  sp.cells = uint32_t(cells);
  for (uint32_t k0 = 0; k0 < dz; k0 += per) {
    const uint32_t k1 = std::min(dz, k0 + per);
    // Words [w0, w1): the chunk's cells [c0, c1), in planes z0 … z1 (a word may straddle planes).
    const uint64_t w0 = k0 * plane / 4, w1 = k1 == dz ? (cells + 3) / 4 : k1 * plane / 4;
    if (w1 <= w0) continue;
    const uint64_t c0 = 4 * w0, c1 = std::min(cells, 4 * w1), z0 = c0 / plane, z1 = (c1 - 1) / plane;
    const host::BufferRange w = out.window(w0, w1, 4);
    // phase 0 reads sample planes z0+1 … z1+2; phase 1 child planes 2·z0 … 2·z1+1 (within the grid)
    const host::BufferRange s = m == 0 ? src.window((z0 + 1) * in_plane, ((z1 + 3) * in_plane + 3) & ~uint64_t(3), 1)
                                       : src.window(2 * z0 * in_plane, (std::min<uint64_t>(2 * z1 + 2, cz) * in_plane + 3) & ~uint64_t(3), 1);
    const host::BufferRange f = m == 0 ? host::BufferRange(&flags) : flags.window(c0, (c1 + 3) & ~uint64_t(3), 1);
    sp.n = uint32_t(w1 - w0), sp.first = uint32_t(w0);
    sp.in_base = uint32_t(s.base), sp.flag_base = uint32_t(f.base), sp.out_base = uint32_t(w.base);
    rec.dispatch(pipe, {s, f, w}, &sp, sp.n, "select_merge");
    ++choice.chunks;
  }
}

SelectMasks select_device(host::Context& ctx, const SelectMergeInput& in, BackendChoice& choice) {
  if (in.states.size() > std::numeric_limits<uint32_t>::max() - 8)
    throw device_error("vulkan: select_merge addresses sample states with 32-bit indices (" +
                       std::to_string(in.states.size()) + " here); use --backend cpu");
  host::Buffer states = word_buffer(ctx, in.states.size(), "sample states");
  states.upload(in.states.data(), in.states.size());
  std::deque<host::Buffer> flags, words;
  flags.emplace_back(ctx, 16, "an unused binding");
  for (int m = 1; m <= in.top; ++m) {
    flags.push_back(word_buffer(ctx, in.flags[size_t(m)].size(), "selection flags"));
    flags.back().upload(in.flags[size_t(m)].data(), in.flags[size_t(m)].size());
  }
  for (int m = 0; m <= in.top; ++m) words.push_back(word_buffer(ctx, level_cells(in.params, m), "selection masks"));
  host::Recorder rec(ctx);
  if (choice.poison_outputs)
    for (auto& w : words) rec.fill(w, k_poison);
  for (int m = 0; m <= in.top; ++m)
    record_level(ctx, rec, in, m, m == 0 ? states : words[size_t(m - 1)], flags[size_t(m)], words[size_t(m)], choice);
  rec.submit_and_wait("select_merge");
  detail::add_timings(choice, rec);
  SelectMasks out(size_t(in.top + 1));
  for (int m = 0; m <= in.top; ++m) {
    out[size_t(m)].resize(size_t(level_cells(in.params, m)));
    words[size_t(m)].download(out[size_t(m)].data(), out[size_t(m)].size());
  }
  return out;
}

}  // namespace

SelectMasks run_select_merge(const SelectMergeInput& in, BackendChoice& choice) {
  if (in.flags.size() != size_t(in.top + 1) || in.below_min.size() != size_t(in.top + 1))
    throw internal_error("select_merge: flags or below_min not one per level");
  if (in.states.size() != size_t(in.params.nv[0] + 3) * (in.params.nv[1] + 3) * (in.params.nv[2] + 3))
    throw internal_error("select_merge: sample states do not match the cells");
  if (level_cells(in.params, 0) == 0) return SelectMasks(size_t(in.top + 1));
  SelectMasks out;
  detail::run_backend(
      choice, [&](host::Context& ctx) { out = select_device(ctx, in, choice); }, [&] { out = select_cpu(in); });
  return out;
}

}  // namespace ivmesh
