#include "preprocess/filters.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "device/device_chunks.hpp"
#include "device/device_internal.hpp"
#include "host/buffer.hpp"
#include "host/context.hpp"
#include "host/pipeline.hpp"
#include "host/recorder.hpp"
#include "preprocess/ref/bilateral.hpp"
#include "preprocess/ref/diffusion.hpp"

namespace ivmesh {
namespace {

// The push constants of both filter shaders (diffusion.comp stops before ntaps).
struct FilterPush {
  uint32_t nx, ny, nz, n, first, in_base, out_base;
  float coefficient;
  uint32_t ntaps;
};

void check_dims(const Volume& v, const char* what) {
  if (v.dims[0] < 1 || v.dims[1] < 1 || v.dims[2] < 1 || v.data.size() != v.size())
    throw internal_error(std::string(what) + ": volume and samples disagree");
}

host::Buffer float_buffer(host::Context& ctx, size_t n, const std::string& label) {
  if (n >= std::numeric_limits<uint32_t>::max())
    throw device_error("vulkan: the filters address samples with 32-bit indices (" + std::to_string(n) +
                       " here); use --backend cpu");
  const uint64_t b = std::max<uint64_t>(uint64_t(n) * 4, 16);
  if (b > ctx.max_allocation_bytes())
    throw device_error("vulkan: " + label + " needs " + std::to_string(b) + " bytes, more than one allocation may hold (" +
                       std::to_string(ctx.max_allocation_bytes()) + ") on " + ctx.info.name + "; use --backend cpu");
  return host::Buffer(ctx, b, label);
}

// Records one pass of `kernel` from `in` to `out` over z-slabs that fit one window with `halo`
// planes each side; `extra` binds between them (bilateral's taps) when given.
void record_pass(host::Context& ctx, host::Recorder& rec, const Volume& v, uint32_t halo, const std::string& kernel,
                 const host::Buffer& in, const host::Buffer* extra, const host::Buffer& out, FilterPush push,
                 BackendChoice& choice) {
  const uint64_t plane = uint64_t(v.dims[0]) * uint64_t(v.dims[1]);
  const uint64_t c = ctx.chunk_bytes(), room = c > ctx.offset_alignment() ? c - ctx.offset_alignment() : 0;
  auto& pipe = ctx.pipeline(kernel, extra ? 3 : 2, sizeof(FilterPush));
  push.nx = uint32_t(v.dims[0]), push.ny = uint32_t(v.dims[1]), push.nz = uint32_t(v.dims[2]);
  for (const detail::PlaneSlab& s : detail::plan_slabs(push.nz, halo, room / (plane * 4), kernel)) {
    const host::BufferRange iw = in.window(s.zlo * plane, s.zhi * plane, 4);
    const host::BufferRange ow = out.window(s.z0 * plane, s.z1 * plane, 4);
    push.n = uint32_t((s.z1 - s.z0) * plane), push.first = uint32_t(s.z0 * plane);
    push.in_base = uint32_t(iw.base), push.out_base = uint32_t(ow.base);
    if (extra) rec.dispatch(pipe, {iw, extra, ow}, &push, push.n, kernel);
    else rec.dispatch(pipe, {iw, ow}, &push, push.n, kernel);
    ++choice.chunks;
  }
}

std::vector<float> bilateral_device(host::Context& ctx, const Volume& v, const std::vector<ref::BilateralTap>& taps,
                                    float rc, BackendChoice& choice) {
  host::Buffer in = float_buffer(ctx, v.size(), "bilateral input"), out = float_buffer(ctx, v.size(), "bilateral output");
  host::Buffer table(ctx, taps.size() * sizeof(ref::BilateralTap), "bilateral taps");
  in.upload(v.data.data(), v.size() * 4);
  table.upload(taps.data(), taps.size() * sizeof(ref::BilateralTap));
  host::Recorder rec(ctx);
  if (choice.poison_outputs) rec.fill(out, detail::k_poison);
  FilterPush push{};
  push.coefficient = rc, push.ntaps = uint32_t(taps.size());
  const auto r = uint32_t(std::max({std::abs(taps.front().dz), std::abs(taps.back().dz)}));
  record_pass(ctx, rec, v, r, "bilateral", in, &table, out, push, choice);
  rec.submit_and_wait("bilateral");
  detail::add_timings(choice, rec);
  std::vector<float> result(v.size());
  out.download(result.data(), v.size() * 4);
  return result;
}

std::vector<float> diffusion_device(host::Context& ctx, const Volume& v, int iterations, float c, BackendChoice& choice) {
  host::Buffer a = float_buffer(ctx, v.size(), "diffusion samples"), b = float_buffer(ctx, v.size(), "diffusion samples");
  a.upload(v.data.data(), v.size() * 4);
  host::Recorder rec(ctx);
  if (choice.poison_outputs) rec.fill(b, detail::k_poison);
  FilterPush push{};
  push.coefficient = c;
  host::Buffer *from = &a, *to = &b;
  for (int i = 0; i < iterations; ++i) {
    record_pass(ctx, rec, v, 1, "diffusion", *from, nullptr, *to, push, choice);
    std::swap(from, to);
  }
  rec.submit_and_wait("diffusion");
  detail::add_timings(choice, rec);
  std::vector<float> result(v.size());
  from->download(result.data(), v.size() * 4);
  return result;
}

}  // namespace

std::vector<float> run_bilateral(const Volume& v, double sigma_s, double sigma_r, BackendChoice& choice) {
  check_dims(v, "bilateral");
  if (!(sigma_s > 0) || !(sigma_r > 0)) throw internal_error("bilateral: sigmas must be positive");
  const std::vector<ref::BilateralTap> taps = ref::bilateral_taps(sigma_s);
  const float rc = ref::bilateral_range_coefficient(sigma_r);
  std::vector<float> out;
  detail::run_backend(
      choice, [&](host::Context& ctx) { out = bilateral_device(ctx, v, taps, rc, choice); },
      [&] {
        out.resize(v.size());
        ref::bilateral(v.data, v.dims[0], v.dims[1], v.dims[2], taps, rc, out, thread_count());
      });
  return out;
}

std::vector<float> run_diffusion(const Volume& v, int iterations, double k, BackendChoice& choice) {
  check_dims(v, "diffusion");
  if (iterations < 1 || !(k > 0)) throw internal_error("diffusion: iterations and K must be positive");
  const float c = ref::diffusion_coefficient(k);
  std::vector<float> out;
  detail::run_backend(
      choice, [&](host::Context& ctx) { out = diffusion_device(ctx, v, iterations, c, choice); },
      [&] {
        std::vector<float> cur = v.data, next(v.size());
        for (int i = 0; i < iterations; ++i) {
          ref::diffusion_step(cur, v.dims[0], v.dims[1], v.dims[2], c, next, thread_count());
          std::swap(cur, next);
        }
        out = std::move(cur);
      });
  return out;
}

}  // namespace ivmesh
