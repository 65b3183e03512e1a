// The device path of run_octree: the kernels of shaders/ in the order of octree.cpp's CPU path,
// one command buffer per step. Every output size comes from a count or scan total read back from
// the device (never from the CPU result). With BackendChoice::poison_outputs every output buffer is
// filled with 0xDEADBEEF first, so an element that no invocation writes shows up as a difference.
#include <algorithm>
#include <chrono>
#include <deque>

#include "core/error.hpp"
#include "host/buffer.hpp"
#include "host/context.hpp"
#include "host/pipeline.hpp"
#include "host/recorder.hpp"
#include "octree/octree_internal.hpp"
#include "octree/ref/morton.hpp"
#include "octree/ref/qef_leaf.hpp"

namespace ivmesh::detail {

namespace {

constexpr uint32_t k_poison = 0xDEADBEEFu;

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct MortonPush {
  uint32_t cx, cy, cz, base, n, interval;
};
struct CompactPush {
  uint32_t n, base, interval, phase;
};
struct HermitePush {
  double sx, sy, sz;
  float alpha1, alpha2;
  uint32_t nx, ny, nz, n, interval, phase;
};
struct QefLeafPush {
  double sx, sy, sz;
  uint32_t n, pad;
};
struct QefSolvePush {
  double sx, sy, sz, size;
  uint32_t n, pad;
};
struct ReducePush {
  double sx, sy, sz, child_size;
  uint32_t n, np, interval, phase;
};
struct ErrorPush {
  uint32_t nx, ny, nz, n, level;
};

class Device {
 public:
  Device(host::Context& ctx, BackendChoice& choice) : ctx_(ctx), choice_(choice) {}

  // A buffer of `bytes` (at least 16: Vulkan has no empty buffers), within one descriptor's range.
  host::Buffer buffer(uint64_t bytes, const std::string& label) {
    if (bytes > ctx_.chunk_bytes())
      throw device_error("vulkan: " + label + " needs " + std::to_string(bytes) + " bytes, more than one storage buffer (" +
                         std::to_string(ctx_.chunk_bytes()) + ") on " + ctx_.info.name + "; use --backend cpu");
    return host::Buffer(ctx_, std::max<uint64_t>(bytes, 16), label);
  }
  template <class T>
  host::Buffer upload(const T* data, size_t n, const std::string& label) {
    host::Buffer b = buffer(uint64_t(n) * sizeof(T), label);
    if (n) b.upload(data, uint64_t(n) * sizeof(T));
    return b;
  }
  template <class T>
  void download(const host::Buffer& b, std::vector<T>& out, size_t n) {
    out.resize(n);
    if (n) b.download(out.data(), uint64_t(n) * sizeof(T));
  }
  void poison(host::Recorder& rec, std::initializer_list<host::Buffer*> bs) {
    if (choice_.poison_outputs)
      for (auto* b : bs) rec.fill(*b, k_poison);
  }
  void submit(host::Recorder& rec, const std::string& what) {
    rec.submit_and_wait(what);
    add_timings(choice_, rec);
  }
  // Exclusive scan of n uint32 on the device; returns the total read back.
  uint32_t scan(const host::Buffer& in, host::Buffer& out, uint32_t n, const std::string& what) {
    if (n == 0) return 0;
    std::deque<host::Buffer> scratch;
    host::Recorder rec(ctx_);
    const host::Buffer& total = record_scan(ctx_, rec, in, out, n, scratch, choice_.poison_outputs);
    submit(rec, what);
    return read_u32(total);
  }
  // out[offsets[i]] = base + i for flagged i (compact.comp phase 1); out has `count` elements.
  host::Buffer compact(const host::Buffer& flags, const host::Buffer& offsets, uint32_t n, uint32_t base,
                       uint32_t count, const std::string& label) {
    host::Buffer out = buffer(uint64_t(count) * 4, label);
    if (count == 0) return out;
    host::Recorder rec(ctx_);
    poison(rec, {&out});
    const CompactPush cp{n, base, 0, 1};
    rec.dispatch(ctx_.pipeline("compact", 5, sizeof(CompactPush)), {&dummy(), &dummy(), &flags, &offsets, &out}, &cp, n,
                 "compact");
    submit(rec, "compact");
    return out;
  }
  const host::Buffer& dummy() {
    if (!dummy_.handle()) dummy_ = host::Buffer(ctx_, 16, "an unused binding");
    return dummy_;
  }
  host::Context& ctx() { return ctx_; }

