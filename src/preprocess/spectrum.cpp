#include "preprocess/spectrum.hpp"

#include <algorithm>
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

// Lanes of doubles (GCC vector extensions): one Freudenthal tet type of W cells of a row at once,
// W = 8 on x86-64-v4 (AVX-512), 4 on AVX2, 2 elsewhere (SSE2; wider vectors are split into scalar
// code there). Cell i's sums go to row i mod 8 whatever W, so every path adds the same numbers in
// the same order: the same bits. The helpers taking lanes are always inlined, so no call passes
// one across the (target-dependent) ABI.
#pragma GCC diagnostic ignored "-Wpsabi"
using d2 = double __attribute__((vector_size(16)));
using d4 = double __attribute__((vector_size(32)));
using d8 = double __attribute__((vector_size(64)));
template <class D>
struct Lanes;  // the float, int32 and int64 vectors beside D
template <>
struct Lanes<d2> {
  using f = float __attribute__((vector_size(8)));
  using i = int32_t __attribute__((vector_size(8)));
};
template <>
struct Lanes<d4> {
  using f = float __attribute__((vector_size(16)));
  using i = int32_t __attribute__((vector_size(16)));
};
template <>
struct Lanes<d8> {
  using f = float __attribute__((vector_size(32)));
  using i = int32_t __attribute__((vector_size(32)));
  using m = int64_t __attribute__((vector_size(64)));
};
template <class D>
constexpr int kW = int(sizeof(D) / sizeof(double));
constexpr int kRows = 8;  // sum rows per bin

template <class D>
[[gnu::always_inline]] inline D vmin(D a, D b) { return b < a ? b : a; }
template <class D>
[[gnu::always_inline]] inline D vmax(D a, D b) { return a < b ? b : a; }
template <class D>
[[gnu::always_inline]] inline double hmax(D a) {
  double m = a[0];
  for (int l = 1; l < kW<D>; ++l) m = std::max(m, a[l]);
  return m;
}
// x where a < b, else y, and max(x, 0). GCC 12 compiles a < b ? x : y on 8 lanes into scalar code,
// so there the sign bit of a − b (whole numbers: bins) or of x is the mask.
[[gnu::always_inline]] inline d2 sel(d2 a, d2 b, d2 x, d2 y) { return a < b ? x : y; }
[[gnu::always_inline]] inline d2 positive(d2 x) { return vmax(x, d2{}); }
[[gnu::always_inline]] inline d4 sel(d4 a, d4 b, d4 x, d4 y) { return a < b ? x : y; }
[[gnu::always_inline]] inline d4 positive(d4 x) { return vmax(x, d4{}); }
[[gnu::always_inline]] inline d8 sel(d8 a, d8 b, d8 x, d8 y) {
  using m = Lanes<d8>::m;
  const m k = m(a - b) >> 63;
  return d8((m(x) & k) | (m(y) & ~k));
}
[[gnu::always_inline]] inline d8 positive(d8 x) {
  using m = Lanes<d8>::m;
  return d8(m(x) & ~(m(x) >> 63));
}

// Per-row sums of one task, bins + 1 of them (bin n takes the zeros of lanes past their last bin):
// acc[b·8 + row] = {area, gradient, volume, 0}, one vector add per tet and bin, and no lane waits
// on another's store to the same bin (neighbouring cells mostly share their bins).
struct LaneSums {
  struct alignas(32) Row {  // SSE2 aligns d4 to 16 only; the AVX paths need 32
    d4 sums;
  };
  std::vector<Row> acc;
  std::vector<int64_t> full;  // the difference array of whole tets, per row
  explicit LaneSums(size_t bins) : acc((bins + 1) * kRows), full((bins + 1) * kRows) {}
};

