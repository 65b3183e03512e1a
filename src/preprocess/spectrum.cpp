#include "preprocess/spectrum.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/vec3.hpp"

namespace ivmesh {

namespace {

// Sums of one block of cell planes, added in block order: the result does not depend on the
// thread count.
struct Sums {
  std::vector<double> area, volume, grad;
  // Difference array of the counts of whole tets above α. Every tet has the same volume, so
  // counting them keeps the large sum exact (summed volumes lost 1e-4 voxel³ over 257³ cells).
  std::vector<int64_t> full;
  explicit Sums(size_t bins) : area(bins), volume(bins), grad(bins), full(bins + 1) {}
};

struct Bins {
  double lo, step;
  int n;
  double inv_step = 1 / step;
  // First bin whose isovalue is above f (n when none).
  int first_above(double f) const {
    const double t = std::floor((f - lo) * inv_step) + 1;  // then corrected by the exact comparisons
    int b = t < 0 ? 0 : t > n ? n : int(t);
    while (b > 0 && lo + (b - 1) * step > f) --b;
    while (b < n && lo + b * step <= f) ++b;
    return b;
  }
  double at(int b) const { return lo + b * step; }
};

// Four lanes of doubles (GCC vector extensions; the avx2 clone runs them in one register, the
// default one in two): one Freudenthal tet type of 4 cells in a row at once. The helpers taking
// them are always inlined, so no call passes one across the (target-dependent) ABI.
#pragma GCC diagnostic ignored "-Wpsabi"
using d4 = double __attribute__((vector_size(32)));
using f4 = float __attribute__((vector_size(16)));
using i4 = int32_t __attribute__((vector_size(16)));
constexpr int kLanes = 4;

[[gnu::always_inline]] inline d4 vmin(d4 a, d4 b) { return b < a ? b : a; }
[[gnu::always_inline]] inline d4 vmax(d4 a, d4 b) { return a < b ? b : a; }
[[gnu::always_inline]] inline double hmax(d4 a) { return std::max(std::max(a[0], a[1]), std::max(a[2], a[3])); }

// Per-lane sums of one task, bins + 1 rows (row n takes the zeros of lanes past their last bin):
// acc[b·4 + lane] = {area, gradient, volume, 0}, one vector add per tet and bin, and no lane waits
// on another's store to the same bin (neighbouring cells mostly share their bins).
struct LaneSums {
  struct alignas(32) Row {  // the default target aligns d4 to 16 only; the avx2 clone needs 32
    d4 sums;
  };
  std::vector<Row> acc;
  std::vector<int64_t> full;  // the difference array of whole tets, per lane
  explicit LaneSums(size_t bins) : acc((bins + 1) * kLanes), full((bins + 1) * kLanes) {}
};

// One tet per lane with values f (any order), first bins above fb, |∇F| g and volume vt. F is
// linear there, so the share of the tet below α is the CDF of F over the tet: the quadratic
// B-spline with knots f0 ≤ f1 ≤ f2 ≤ f3, with density 3(α − f0)² / (d10 d20 d30) on [f0, f1],
// 3(f3 − α)² / (d30 d31 d32) on [f2, f3], and in between, with t = α − f1 and h = f2 − f1,
// 3 (h d31 (d10 + 2t) − (d20 + d31) t²) / (d30 d20 d31 h), whose integral from f0 is
// (h d31 (d10² + 3t (d10 + t)) − (d20 + d31) t³) / (d30 d20 d31 h). Each term of those numerators
// over its denominator is at most 3 (t ≤ h ≤ d20), so the rounding stays that of the terms, and
// each piece takes one division. The section's area is g·vt·density (coarea), the volume above α
// vt times one minus the CDF.
//
// fb[i] is the first bin above f[i]. first_above is monotone, so sorting the bins apart from the
// values pairs them up, and the pieces' bins follow: (f0, f1] is [B0, B1), (f1, f2] is [B1, B2),
// (f2, f3] is [B2, B3). Every lane evaluates all three pieces at its bins B0, B0 + 1, ... and
// keeps the one its bin falls in (a lane whose tet has run out of bins adds zeros): selects, not
// branches, across the 100 M tets of a 257³ volume, most of which span one to three bins.
[[gnu::always_inline]] inline void sort4(d4 x[4]) {
  auto order = [&](int i, int j) {
    const d4 lo = vmin(x[i], x[j]), hi = vmax(x[i], x[j]);
    x[i] = lo, x[j] = hi;
  };
  order(0, 1), order(2, 3), order(0, 2), order(1, 3), order(1, 2);  // a sorting network of 4
}

// Adds lane l's {area, gradient, volume} at bin b[l] to its own row.
[[gnu::always_inline]] inline void scatter(d4 area, d4 grad, d4 volume, i4 b, LaneSums& s) {
  const d4 zero = {};
  using m4 = int64_t __attribute__((vector_size(32)));
  const d4 ag_even = __builtin_shuffle(area, grad, m4{0, 4, 2, 6}), ag_odd = __builtin_shuffle(area, grad, m4{1, 5, 3, 7});
  const d4 v_even = __builtin_shuffle(volume, zero, m4{0, 4, 2, 6}), v_odd = __builtin_shuffle(volume, zero, m4{1, 5, 3, 7});
  s.acc[size_t(b[0]) * kLanes + 0].sums += __builtin_shuffle(ag_even, v_even, m4{0, 1, 4, 5});
  s.acc[size_t(b[1]) * kLanes + 1].sums += __builtin_shuffle(ag_odd, v_odd, m4{0, 1, 4, 5});
  s.acc[size_t(b[2]) * kLanes + 2].sums += __builtin_shuffle(ag_even, v_even, m4{2, 3, 6, 7});
  s.acc[size_t(b[3]) * kLanes + 3].sums += __builtin_shuffle(ag_odd, v_odd, m4{2, 3, 6, 7});
}

[[gnu::always_inline]] inline void add_tets(d4 f[4], d4 fb[4], d4 g, double vt, const Bins& bins, LaneSums& s) {
  sort4(f), sort4(fb);
  const i4 b0 = __builtin_convertvector(fb[0], i4);
  for (int l = 0; l < kLanes; ++l) s.full[size_t(b0[l]) * kLanes + size_t(l)] -= 1;  // whole below B0
  const int span = int(hmax(fb[3] - fb[0]));
  if (span == 0) return;
  const d4 d10 = f[1] - f[0], d20 = f[2] - f[0], d30 = f[3] - f[0], d31 = f[3] - f[1], d32 = f[3] - f[2],
           h = f[2] - f[1];
  const d4 k1 = vt / (d10 * d20 * d30), ka1 = 3 * g * k1;  // inf where a piece is empty: not selected
  const d4 k2 = vt / (d30 * d20 * d31 * h), ka2 = 3 * g * k2, hd = h * d31, sd = d20 + d31;
  const d4 k3 = vt / (d30 * d31 * d32), ka3 = 3 * g * k3;
  const d4 zero = {};
  for (int j = 0; j < span; ++j) {
    const d4 b = fb[0] + j, alpha = bins.lo + b * bins.step, t0 = alpha - f[0], t1 = alpha - f[1], u = f[3] - alpha;
    const d4 a1 = ka1 * t0 * t0, v1 = vmax(vt - k1 * t0 * t0 * t0, zero);
    const d4 a2 = ka2 * (hd * (d10 + 2 * t1) - sd * t1 * t1);
    const d4 v2 = vmax(vt - k2 * (hd * (d10 * d10 + 3 * t1 * (d10 + t1)) - sd * t1 * t1 * t1), zero);
    const d4 a3 = ka3 * u * u, v3 = k3 * u * u * u;
    const auto in1 = b < fb[1], in2 = b < fb[2], in = b < fb[3];
    const d4 area = in ? (in1 ? a1 : in2 ? a2 : a3) : zero, volume = in ? (in1 ? v1 : in2 ? v2 : v3) : zero;
    scatter(area, g * area, volume, __builtin_convertvector(vmin(b, fb[3]), i4), s);
  }
}

// The 6 Freudenthal tets of 4 cells: corner 0 to corner 7 along each order of the axes, corner
// q = x + 2y + 4z with values c[q] and first bins above cb[q] (one lane per cell).
[[gnu::always_inline]] inline void add_cells(const d4 c[8], const d4 cb[8], const double inv_sp2[3], double vt, const Bins& bins, LaneSums& s) {
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& pm : perms) {
    const int c1 = 1 << pm[0], c2 = c1 | (1 << pm[1]);
    // |∇F|² from the path's three steps, each along one axis.
    const d4 e0 = c[c1] - c[0], e1 = c[c2] - c[c1], e2 = c[7] - c[c2];
    const d4 g2 = e0 * e0 * inv_sp2[pm[0]] + e1 * e1 * inv_sp2[pm[1]] + e2 * e2 * inv_sp2[pm[2]];
    d4 g;
    for (int l = 0; l < kLanes; ++l) g[l] = std::sqrt(g2[l]);
    d4 f[4] = {c[0], c[c1], c[c2], c[7]}, fb[4] = {cb[0], cb[c1], cb[c2], cb[7]};
    add_tets(f, fb, g, vt, bins, s);
  }
}

// The cells of one row, 4 at a time: corner q of cell i has its sample at row[q >> 1][i + (q & 1)]
// and its first bin above at bin_row[...]. The last group's lanes past the row get first bins n:
// their tets have no bin and count whole only past the last one.
__attribute__((target_clones("avx2", "default")))
void add_row(const float* const row[4], const int32_t* const bin_row[4], int64_t cells, const double inv_sp2[3],
             double vt, const Bins& bins, LaneSums& s) {
  s.full[0] += 6 * cells;  // every tet is whole below its first bin, taken off in add_tets
  d4 c[8], cb[8];
  for (int64_t i = 0; i < cells; i += kLanes) {
    for (int q = 0; q < 8; ++q) {
      const int64_t at = i + (q & 1);
      if (i + kLanes <= cells) {
        f4 x;
        i4 b;
        std::memcpy(&x, row[q >> 1] + at, sizeof x), std::memcpy(&b, bin_row[q >> 1] + at, sizeof b);
        c[q] = __builtin_convertvector(x, d4), cb[q] = __builtin_convertvector(b, d4);
      } else {
        for (int l = 0; l < kLanes; ++l) {
          const bool real = i + l < cells;
          c[q][l] = real ? row[q >> 1][at + l] : 0.0, cb[q][l] = real ? bin_row[q >> 1][at + l] : bins.n;
        }
      }
    }
    add_cells(c, cb, inv_sp2, vt, bins, s);
  }
}

// Cell planes [k0, k1): the first bins above of their samples' planes k0..k1, then the cells, then
// the lanes' sums added into s in lane order.
void add_planes(const Volume& v, int64_t k0, int64_t k1, const double sp[3], const Bins& bins, Sums& s) {
  const size_t plane = size_t(v.dims[0] * v.dims[1]);
  const double inv_sp2[3] = {1 / (sp[0] * sp[0]), 1 / (sp[1] * sp[1]), 1 / (sp[2] * sp[2])};
  const double vt = sp[0] * sp[1] * sp[2] / 6.0;
  std::vector<int32_t> first(plane * size_t(k1 - k0 + 1));
  const float* at = &v.data[v.index(0, 0, k0)];
  for (size_t q = 0; q < first.size(); ++q) first[q] = bins.first_above(at[q]);
  LaneSums lanes(size_t(bins.n));
  const size_t base = v.index(0, 0, k0);
  for (int64_t k = k0; k < k1; ++k)
    for (int64_t j = 0; j + 1 < v.dims[1]; ++j) {
      // rows (j, k), (j+1, k), (j, k+1), (j+1, k+1)
      const size_t r[4] = {v.index(0, j, k), v.index(0, j + 1, k), v.index(0, j, k + 1), v.index(0, j + 1, k + 1)};
      const float* const row[4] = {&v.data[r[0]], &v.data[r[1]], &v.data[r[2]], &v.data[r[3]]};
      const int32_t* const bin_row[4] = {&first[r[0] - base], &first[r[1] - base], &first[r[2] - base], &first[r[3] - base]};
      add_row(row, bin_row, v.dims[0] - 1, inv_sp2, vt, bins, lanes);
    }
  for (size_t b = 0; b < size_t(bins.n); ++b)
    for (size_t l = 0; l < kLanes; ++l) {
      const d4 x = lanes.acc[b * kLanes + l].sums;
      s.area[b] += x[0], s.grad[b] += x[1], s.volume[b] += x[2], s.full[b] += lanes.full[b * kLanes + l];
    }
}

}  // namespace