 private:
  host::Context& ctx_;
  BackendChoice& choice_;
  host::Buffer dummy_;
};

// The device arrays of one level (what the next reduction reads).
struct DeviceLevel {
  host::Buffer key, code1, code2, fmin, fmax, qef, err;
  uint32_t n = 0;
};

// Level-0 keys: Morton codes enumerated in aligned sub-cubes of at most 2^24 codes (skipping
// sub-cubes outside the cells), each flagged, scanned and compacted on the device.
std::vector<uint32_t> morton_keys_device(Device& d, const ClassifyResult& cl, bool interval) {
  const uint32_t cx = uint32_t(cl.cells[0]), cy = uint32_t(cl.cells[1]), cz = uint32_t(cl.cells[2]);
  const int levels = ref::octree_levels(cx, cy, cz);
  const uint64_t cube = uint64_t(1) << (3 * levels);
  int sub = levels;  // sub-cube edge 2^sub
  while (sub > 0 && ((uint64_t(1) << (3 * sub)) > (uint64_t(1) << 24) ||
                     (uint64_t(1) << (3 * sub)) * 4 > d.ctx().chunk_bytes()))
    --sub;
  const uint64_t chunk = uint64_t(1) << (3 * sub);
  const size_t cells = cl.code1.size();
  host::Buffer code1 = d.upload(cl.code1.data(), cells, "code1");
  host::Buffer code2 = interval ? d.upload(cl.code2.data(), cells, "code2") : host::Buffer();
  const host::Buffer& c2 = interval ? code2 : d.dummy();
  auto& pipe = d.ctx().pipeline("morton", 3, sizeof(MortonPush));
  std::vector<uint32_t> keys;
  host::Buffer flags = d.buffer(chunk * 4, "Morton flags"), offsets = d.buffer(chunk * 4, "Morton offsets");
  for (uint64_t base = 0; base < cube; base += chunk) {
    uint32_t i, j, k;
    ref::morton_decode(uint32_t(base), i, j, k);
    if (i >= cx || j >= cy || k >= cz) continue;  // the whole sub-cube lies outside the cells
    host::Recorder rec(d.ctx());
    d.poison(rec, {&flags});
    const MortonPush mp{cx, cy, cz, uint32_t(base), uint32_t(chunk), interval ? 1u : 0u};
    rec.dispatch(pipe, {&code1, &c2, &flags}, &mp, chunk, "morton");
    d.submit(rec, "morton");
    const uint32_t count = d.scan(flags, offsets, uint32_t(chunk), "morton scan");
    if (count > chunk) throw device_error("vulkan: Morton scan total exceeds its range");
    host::Buffer out = d.compact(flags, offsets, uint32_t(chunk), uint32_t(base), count, "level-0 keys");
    std::vector<uint32_t> part;
    d.download(out, part, count);
    keys.insert(keys.end(), part.begin(), part.end());
  }
  return keys;
}

}  // namespace

void octree_device(host::Context& ctx, const Volume& v, const OctreeRequest& req, BackendChoice& choice,
                   OctreeResult& r) {
  if (!ctx.has_float64)
    throw device_error("vulkan: " + ctx.info.name + " lacks shaderFloat64, which the octree kernels need");
  Device d(ctx, choice);
  const auto& fp = req.field;
  const uint32_t interval = fp.interval ? 1u : 0u;
  const uint32_t nx = uint32_t(v.dims[0]), ny = uint32_t(v.dims[1]), nz = uint32_t(v.dims[2]);

  auto t0 = std::chrono::steady_clock::now();
  r.classify = classify_device(ctx, v, {fp.alpha1, fp.alpha2, fp.interval}, choice);
  r.host_ms["classify"] = ms_since(t0);

  t0 = std::chrono::steady_clock::now();
  host::Buffer samples = d.upload(v.data.data(), v.size(), "volume samples (whole)");
  OctreeLevel& L0 = r.levels.emplace_back();
  L0.key = morton_keys_device(d, r.classify, fp.interval);
  const uint32_t n = uint32_t(L0.key.size());
  DeviceLevel cur;
  cur.n = n;
  cur.key = d.upload(L0.key.data(), n, "level-0 keys");
  cur.code1 = d.buffer(uint64_t(n) * 4, "code1"), cur.code2 = d.buffer(uint64_t(n) * 4, "code2");
  cur.fmin = d.buffer(uint64_t(n) * 4, "fmin"), cur.fmax = d.buffer(uint64_t(n) * 4, "fmax");
  host::Buffer ecount = d.buffer(uint64_t(n) * 4, "edge counts"), eoff = d.buffer(uint64_t(n) * 4, "edge offsets");
  auto& hermite = ctx.pipeline("hermite", 13, sizeof(HermitePush));
  HermitePush hp{fp.spacing[0], fp.spacing[1], fp.spacing[2], fp.alpha1, fp.alpha2, nx, ny, nz, n, interval, 0};
  {
    host::Recorder rec(ctx);
    d.poison(rec, {&cur.code1, &cur.code2, &cur.fmin, &cur.fmax, &ecount});
    const host::Buffer& x = d.dummy();
    rec.dispatch(hermite, {&samples, &cur.key, &cur.code1, &cur.code2, &cur.fmin, &cur.fmax, &ecount, &x, &x, &x, &x, &x, &x},
                 &hp, n, "hermite");
    d.submit(rec, "hermite cells");
  }
  const uint32_t slots = d.scan(ecount, eoff, n, "edge scan");
  if (uint64_t(slots) > uint64_t(n) * 12) throw device_error("vulkan: edge scan total exceeds 12 per cell");
  auto& H = r.hermite;
  host::Buffer px = d.buffer(uint64_t(slots) * 8, "crossing x"), py = d.buffer(uint64_t(slots) * 8, "crossing y"),
               pz = d.buffer(uint64_t(slots) * 8, "crossing z"), qx = d.buffer(uint64_t(slots) * 8, "normal x"),
               qy = d.buffer(uint64_t(slots) * 8, "normal y"), qz = d.buffer(uint64_t(slots) * 8, "normal z");
  cur.qef = d.buffer(uint64_t(n) * 8 * ref::kQefStride, "QEF sums");
  cur.err = d.buffer(uint64_t(n) * 8, "errors");
  host::Buffer mx = d.buffer(uint64_t(n) * 8, "minimiser x"), my = d.buffer(uint64_t(n) * 8, "minimiser y"),
               mz = d.buffer(uint64_t(n) * 8, "minimiser z");
  if (n) {
    host::Recorder rec(ctx);
    d.poison(rec, {&px, &py, &pz, &qx, &qy, &qz, &cur.qef, &mx, &my, &mz});
    rec.fill(cur.err, 0);  // level-0 error is 0 (the bits of +0.0)
    hp.phase = 1;
    rec.dispatch(hermite, {&samples, &cur.key, &cur.code1, &cur.code2, &cur.fmin, &cur.fmax, &eoff, &px, &py, &pz, &qx, &qy, &qz},
                 &hp, n, "hermite");
    const QefLeafPush lp{fp.spacing[0], fp.spacing[1], fp.spacing[2], n, 0};
    rec.dispatch(ctx.pipeline("qef_leaf", 9, sizeof(QefLeafPush)), {&eoff, &ecount, &px, &py, &pz, &qx, &qy, &qz, &cur.qef},
                 &lp, n, "qef_leaf");
    const QefSolvePush sp{fp.spacing[0], fp.spacing[1], fp.spacing[2], 1.0, n, 0};
    rec.dispatch(ctx.pipeline("qef_solve", 4, sizeof(QefSolvePush)), {&cur.qef, &mx, &my, &mz}, &sp, n, "qef_solve");
    d.submit(rec, "hermite, qef_leaf, qef_solve");
  }
  d.download(cur.code1, L0.code1, n), d.download(cur.code2, L0.code2, n);
  d.download(cur.fmin, L0.fmin, n), d.download(cur.fmax, L0.fmax, n);
  d.download(ecount, H.ecount, n), d.download(eoff, H.eoff, n);
  d.download(px, H.px, slots), d.download(py, H.py, slots), d.download(pz, H.pz, slots);
  d.download(qx, H.qx, slots), d.download(qy, H.qy, slots), d.download(qz, H.qz, slots);
  d.download(cur.qef, L0.qef, size_t(n) * ref::kQefStride), d.download(cur.err, L0.err, n);
  d.download(mx, L0.x, n), d.download(my, L0.y, n), d.download(mz, L0.z, n);
  r.host_ms["level0"] = ms_since(t0);
  if (!req.all_levels) return;

  t0 = std::chrono::steady_clock::now();
  const int top = ref::octree_levels(nx - 1, ny - 1, nz - 1);
  auto& reduce = ctx.pipeline("reduce_level", 18, sizeof(ReducePush));
  for (int l = 0; l < top && cur.n > 0; ++l) {
    const uint32_t nc = cur.n;
    const double child_size = double(int64_t(1) << l);
    host::Buffer heads = d.buffer(uint64_t(nc) * 4, "heads"), offsets = d.buffer(uint64_t(nc) * 4, "head offsets");
    const host::Buffer& x = d.dummy();
    {
      host::Recorder rec(ctx);
      d.poison(rec, {&heads});
      const ReducePush rp{fp.spacing[0], fp.spacing[1], fp.spacing[2], child_size, nc, 0, interval, 0};
      rec.dispatch(reduce, {&cur.key, &x, &x, &x, &x, &x, &x, &heads, &x, &x, &x, &x, &x, &x, &x, &x, &x, &x}, &rp, nc,
                   "reduce_level");
      d.submit(rec, "reduce heads");
    }
    const uint32_t np = d.scan(heads, offsets, nc, "head scan");
    if (np == 0 || np > nc) throw device_error("vulkan: reduce_level head count out of range");
    host::Buffer starts = d.compact(heads, offsets, nc, 0, np, "parent starts");
    DeviceLevel P;
    P.n = np;
    P.key = d.buffer(uint64_t(np) * 4, "keys"), P.code1 = d.buffer(uint64_t(np) * 4, "code1");
    P.code2 = d.buffer(uint64_t(np) * 4, "code2");
    host::Buffer mid1 = d.buffer(uint64_t(np) * 4, "mid1"), mid2 = d.buffer(uint64_t(np) * 4, "mid2"),
                 safe = d.buffer(uint64_t(np) * 4, "safe"), errc = d.buffer(uint64_t(np) * 8, "child errors");
    P.fmin = d.buffer(uint64_t(np) * 4, "fmin"), P.fmax = d.buffer(uint64_t(np) * 4, "fmax");
    P.qef = d.buffer(uint64_t(np) * 8 * ref::kQefStride, "QEF sums"), P.err = d.buffer(uint64_t(np) * 8, "errors");
    host::Buffer ox = d.buffer(uint64_t(np) * 8, "minimiser x"), oy = d.buffer(uint64_t(np) * 8, "minimiser y"),
                 oz = d.buffer(uint64_t(np) * 8, "minimiser z");
    {
      host::Recorder rec(ctx);
      d.poison(rec, {&P.key, &P.code1, &P.code2, &mid1, &mid2, &safe, &P.fmin, &P.fmax, &P.qef, &errc, &P.err, &ox, &oy, &oz});
      const ReducePush rp{fp.spacing[0], fp.spacing[1], fp.spacing[2], child_size, nc, np, interval, 1};
      rec.dispatch(reduce,
                   {&cur.key, &cur.code1, &cur.code2, &cur.fmin, &cur.fmax, &cur.qef, &cur.err, &starts, &P.key, &P.code1,
                    &P.code2, &mid1, &mid2, &safe, &P.fmin, &P.fmax, &P.qef, &errc},
                   &rp, np, "reduce_level");
      const ErrorPush ep{nx, ny, nz, np, uint32_t(l + 1)};
      rec.dispatch(ctx.pipeline("error_eq5", 4, sizeof(ErrorPush)), {&samples, &P.key, &errc, &P.err}, &ep, np, "error_eq5");
      const QefSolvePush sp{fp.spacing[0], fp.spacing[1], fp.spacing[2], double(int64_t(1) << (l + 1)), np, 0};
      rec.dispatch(ctx.pipeline("qef_solve", 4, sizeof(QefSolvePush)), {&P.qef, &ox, &oy, &oz}, &sp, np, "qef_solve");
      d.submit(rec, "reduce_level, error_eq5, qef_solve");
    }
    OctreeLevel& out = r.levels.emplace_back();
    out.level = l + 1;
    d.download(P.key, out.key, np), d.download(P.code1, out.code1, np), d.download(P.code2, out.code2, np);
    d.download(mid1, out.mid1, np), d.download(mid2, out.mid2, np), d.download(safe, out.safe, np);
    d.download(P.fmin, out.fmin, np), d.download(P.fmax, out.fmax, np);
    d.download(P.qef, out.qef, size_t(np) * ref::kQefStride), d.download(P.err, out.err, np);
    d.download(ox, out.x, np), d.download(oy, out.y, np), d.download(oz, out.z, np);
    cur = std::move(P);
  }
  r.host_ms["levels"] = ms_since(t0);
}

}  // namespace ivmesh::detail