// One tet per lane with values f (any order), first bins above fb, |∇F| g and volume vt. F is
// linear there, so the share of the tet below α is the CDF of F over the tet: the quadratic
// B-spline with knots f0 ≤ f1 ≤ f2 ≤ f3. Its volume above α is, in x = α − o, a cubic per piece:
//   (f0, f1], o = f0:  vt − k1 x³,          k1 = vt / (d10 d20 d30);
//   (f1, f2], o = f1:  vt − k2 (h d31 (d10² + 3x (d10 + x)) − (d20 + d31) x³), k2 = vt / (d30 d20 d31 h);
//   (f2, f3], o = f3:  −k3 x³,              k3 = vt / (d30 d31 d32),
// with h = f2 − f1. Each of the middle numerator's terms is at most 3 / k2 (x ≤ h ≤ d20): expanded,
// the rounding stays that of the terms. The section's area is g times minus the derivative in α
// (coarea), and each piece takes one division, its k.
//
// fb[i] is the first bin above f[i]. first_above is monotone, so sorting the bins apart from the
// values pairs them up, and the pieces' bins follow: (f0, f1] is [B0, B1), (f1, f2] is [B1, B2),
// (f2, f3] is [B2, B3). Every lane takes its bins B0, B0 + 1, ..., selects the piece its bin falls
// in and evaluates that cubic (a lane whose tet has run out of bins adds zeros): selects, not
// branches, across the 100 M tets of a 257³ volume, most of which span one to three bins.
template <class D>
[[gnu::always_inline]] inline void sort4(D x[4]) {
  auto order = [&](int i, int j) {
    const D lo = vmin(x[i], x[j]), hi = vmax(x[i], x[j]);
    x[i] = lo, x[j] = hi;
  };
  order(0, 1), order(2, 3), order(0, 2), order(1, 3), order(1, 2);  // a sorting network of 4
}

// Adds lane l's {area, gradient, volume} at bin b[l] to row row0 + l.
[[gnu::always_inline]] inline void scatter(d2 area, d2 grad, d2 volume, Lanes<d2>::i b, size_t row0, LaneSums& s) {
  for (int l = 0; l < 2; ++l) s.acc[size_t(b[l]) * kRows + row0 + size_t(l)].sums += d4{area[l], grad[l], volume[l], 0};
}
[[gnu::always_inline]] inline void scatter(d4 area, d4 grad, d4 volume, Lanes<d4>::i b, size_t row0, LaneSums& s) {
  const d4 zero = {};
  const d4 ag_even = __builtin_shufflevector(area, grad, 0, 4, 2, 6), ag_odd = __builtin_shufflevector(area, grad, 1, 5, 3, 7);
  const d4 v_even = __builtin_shufflevector(volume, zero, 0, 4, 2, 6), v_odd = __builtin_shufflevector(volume, zero, 1, 5, 3, 7);
  auto row = [&](int l) -> d4& { return s.acc[size_t(b[l]) * kRows + row0 + size_t(l)].sums; };
  row(0) += __builtin_shufflevector(ag_even, v_even, 0, 1, 4, 5);
  row(1) += __builtin_shufflevector(ag_odd, v_odd, 0, 1, 4, 5);
  row(2) += __builtin_shufflevector(ag_even, v_even, 2, 3, 6, 7);
  row(3) += __builtin_shufflevector(ag_odd, v_odd, 2, 3, 6, 7);
}
[[gnu::always_inline]] inline void scatter(d8 area, d8 grad, d8 volume, Lanes<d8>::i b, size_t row0, LaneSums& s) {
  const d8 zero = {};
  const d8 ag_even = __builtin_shufflevector(area, grad, 0, 8, 2, 10, 4, 12, 6, 14);  // A0 G0 A2 G2 ...
  const d8 ag_odd = __builtin_shufflevector(area, grad, 1, 9, 3, 11, 5, 13, 7, 15);
  const d8 v_even = __builtin_shufflevector(volume, zero, 0, 8, 2, 10, 4, 12, 6, 14);  // V0 0 V2 0 ...
  const d8 v_odd = __builtin_shufflevector(volume, zero, 1, 9, 3, 11, 5, 13, 7, 15);
  auto row = [&](int l) -> d4& { return s.acc[size_t(b[l]) * kRows + row0 + size_t(l)].sums; };
  row(0) += __builtin_shufflevector(ag_even, v_even, 0, 1, 8, 9);
  row(1) += __builtin_shufflevector(ag_odd, v_odd, 0, 1, 8, 9);
  row(2) += __builtin_shufflevector(ag_even, v_even, 2, 3, 10, 11);
  row(3) += __builtin_shufflevector(ag_odd, v_odd, 2, 3, 10, 11);
  row(4) += __builtin_shufflevector(ag_even, v_even, 4, 5, 12, 13);
  row(5) += __builtin_shufflevector(ag_odd, v_odd, 4, 5, 12, 13);
  row(6) += __builtin_shufflevector(ag_even, v_even, 6, 7, 14, 15);
  row(7) += __builtin_shufflevector(ag_odd, v_odd, 6, 7, 14, 15);
}

