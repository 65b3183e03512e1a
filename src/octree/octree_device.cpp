// The device path of run_octree: the kernels of shaders/ in the order of octree.cpp's CPU path.
// Every output size comes from a count or scan total read back from the device (never from the CPU
// result). With BackendChoice::poison_outputs every output buffer is filled with 0xDEADBEEF first,
// so an element that no invocation writes shows up as a difference.
//
// Big arrays: each array (the volume, every per-cell and per-slot array) is one device buffer, but
// a kernel binds windows of at most Context::chunk_bytes() (maxStorageBufferRange, or the test
// hook), so each dispatch runs over chunks of cells (device/device_chunks.hpp; see host/buffer.hpp for why
// windows and not buffer device addresses). Per-cell windows of a chunk [c0, c1) all start at
// cell c0 rounded down to a multiple of 64 (aligned for every element size, ≤ 256-byte alignment),
// and the kernels take `first` = c0 minus that start. Kernels that read samples get the chunk's z
// planes: hermite the cells' planes with one below and two above (central differences), error_eq5
// three planes of the level's decimated view. Scans continue across windows with a device carry.
// Chunk boundaries come from arrays read back from the device (keys, scan offsets, parent starts).
#include <algorithm>
#include <array>
#include <chrono>
#include <deque>

#include "core/error.hpp"
#include "host/buffer.hpp"
#include "host/context.hpp"
#include "host/pipeline.hpp"
#include "host/recorder.hpp"
#include "device/device_chunks.hpp"
#include "octree/octree_internal.hpp"
#include "octree/ref/decimate.hpp"
#include "octree/ref/morton.hpp"
#include "octree/ref/qef_leaf.hpp"
#include "core/stopwatch.hpp"

namespace ivmesh::detail {

namespace {

using detail::k_poison;
constexpr uint64_t k_cell_align = 64;  // per-cell windows start at multiples of this many cells
constexpr uint64_t k_qef_bytes = 8 * ref::kQefStride;  // the widest per-cell element

struct MortonPush {
  uint32_t cx, cy, cz, base, n, interval, code_base;
};
struct CompactPush {
  uint32_t n, base, interval, phase, out_base;
};
struct HermitePush {
  double sx, sy, sz;
  float alpha1, alpha2;
  uint32_t nx, ny, nz, n, interval, phase, first, sample_base, slot_base, pad;
};
struct QefLeafPush {
  double sx, sy, sz;
  uint32_t n, first, slot_base, pad;
};
struct QefSolvePush {
  double sx, sy, sz, size;
  uint32_t n, first;
};
struct ReducePush {
  double sx, sy, sz, child_size;
  uint32_t n, np, interval, phase, first, child_base;
};
struct ErrorPush {
  uint32_t nx, ny, nz, n, level, first, sample_base;
};
struct DecimatePush {
  uint32_t mx, my, mz, ox, oy, n, first, in_base, out_base;
};

class Device {
 public:
  Device(host::Context& ctx, BackendChoice& choice) : ctx_(ctx), choice_(choice) {}