Spectrum contour_spectrum(const Volume& v, const SpectrumParams& params) {
  for (int a = 0; a < 3; ++a)
    if (v.dims[size_t(a)] < 2) throw input_error("spectrum: the volume needs at least 2 samples per axis");
  if (params.bins < 2 || params.bins > 10000) throw usage_error("--bins: expected 2..10000 isovalues");
  double lo = params.lo, hi = params.hi;
  if (!params.range_set) {
    const auto [mn, mx] = std::minmax_element(v.data.begin(), v.data.end());
    const double half = 0.5 * (double(*mx) - double(*mn)) / params.bins;
    lo = double(*mn) + half, hi = double(*mx) - half;
  }
  if (!(std::isfinite(lo) && std::isfinite(hi) && hi > lo))
    throw usage_error("spectrum: the isovalue range is empty (a constant volume, or --range A,B with B <= A)");
  const Bins bins{lo, (hi - lo) / (params.bins - 1), params.bins};
  const size_t nb = size_t(params.bins);
  const int64_t planes = v.dims[2] - 1;
  constexpr int64_t kBlock = 4;  // cell planes per task: fixed, so the sums' order is too
  const size_t tasks = size_t((planes + kBlock - 1) / kBlock);
  const double sp[3] = {v.spacing[0], v.spacing[1], v.spacing[2]};
  std::vector<Sums> per(tasks, Sums(nb));
  parallel_tasks(tasks, thread_count(), [&](int, size_t t) {
    add_planes(v, int64_t(t) * kBlock, std::min(planes, int64_t(t + 1) * kBlock), sp, bins, per[t]);
  });
  Spectrum s;
  s.area.assign(nb, 0), s.volume.assign(nb, 0), s.gradient_integral.assign(nb, 0);
  std::vector<int64_t> full(nb + 1, 0);
  for (const Sums& p : per)
    for (size_t b = 0; b < nb; ++b) {
      s.area[b] += p.area[b], s.volume[b] += p.volume[b], s.gradient_integral[b] += p.grad[b];
      full[b] += p.full[b];
    }
  const double vt = sp[0] * sp[1] * sp[2] / 6.0;
  int64_t whole = 0;
  for (size_t b = 0; b < nb; ++b) {
    s.isovalues.push_back(bins.at(int(b)));
    whole += full[b];
    s.volume[b] += double(whole) * vt;
  }
  s.suggested = suggest_isovalues(s);
  return s;
}