template <class D>
[[gnu::always_inline]] inline void add_tets(D f[4], D fb[4], D g, double vt, const Bins& bins, size_t row0,
                                            LaneSums& s) {
  sort4(f), sort4(fb);
  const auto b0 = __builtin_convertvector(fb[0], typename Lanes<D>::i);
  for (int l = 0; l < kW<D>; ++l) s.full[size_t(b0[l]) * kRows + row0 + size_t(l)] -= 1;  // whole below B0
  const int span = int(hmax(fb[3] - fb[0]));
  if (span == 0) return;
  const D d10 = f[1] - f[0], d20 = f[2] - f[0], d30 = f[3] - f[0], d31 = f[3] - f[1], d32 = f[3] - f[2],
           h = f[2] - f[1];
  const D k1 = vt / (d10 * d20 * d30), k3 = vt / (d30 * d31 * d32);  // inf for an empty piece: not selected
  const D k2 = vt / (d30 * d20 * d31 * h), hk = h * d31 * k2;
  const D m0 = vt - hk * d10 * d10, m1 = -3 * hk * d10, m2 = -3 * hk, m3 = (d20 + d31) * k2;  // the middle cubic
  const D zero = {};
  for (int j = 0; j < span; ++j) {
    const D b = fb[0] + j, alpha = bins.lo + b * bins.step;
    // piece 1 where b < B1, else piece 2 where b < B2, else piece 3
    auto piece = [&](D p1, D p2, D p3) { return sel(b, fb[1], p1, sel(b, fb[2], p2, p3)); };
    const D x = alpha - piece(f[0], f[1], f[3]);
    const D c0 = piece(vt + zero, m0, zero), c1 = piece(zero, m1, zero), c2 = piece(zero, m2, zero);
    const D c3 = piece(-k1, m3, -k3);
    const D volume = positive(c0 + x * (c1 + x * (c2 + x * c3))), area = -g * (c1 + x * (2 * c2 + 3 * c3 * x));
    scatter(sel(b, fb[3], area, zero), sel(b, fb[3], g * area, zero), sel(b, fb[3], volume, zero),
            __builtin_convertvector(vmin(b, fb[3]), typename Lanes<D>::i), row0, s);
  }
}

// The 6 Freudenthal tets of W cells: corner 0 to corner 7 along each order of the axes, corner
// q = x + 2y + 4z with values c[q] and first bins above cb[q] (one lane per cell).
template <class D>
[[gnu::always_inline]] inline void add_cells(const D c[8], const D cb[8], const double inv_sp2[3], double vt, const Bins& bins,
                                             size_t row0, LaneSums& s) {
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& pm : perms) {
    const int c1 = 1 << pm[0], c2 = c1 | (1 << pm[1]);
    // |∇F|² from the path's three steps, each along one axis.
    const D e0 = c[c1] - c[0], e1 = c[c2] - c[c1], e2 = c[7] - c[c2];
    const D g2 = e0 * e0 * inv_sp2[pm[0]] + e1 * e1 * inv_sp2[pm[1]] + e2 * e2 * inv_sp2[pm[2]];
    D g;
    for (int l = 0; l < kW<D>; ++l) g[l] = std::sqrt(g2[l]);
    D f[4] = {c[0], c[c1], c[c2], c[7]}, fb[4] = {cb[0], cb[c1], cb[c2], cb[7]};
    add_tets(f, fb, g, vt, bins, row0, s);
  }
}

// The cells of one row, W at a time: corner q of cell i has its sample at row[q >> 1][i + (q & 1)]
// and its first bin above at bin_row[...]. The last group's lanes past the row get first bins n:
// their tets have no bin and count whole only past the last one.
template <class D>
[[gnu::always_inline]] inline void add_row(const float* const row[4], const int32_t* const bin_row[4], int64_t cells,
                                           const double inv_sp2[3], double vt, const Bins& bins, LaneSums& s) {
  constexpr int w = kW<D>;
  s.full[0] += 6 * cells;  // every tet is whole below its first bin, taken off in add_tets
  D c[8], cb[8];
  for (int64_t i = 0; i < cells; i += w) {
    for (int q = 0; q < 8; ++q) {
      const int64_t at = i + (q & 1);
      if (i + w <= cells) {
        typename Lanes<D>::f x;
        typename Lanes<D>::i b;
        std::memcpy(&x, row[q >> 1] + at, sizeof x), std::memcpy(&b, bin_row[q >> 1] + at, sizeof b);
        c[q] = __builtin_convertvector(x, D), cb[q] = __builtin_convertvector(b, D);
      } else {
        for (int l = 0; l < w; ++l) {
          const bool real = i + l < cells;
          c[q][l] = real ? row[q >> 1][at + l] : 0.0, cb[q][l] = real ? bin_row[q >> 1][at + l] : bins.n;
        }
      }
    }
    add_cells(c, cb, inv_sp2, vt, bins, size_t(i % kRows), s);
  }
}