  // A buffer of `bytes` (at least 16: Vulkan has no empty buffers): one allocation, bound in windows.
  host::Buffer buffer(uint64_t bytes, const std::string& label) {
    if (bytes > ctx_.max_allocation_bytes())
      throw device_error("vulkan: " + label + " needs " + std::to_string(bytes) +
                         " bytes, more than one allocation may hold (" + std::to_string(ctx_.max_allocation_bytes()) +
                         ") on " + ctx_.info.name + "; use --backend cpu");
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
  uint32_t read_at(const host::Buffer& b, uint64_t index) {
    uint32_t v = 0;
    b.download(&v, 4, index * 4);
    return v;
  }
  void poison(std::initializer_list<host::Buffer*> bs) {
    if (!choice_.poison_outputs) return;
    host::Recorder rec(ctx_);
    for (auto* b : bs) rec.fill(*b, k_poison);
    rec.submit_and_wait("poisoning outputs");
  }
  void submit(host::Recorder& rec, const std::string& what) {
    rec.submit_and_wait(what);
    add_timings(choice_, rec);
  }
  // Cells one chunk may hold when its widest per-cell element is `elem_bytes` and its windows
  // start up to k_cell_align − 1 cells early.
  uint64_t cells_per_window(uint64_t elem_bytes, uint64_t per_cell = 1) const {
    const uint64_t fit = ctx_.chunk_bytes() / elem_bytes;
    return fit > k_cell_align ? (fit - k_cell_align) / per_cell : 0;
  }
  // Sample planes of `plane_bytes` one window holds (its offset may start an alignment early).
  uint64_t planes_per_window(uint64_t plane_bytes) const {
    const uint64_t c = ctx_.chunk_bytes();
    return c > ctx_.offset_alignment() ? (c - ctx_.offset_alignment()) / plane_bytes : 0;
  }
  // The window of elements [base, end) of a per-cell array, base a multiple of k_cell_align.
  static host::BufferRange cells(const host::Buffer& b, uint64_t base, uint64_t end, uint64_t elem_bytes) {
    const uint64_t offset = base * elem_bytes;
    return host::BufferRange(&b, offset, std::min(std::max<uint64_t>(end - base, 1) * elem_bytes, b.bytes() - offset), base);
  }
  static uint64_t cell_base(uint64_t c0) { return c0 / k_cell_align * k_cell_align; }

  // Exclusive scan of n uint32 on the device, in windows continued by a device carry; returns the
  // total (the sum of the windows' totals read back).
  uint32_t scan(const host::Buffer& in, host::Buffer& out, uint32_t n, const std::string& what) {
    const uint64_t step = std::max<uint64_t>(k_cell_align, cells_per_window(4) / k_cell_align * k_cell_align);
    if (step * 4 > ctx_.chunk_bytes()) throw device_error("vulkan: one storage-buffer window is too small to scan " + what);
    uint32_t total = 0;
    for (uint64_t b = 0; b < n; b += step) {
      const uint64_t e = std::min<uint64_t>(n, b + step);
      if (b) ++choice_.chunks;
      std::deque<host::Buffer> scratch;
      host::Recorder rec(ctx_);
      const host::Buffer& t = record_scan(ctx_, rec, cells(in, b, e, 4), cells(out, b, e, 4), uint32_t(e - b), scratch,
                                          choice_.poison_outputs, total);
      submit(rec, what);
      total += read_u32(t);
    }
    return total;
  }
  // out[offsets[i] − …] = base + i for flagged i (compact.comp phase 1), in windows of the flags;
  // out has `count` elements (the scan total).
  host::Buffer compact(const host::Buffer& flags, const host::Buffer& offsets, uint32_t n, uint32_t base,
                       uint32_t count, const std::string& label) {
    host::Buffer out = buffer(uint64_t(count) * 4, label);
    if (count == 0) return out;
    poison({&out});
    const uint64_t step = std::max<uint64_t>(k_cell_align, cells_per_window(4) / k_cell_align * k_cell_align);
    auto& pipe = ctx_.pipeline("compact", 5, sizeof(CompactPush));
    for (uint64_t b = 0; b < n; b += step) {
      const uint64_t e = std::min<uint64_t>(n, b + step);
      const uint32_t o0 = read_at(offsets, b), o1 = e < n ? read_at(offsets, e) : count;
      if (o1 < o0 || o1 > count) throw device_error("vulkan: compact offsets out of order in " + label);
      if (o1 == o0) continue;
      const host::BufferRange w = out.window(o0, o1, 4);
      host::Recorder rec(ctx_);
      const CompactPush cp{uint32_t(e - b), uint32_t(base + b), 0, 1, uint32_t(w.base)};
      rec.dispatch(pipe, {&dummy(), &dummy(), cells(flags, b, e, 4), cells(offsets, b, e, 4), w}, &cp, e - b, "compact");
      submit(rec, "compact");
    }
    return out;
  }
  const host::Buffer& dummy() {
    if (!dummy_.handle()) dummy_ = host::Buffer(ctx_, 16, "an unused binding");
    return dummy_;
  }
  host::Context& ctx() { return ctx_; }
  BackendChoice& choice() { return choice_; }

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

// A sample view on the device (the volume, or a decimated view for error_eq5): m[0]·m[1]·m[2] floats.
struct DeviceView {
  host::Buffer samples;
  std::array<uint32_t, 3> m{0, 0, 0};
  uint64_t plane_bytes() const { return uint64_t(m[0]) * m[1] * 4; }
  // The window of planes [zlo, zhi].
  host::BufferRange planes(uint32_t zlo, uint32_t zhi) const {
    return samples.window(uint64_t(zlo) * m[0] * m[1], uint64_t(zhi + 1) * m[0] * m[1], 4);
  }
};

// The next view (decimate.comp), in chunks of output planes whose input planes fit one window.
DeviceView decimate_device(Device& d, const DeviceView& in) {
  DeviceView out;
  for (int a = 0; a < 3; ++a) out.m[size_t(a)] = uint32_t(ref::decimated_samples(in.m[size_t(a)]));
  const uint64_t oplane = uint64_t(out.m[0]) * out.m[1];
  out.samples = d.buffer(oplane * out.m[2] * 4, "decimated samples");
  d.poison({&out.samples});
  const uint64_t in_planes = d.planes_per_window(in.plane_bytes());
  const uint64_t per = std::min<uint64_t>((in_planes + 1) / 2, d.planes_per_window(out.plane_bytes()));
  if (in_planes == 0 || per == 0)
    throw device_error("vulkan: one storage-buffer window holds no sample plane of " + std::to_string(in.m[0]) + "x" +
                       std::to_string(in.m[1]) + " (error_eq5's decimated view); use --backend cpu");
  auto& pipe = d.ctx().pipeline("decimate", 2, sizeof(DecimatePush));
  for (uint32_t k0 = 0; k0 < out.m[2]; k0 += uint32_t(per)) {
    const uint32_t k1 = std::min<uint32_t>(out.m[2], k0 + uint32_t(per));
    const uint32_t zlo = std::min(2 * k0, in.m[2] - 1), zhi = std::min(2 * (k1 - 1), in.m[2] - 1);
    const host::BufferRange src = in.planes(zlo, zhi), dst = out.planes(k0, k1 - 1);
    const uint64_t first = uint64_t(k0) * oplane, n = uint64_t(k1 - k0) * oplane;
    const DecimatePush dp{in.m[0], in.m[1], in.m[2], out.m[0], out.m[1], uint32_t(n), uint32_t(first),
                          uint32_t(src.base), uint32_t(dst.base)};
    host::Recorder rec(d.ctx());
    rec.dispatch(pipe, {src, dst}, &dp, n, "decimate");
    d.submit(rec, "decimate");
  }
  return out;
}

// Level-0 keys: Morton codes enumerated in aligned ranges of at most 2^24 codes (skipping ranges
// outside the cells), each flagged, scanned and compacted on the device. A range's codes read the
// dense code arrays' planes of its z extent only, bound as a window.
std::vector<uint32_t> morton_keys_device(Device& d, const ClassifyResult& cl, bool interval) {
  const uint32_t cx = uint32_t(cl.cells[0]), cy = uint32_t(cl.cells[1]), cz = uint32_t(cl.cells[2]);
  const int levels = ref::octree_levels(cx, cy, cz);
  const uint64_t cube = uint64_t(1) << (3 * levels);
  const uint64_t plane = uint64_t(cx) * cy;  // code bytes per cell plane
  const uint64_t planes_fit = d.planes_per_window(plane);
  // Ranges of 2^bits codes, aligned: each covers a box whose z edge is 2^(bits/3) cells (z is
  // every third bit from bit 2), so any bit count works, not only whole sub-cubes. The code
  // window holds that many planes plus one for its alignment.
  int bits = 3 * levels;
  while (bits > 0 && ((uint64_t(1) << bits) > (uint64_t(1) << 24) || (uint64_t(1) << bits) * 4 > d.ctx().chunk_bytes() ||
                      std::min<uint64_t>(uint64_t(1) << (bits / 3), cz) + 1 > planes_fit))
    --bits;
  if (planes_fit < 2 || 4 > d.ctx().chunk_bytes())
    throw device_error("vulkan: one storage-buffer window (" + std::to_string(d.ctx().chunk_bytes()) +
                       " bytes) holds less than the two cell planes of codes (" + std::to_string(cx) + "x" +
                       std::to_string(cy) + ") the Morton enumeration reads; use --backend cpu");
  const uint64_t chunk = uint64_t(1) << bits;
  const uint64_t edge = uint64_t(1) << (bits / 3);
  const size_t cells = cl.code1.size();
  host::Buffer code1 = d.upload(cl.code1.data(), cells, "code1");
  host::Buffer code2 = interval ? d.upload(cl.code2.data(), cells, "code2") : host::Buffer();
  auto& pipe = d.ctx().pipeline("morton", 3, sizeof(MortonPush));
  std::vector<uint32_t> keys;
  host::Buffer flags = d.buffer(chunk * 4, "Morton flags"), offsets = d.buffer(chunk * 4, "Morton offsets");
  for (uint64_t base = 0; base < cube; base += chunk) {
    uint32_t i, j, k;
    ref::morton_decode(uint32_t(base), i, j, k);
    if (i >= cx || j >= cy || k >= cz) continue;  // the range's box starts, so lies, outside the cells
    // The code planes [k, k + edge) ∩ the cells (a window ending on a whole word).
    const uint64_t first = uint64_t(k) * plane, end = std::min<uint64_t>(cells, (k + edge) * plane);
    const host::BufferRange w1 = code1.window(first, (end + 3) & ~uint64_t(3), 1);
    const host::BufferRange w2 = interval ? code2.window(first, (end + 3) & ~uint64_t(3), 1) : host::BufferRange(&d.dummy());
    if (w1.base % 4) throw internal_error("vulkan: Morton code window not word-aligned");
    ++d.choice().chunks;
    d.poison({&flags});
    host::Recorder rec(d.ctx());
    const MortonPush mp{cx, cy, cz, uint32_t(base), uint32_t(chunk), interval ? 1u : 0u, uint32_t(w1.base)};
    rec.dispatch(pipe, {w1, w2, &flags}, &mp, chunk, "morton");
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
  DeviceView view;  // the volume: hermite's samples and error_eq5's view of level 1
  view.m = {nx, ny, nz};
  view.samples = d.upload(v.data.data(), v.size(), "volume samples");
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
  // Level-0 chunks: a cell (i, j, k) reads sample planes k−1 … k+2 (its corners and their central
  // differences); at most 12 slots and one QEF (the widest element) per cell.
  const auto l0 = plan_chunks(
      n, d.cells_per_window(k_qef_bytes), d.planes_per_window(view.plane_bytes()),
      [&](uint32_t c, uint32_t& lo, uint32_t& hi) {
        const uint32_t k = ref::morton_compact(L0.key[c] >> 2);
        lo = k > 0 ? k - 1 : 0, hi = std::min(k + 2, nz - 1);
      },
      "hermite (" + std::to_string(nx) + "x" + std::to_string(ny) + " sample planes)");
  if (l0.size() > 1) choice.chunks += l0.size() - 1;
  HermitePush hp{fp.spacing[0], fp.spacing[1], fp.spacing[2], fp.alpha1, fp.alpha2, nx, ny, nz, 0, interval, 0, 0, 0, 0, 0};
  d.poison({&cur.code1, &cur.code2, &cur.fmin, &cur.fmax, &ecount});
  for (const auto& ch : l0) {
    const uint64_t b = Device::cell_base(ch.begin), e = ch.end;
    const host::BufferRange s = view.planes(ch.zlo, ch.zhi);
    const host::Buffer& x = d.dummy();
    hp.n = ch.end - ch.begin, hp.first = uint32_t(ch.begin - b), hp.sample_base = uint32_t(s.base), hp.phase = 0;
    host::Recorder rec(ctx);
    rec.dispatch(hermite,
                 {s, Device::cells(cur.key, b, e, 4), Device::cells(cur.code1, b, e, 4), Device::cells(cur.code2, b, e, 4),
                  Device::cells(cur.fmin, b, e, 4), Device::cells(cur.fmax, b, e, 4), Device::cells(ecount, b, e, 4), &x, &x,
                  &x, &x, &x, &x},
                 &hp, hp.n, "hermite");
    d.submit(rec, "hermite cells");
  }
  const uint32_t slots = n ? d.scan(ecount, eoff, n, "edge scan") : 0;
  if (uint64_t(slots) > uint64_t(n) * 12) throw device_error("vulkan: edge scan total exceeds 12 per cell");
  auto& H = r.hermite;
  d.download(ecount, H.ecount, n), d.download(eoff, H.eoff, n);  // eoff also gives each chunk's slots
  host::Buffer px = d.buffer(uint64_t(slots) * 8, "crossing x"), py = d.buffer(uint64_t(slots) * 8, "crossing y"),
               pz = d.buffer(uint64_t(slots) * 8, "crossing z"), qx = d.buffer(uint64_t(slots) * 8, "normal x"),
               qy = d.buffer(uint64_t(slots) * 8, "normal y"), qz = d.buffer(uint64_t(slots) * 8, "normal z");
  cur.qef = d.buffer(uint64_t(n) * k_qef_bytes, "QEF sums");
  cur.err = d.buffer(uint64_t(n) * 8, "errors");
  host::Buffer mx = d.buffer(uint64_t(n) * 8, "minimiser x"), my = d.buffer(uint64_t(n) * 8, "minimiser y"),
               mz = d.buffer(uint64_t(n) * 8, "minimiser z");
  d.poison({&px, &py, &pz, &qx, &qy, &qz, &cur.qef, &mx, &my, &mz});
  if (n) {
    host::Recorder rec(ctx);
    rec.fill(cur.err, 0);  // level-0 error is 0 (the bits of +0.0)
    d.submit(rec, "level-0 errors");
  }
  for (const auto& ch : l0) {
    const uint64_t b = Device::cell_base(ch.begin), e = ch.end;
    const uint64_t s0 = H.eoff[ch.begin], s1 = e < n ? H.eoff[e] : slots;
    if (s1 < s0 || s1 > slots) throw device_error("vulkan: edge offsets out of order");
    const host::BufferRange s = view.planes(ch.zlo, ch.zhi);
    const host::BufferRange wpx = px.window(s0, s1, 8);
    auto slot = [&](const host::Buffer& a) { return host::BufferRange(&a, wpx.offset, wpx.bytes, wpx.base); };
    const auto k = [&](const host::Buffer& a, uint64_t bytes) { return Device::cells(a, b, e, bytes); };
    hp.n = ch.end - ch.begin, hp.first = uint32_t(ch.begin - b), hp.sample_base = uint32_t(s.base);
    hp.slot_base = uint32_t(wpx.base), hp.phase = 1;
    host::Recorder rec(ctx);
    rec.dispatch(hermite,
                 {s, k(cur.key, 4), k(cur.code1, 4), k(cur.code2, 4), k(cur.fmin, 4), k(cur.fmax, 4), k(eoff, 4), slot(px),
                  slot(py), slot(pz), slot(qx), slot(qy), slot(qz)},
                 &hp, hp.n, "hermite");
    const QefLeafPush lp{fp.spacing[0], fp.spacing[1], fp.spacing[2], hp.n, hp.first, hp.slot_base, 0};
    rec.dispatch(ctx.pipeline("qef_leaf", 9, sizeof(QefLeafPush)),
                 {k(eoff, 4), k(ecount, 4), slot(px), slot(py), slot(pz), slot(qx), slot(qy), slot(qz), k(cur.qef, k_qef_bytes)},
                 &lp, hp.n, "qef_leaf");
    const QefSolvePush sp{fp.spacing[0], fp.spacing[1], fp.spacing[2], 1.0, hp.n, hp.first};
    rec.dispatch(ctx.pipeline("qef_solve", 4, sizeof(QefSolvePush)), {k(cur.qef, k_qef_bytes), k(mx, 8), k(my, 8), k(mz, 8)},
                 &sp, hp.n, "qef_solve");
    d.submit(rec, "hermite, qef_leaf, qef_solve");
  }
  d.download(cur.code1, L0.code1, n), d.download(cur.code2, L0.code2, n);
  d.download(cur.fmin, L0.fmin, n), d.download(cur.fmax, L0.fmax, n);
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
    const host::Buffer& x = d.dummy();
    if (l > 0) view = decimate_device(d, view);  // level l+1 reads the view of stride 2^l
    // Heads, in chunks of children; a chunk's key window starts k_cell_align keys early (but the
    // first) so each child sees its predecessor.
    host::Buffer heads = d.buffer(uint64_t(nc) * 4, "heads"), offsets = d.buffer(uint64_t(nc) * 4, "head offsets");
    d.poison({&heads});
    for (const auto& ch : plan_chunks(nc, d.cells_per_window(4) / k_cell_align * k_cell_align, 0, nullptr, "reduce_level")) {
      const uint64_t b = ch.begin, kb = b >= k_cell_align ? b - k_cell_align : 0;  // b is a multiple of k_cell_align
      const ReducePush rp{fp.spacing[0], fp.spacing[1], fp.spacing[2], child_size, ch.end - ch.begin, 0, interval, 0,
                          uint32_t(b - kb), 0};
      host::Recorder rec(ctx);
      rec.dispatch(reduce,
                   {Device::cells(cur.key, kb, ch.end, 4), &x, &x, &x, &x, &x, &x, Device::cells(heads, b, ch.end, 4), &x, &x,
                    &x, &x, &x, &x, &x, &x, &x, &x},
                   &rp, ch.end - ch.begin, "reduce_level");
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
    P.qef = d.buffer(uint64_t(np) * k_qef_bytes, "QEF sums"), P.err = d.buffer(uint64_t(np) * 8, "errors");
    host::Buffer ox = d.buffer(uint64_t(np) * 8, "minimiser x"), oy = d.buffer(uint64_t(np) * 8, "minimiser y"),
                 oz = d.buffer(uint64_t(np) * 8, "minimiser z");
    d.poison({&P.key, &P.code1, &P.code2, &mid1, &mid2, &safe, &P.fmin, &P.fmax, &P.qef, &errc, &P.err, &ox, &oy, &oz});
    // Parents in chunks whose ≤ 8 children each (and one parent start beyond) fit the windows.
    const auto parents = plan_chunks(np, d.cells_per_window(k_qef_bytes, 8), 0, nullptr, "reduce_level");
    for (const auto& ch : parents) {
      const uint64_t b = Device::cell_base(ch.begin), e = ch.end;
      const uint32_t c0 = d.read_at(starts, ch.begin), c1 = e < np ? d.read_at(starts, e) : nc;
      if (c1 <= c0 || c1 > nc || c1 - c0 > 8 * (e - ch.begin)) throw device_error("vulkan: parent starts out of order");
      const uint64_t cb = Device::cell_base(c0);
      const auto k = [&](const host::Buffer& a, uint64_t bytes) { return Device::cells(a, b, e, bytes); };
      const auto c = [&](const host::Buffer& a, uint64_t bytes) { return Device::cells(a, cb, c1, bytes); };
      const ReducePush rp{fp.spacing[0], fp.spacing[1], fp.spacing[2], child_size, c1, ch.end - ch.begin, interval, 1,
                          uint32_t(ch.begin - b), uint32_t(cb)};
      host::Recorder rec(ctx);
      rec.dispatch(reduce,
                   {c(cur.key, 4), c(cur.code1, 4), c(cur.code2, 4), c(cur.fmin, 4), c(cur.fmax, 4), c(cur.qef, k_qef_bytes),
                    c(cur.err, 8), Device::cells(starts, b, std::min<uint64_t>(np, e + 1), 4), k(P.key, 4), k(P.code1, 4),
                    k(P.code2, 4), k(mid1, 4), k(mid2, 4), k(safe, 4), k(P.fmin, 4), k(P.fmax, 4), k(P.qef, k_qef_bytes),
                    k(errc, 8)},
                   &rp, ch.end - ch.begin, "reduce_level");
      const QefSolvePush sp{fp.spacing[0], fp.spacing[1], fp.spacing[2], double(int64_t(1) << (l + 1)), ch.end - ch.begin,
                            uint32_t(ch.begin - b)};
      rec.dispatch(ctx.pipeline("qef_solve", 4, sizeof(QefSolvePush)), {k(P.qef, k_qef_bytes), k(ox, 8), k(oy, 8), k(oz, 8)},
                   &sp, ch.end - ch.begin, "qef_solve");
      d.submit(rec, "reduce_level, qef_solve");
    }
    if (parents.size() > 1) choice.chunks += parents.size() - 1;
    OctreeLevel& out = r.levels.emplace_back();
    out.level = l + 1;
    d.download(P.key, out.key, np);
    // error_eq5 in chunks of parents whose 3 view planes each fit one window (planned from the
    // parent keys the device wrote).
    const auto errs = plan_chunks(
        np, d.cells_per_window(8), d.planes_per_window(view.plane_bytes()),
        [&](uint32_t c, uint32_t& lo, uint32_t& hi) {
          const uint32_t kz = ref::morton_compact(out.key[c] >> 2);
          lo = std::min(2 * kz, view.m[2] - 1), hi = std::min(2 * kz + 2, view.m[2] - 1);
        },
        "error_eq5 (" + std::to_string(view.m[0]) + "x" + std::to_string(view.m[1]) + " view planes)");
    if (errs.size() > 1) choice.chunks += errs.size() - 1;
    for (const auto& ch : errs) {
      const uint64_t b = Device::cell_base(ch.begin), e = ch.end;
      const host::BufferRange s = view.planes(ch.zlo, ch.zhi);
      const ErrorPush ep{view.m[0], view.m[1], view.m[2], ch.end - ch.begin, uint32_t(l + 1), uint32_t(ch.begin - b),
                         uint32_t(s.base)};
      host::Recorder rec(ctx);
      rec.dispatch(ctx.pipeline("error_eq5", 4, sizeof(ErrorPush)),
                   {s, Device::cells(P.key, b, e, 4), Device::cells(errc, b, e, 8), Device::cells(P.err, b, e, 8)}, &ep,
                   ch.end - ch.begin, "error_eq5");
      d.submit(rec, "error_eq5");
    }
    d.download(P.code1, out.code1, np), d.download(P.code2, out.code2, np);
    d.download(mid1, out.mid1, np), d.download(mid2, out.mid2, np), d.download(safe, out.safe, np);
    d.download(P.fmin, out.fmin, np), d.download(P.fmax, out.fmax, np);
    d.download(P.qef, out.qef, size_t(np) * ref::kQefStride), d.download(P.err, out.err, np);
    d.download(ox, out.x, np), d.download(oy, out.y, np), d.download(oz, out.z, np);
    cur = std::move(P);
  }
  r.host_ms["levels"] = ms_since(t0);
}

}  // namespace ivmesh::detail