std::vector<double> suggest_isovalues(const Spectrum& s, int most) {
  const size_t n = s.isovalues.size();
  const double amax = n ? *std::max_element(s.area.begin(), s.area.end()) : 0;
  std::vector<double> m(n, -1.0);  // mean gradient on the surface; −1 where there is hardly any surface
  for (size_t b = 0; b < n; ++b)
    if (s.area[b] >= kMinAreaShare * amax) m[b] = s.gradient_integral[b] / s.area[b];
  struct Peak {
    double prominence;
    size_t at;
  };
  std::vector<Peak> peaks;
  for (size_t b = 0; b < n; ++b) {
    // Interior maxima only: the ends of the range are where the curve is cut, not where it peaks.
    if (b == 0 || b + 1 == n || m[b] < 0 || m[b - 1] >= m[b] || m[b + 1] > m[b]) continue;
    // Prominence: the height above the higher of the lowest points on either side, on the way to
    // higher ground or the end of the range.
    double left = m[b], right = m[b];
    for (size_t l = b; l > 0 && m[l - 1] <= m[b];) left = std::min(left, m[--l]);
    for (size_t r = b; r + 1 < n && m[r + 1] <= m[b];) right = std::min(right, m[++r]);
    peaks.push_back({m[b] - std::max({left, right, 0.0}), b});
  }
  std::stable_sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.prominence > b.prominence; });
  std::vector<double> out;
  const double top = *std::max_element(m.begin(), m.end());
  for (const Peak& p : peaks) {
    // Ripples of under 1% of the curve's height are rounding, not a boundary.
    if (int(out.size()) >= most || p.prominence < 0.05 * peaks[0].prominence || p.prominence < 0.01 * top) break;
    out.push_back(s.isovalues[p.at]);
  }
  return out;
}

}  // namespace ivmesh
