#include "preprocess/ref/bilateral.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "preprocess/ref/exp_neg.hpp"

namespace ivmesh::ref {

std::vector<BilateralTap> bilateral_taps(double sigma_s) {
  const double r = 2 * sigma_s;
  const int32_t ri = int32_t(std::floor(r));
  const float c = float(1.0 / (2 * sigma_s * sigma_s));
  std::vector<BilateralTap> taps;
  for (int32_t dz = -ri; dz <= ri; ++dz)
    for (int32_t dy = -ri; dy <= ri; ++dy)
      for (int32_t dx = -ri; dx <= ri; ++dx) {
        const int32_t d2 = dx * dx + dy * dy + dz * dz;
        if (double(d2) > r * r) continue;
        const float w = exp_neg(float(d2) * c);
        if (w > 0) taps.push_back({dx, dy, dz, w});
      }
  return taps;
}

float bilateral_range_coefficient(double sigma_r) { return float(1.0 / (2 * sigma_r * sigma_r)); }

float bilateral_finish(float sw, float swf) {
  const double r = double(swf) / double(sw);
  return std::fabs(r) < double(kTiny) ? 0.0f : float(r);
}

namespace {

// w[x] = w_s · exp_neg(flush(flush(d²) · rc)), d = flush(q[x + dx]) − fp[x], over x in [xa, xb): one
// tap's weights for a row. Written so that the compiler vectorizes it.
void tap_weights(const float* fp, const float* q, int64_t dx, float ws, float rc, int64_t xa, int64_t xb, float* w) {
  for (int64_t x = xa; x < xb; ++x) {
    const float d = flush_tiny(q[x + dx]) - fp[x];
    w[x] = ws * exp_neg(flush_tiny(flush_tiny(d * d) * rc));
  }
}

// Adds one tap to a row's sums with its weights w[x + wx] (the shader's per-sample order).
void add_tap(const float* q, int64_t dx, const float* w, int64_t wx, int64_t xa, int64_t xb, float* sw, float* swf) {
  for (int64_t x = xa; x < xb; ++x) {
    const float fq = flush_tiny(q[x + dx]), wq = w[x + wx];
    sw[x] = sw[x] + wq;
    swf[x] = flush_tiny(swf[x] + wq * fq);
  }
}

// The weight of a pair of samples is symmetric to the bit (d² is the same from either side, and
// taps d and −d have one spatial weight), so each row computes the weights of its taps after the
// centre (the "forward" half) and keeps them in a ring of rows; a later row's backward tap reads
// the weight its neighbour row computed. Half the exp_neg calls; the same sums in the same order.
class BilateralRows {
 public:
  BilateralRows(std::span<const float> in, int64_t nx, int64_t ny, int64_t nz, std::span<const BilateralTap> taps, float rc)
      : in_(in), nx_(nx), ny_(ny), nz_(nz), taps_(taps), rc_(rc), centre_(taps.size() / 2),
        forward_(taps.size() - centre_ - 1) {
    for (size_t i = 0; i < centre_; ++i) lag_ = std::max<int64_t>(lag_, -(taps[i].dy + ny * taps[i].dz));
    ring_.resize(size_t(lag_ + 1) * forward_ * size_t(nx));
    fp_.resize(size_t(nx)), sw_.resize(size_t(nx)), swf_.resize(size_t(nx)), w0_.resize(size_t(nx));
  }
  int64_t lag() const { return lag_; }

  // The forward weights of `row` into its ring slot.
  void weights(int64_t row) {
    load_centre(row);
    for (size_t j = 0; j < forward_; ++j) {
      const BilateralTap& t = taps_[centre_ + 1 + j];
      int64_t xa, xb;
      if (const float* q = neighbour(row, t, xa, xb)) tap_weights(fp_.data(), q, t.dx, t.w, rc_, xa, xb, slot(row, j));
    }
  }