// One compiled row loop per lane width, each for its instruction set; add_planes picks one.
#define IVMESH_ROW_ARGS \
  const float* const row[4], const int32_t* const bin_row[4], int64_t cells, const double inv_sp2[3], double vt, \
      const Bins &bins, LaneSums &s
#if defined(__x86_64__)  // elsewhere the 2-lane loop alone, in the target's own vector registers
__attribute__((target("arch=x86-64-v4"))) void add_row8(IVMESH_ROW_ARGS) { add_row<d8>(row, bin_row, cells, inv_sp2, vt, bins, s); }
__attribute__((target("avx2"))) void add_row4(IVMESH_ROW_ARGS) { add_row<d4>(row, bin_row, cells, inv_sp2, vt, bins, s); }
#endif
void add_row2(IVMESH_ROW_ARGS) { add_row<d2>(row, bin_row, cells, inv_sp2, vt, bins, s); }
#undef IVMESH_ROW_ARGS

// The first bins above of count samples, vectorized for the instruction set at hand: the estimate
// from (f − lo) / step is one bin off at most where the isovalues are farther apart than their
// rounding, which the last line checks (first_above's loops otherwise). The same bins either way.
#if defined(__x86_64__)
__attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#endif
void first_bins(const float* f, size_t count, const Bins& bins, int32_t* out) {
  const int n = bins.n;
  const double lo = bins.lo, step = bins.step, inv_step = bins.inv_step, top = n;
  int exact = 1;
  for (size_t q = 0; q < count; ++q) {
    const double x = f[q], t = (x - lo) * inv_step + 1;
    const double e = t < 0 ? 0 : t > top ? top : std::trunc(t);  // the floor for t ≥ 0
    const double b = e - double((e > 0) & (lo + (e - 1) * step > x));
    const double c = b + double((b < top) & (lo + b * step <= x));
    exact &= ((c == 0) | (lo + (c - 1) * step <= x)) & ((c == top) | (lo + c * step > x));
    out[q] = int32_t(c);
  }
  if (!exact)
    for (size_t q = 0; q < count; ++q) out[q] = bins.first_above(f[q]);
}

// Cell planes [k0, k1): the first bins above of their samples' planes k0..k1, then the cells, then
// the lanes' sums added into s in lane order.
void add_planes(const Volume& v, int64_t k0, int64_t k1, const double sp[3], const Bins& bins, Sums& s) {
  const size_t plane = size_t(v.dims[0] * v.dims[1]);
  const double inv_sp2[3] = {1 / (sp[0] * sp[0]), 1 / (sp[1] * sp[1]), 1 / (sp[2] * sp[2])};
  const double vt = sp[0] * sp[1] * sp[2] / 6.0;
  std::vector<int32_t> first(plane * size_t(k1 - k0 + 1));
  first_bins(&v.data[v.index(0, 0, k0)], first.size(), bins, first.data());
  LaneSums lanes(size_t(bins.n));
#if defined(__x86_64__)
  // x86-64-v4 by its AVX-512 parts: clang (the fuzz build) knows no level names here.
  const bool v4 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                  __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
                  __builtin_cpu_supports("avx512cd");
  const auto add_row = v4 ? add_row8 : __builtin_cpu_supports("avx2") ? add_row4 : add_row2;
#else
  const auto add_row = add_row2;
#endif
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
    for (size_t l = 0; l < kRows; ++l) {
      const d4 x = lanes.acc[b * kRows + l].sums;
      s.area[b] += x[0], s.grad[b] += x[1], s.volume[b] += x[2], s.full[b] += lanes.full[b * kRows + l];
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