  // Output row `row` (its weights and those of the `lag` rows before it are in the ring).
  void filter(int64_t row, float* out) {
    load_centre(row);
    std::fill(sw_.begin(), sw_.end(), 0.0f);
    std::fill(swf_.begin(), swf_.end(), 0.0f);
    for (size_t i = 0; i < taps_.size(); ++i) {
      const BilateralTap& t = taps_[i];
      int64_t xa, xb;
      const float* q = neighbour(row, t, xa, xb);
      if (!q) continue;
      if (i < centre_) {  // backward: the weight row + d computed for its forward tap −d at x + dx
        add_tap(q, t.dx, slot(row + t.dy + ny_ * t.dz, taps_.size() - 1 - i - centre_ - 1), t.dx, xa, xb, sw_.data(),
                swf_.data());
      } else if (i == centre_) {
        tap_weights(fp_.data(), q, t.dx, t.w, rc_, xa, xb, w0_.data());
        add_tap(q, t.dx, w0_.data(), 0, xa, xb, sw_.data(), swf_.data());
      } else {
        add_tap(q, t.dx, slot(row, i - centre_ - 1), 0, xa, xb, sw_.data(), swf_.data());
      }
    }
    for (int64_t x = 0; x < nx_; ++x) out[x] = bilateral_finish(sw_[size_t(x)], swf_[size_t(x)]);
  }

 private:
  void load_centre(int64_t row) {
    const float* c = in_.data() + size_t(row) * size_t(nx_);
    for (int64_t x = 0; x < nx_; ++x) fp_[size_t(x)] = flush_tiny(c[x]);
  }
  // The input row of tap t from `row` and the x range [xa, xb) inside the volume; null outside.
  const float* neighbour(int64_t row, const BilateralTap& t, int64_t& xa, int64_t& xb) const {
    const int64_t qy = row % ny_ + t.dy, qz = row / ny_ + t.dz;
    if (qy < 0 || qy >= ny_ || qz < 0 || qz >= nz_) return nullptr;
    xa = std::max<int64_t>(0, -t.dx), xb = std::min<int64_t>(nx_, nx_ - t.dx);
    return in_.data() + size_t(qz * ny_ + qy) * size_t(nx_);
  }
  float* slot(int64_t row, size_t j) { return ring_.data() + (size_t(row % (lag_ + 1)) * forward_ + j) * size_t(nx_); }

  std::span<const float> in_;
  int64_t nx_, ny_, nz_;
  std::span<const BilateralTap> taps_;
  float rc_;
  size_t centre_, forward_;
  int64_t lag_ = 0;
  std::vector<float> ring_, fp_, sw_, swf_, w0_;
};

// bilateral_taps' table: odd, the centre in the middle, tap T−1−i = −(tap i) with its weight.
bool symmetric(std::span<const BilateralTap> taps) {
  const size_t T = taps.size();
  if (T % 2 == 0 || taps[T / 2].dx || taps[T / 2].dy || taps[T / 2].dz) return false;
  for (size_t i = 0; i < T / 2; ++i) {
    const BilateralTap &a = taps[i], &b = taps[T - 1 - i];
    if (a.dx != -b.dx || a.dy != -b.dy || a.dz != -b.dz || std::bit_cast<uint32_t>(a.w) != std::bit_cast<uint32_t>(b.w))
      return false;
  }
  return true;
}

}  // namespace

void bilateral(std::span<const float> in, int64_t nx, int64_t ny, int64_t nz, std::span<const BilateralTap> taps,
               float rc, std::span<float> out, int threads) {
  const size_t n = size_t(nx) * size_t(ny) * size_t(nz);
  if (in.size() != n || out.size() != n || !symmetric(taps)) throw internal_error("ref::bilateral: bad arguments");
  parallel_slabs(size_t(ny) * size_t(nz), threads, [&](int, size_t rb, size_t re) {
    if (rb >= re) return;
    BilateralRows rows(in, nx, ny, nz, taps, rc);
    for (int64_t r = std::max<int64_t>(0, int64_t(rb) - rows.lag()); r < int64_t(rb); ++r) rows.weights(r);
    for (int64_t r = int64_t(rb); r < int64_t(re); ++r) {
      rows.weights(r);
      rows.filter(r, out.data() + size_t(r) * size_t(nx));
    }
  });
}

}  // namespace ivmesh::ref
