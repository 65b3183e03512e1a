#include "preprocess/spectrum.hpp"

#include <algorithm>
#include <array>
#include <cmath>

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

// One tet with values f (any order), volume vt and |∇F| g. F is linear there, so the share of the
// tet below α is the CDF of F over the tet: the quadratic B-spline density with knots f0 ≤ f1 ≤ f2
// ≤ f3, p(α) = 3(α − f0)² / (d10 d20 d30) on [f0, f1], 3(f3 − α)² / (d30 d31 d32) on [f2, f3], and
// in between (3 / d30) ((α − f0)(f2 − α) / d20 + (f3 − α)(α − f1) / d31) / h, in the form below
// whose every divisor is at least the distance of α from the end of its piece (no cancellation).
// The section's area is g·vt·p (coarea), the volume above α vt times one minus the CDF.
//
// fb[i] is the first bin above f[i]. first_above is monotone, so sorting the bins apart from the
// values pairs them up, and the pieces' bins follow: (f0, f1] is [B0, B1), (f1, f2] is [B1, B2)
// (at α = f2 the middle form is the last piece's value), (f2, f3] is [B2, B3). Sorting by min/max
// and counted loops keep unpredictable branches out of the 100 M tets of a 257³ volume.
template <typename T>
void sort4(std::array<T, 4>& x) {
  auto order = [&](int i, int j) {
    const T lo = std::min(x[size_t(i)], x[size_t(j)]), hi = std::max(x[size_t(i)], x[size_t(j)]);
    x[size_t(i)] = lo, x[size_t(j)] = hi;
  };
  order(0, 1), order(2, 3), order(0, 2), order(1, 3), order(1, 2);  // a sorting network of 4
}

void add_tet(std::array<double, 4> f, std::array<int, 4> fb, double vt, double g, const Bins& bins, Sums& s) {
  sort4(f), sort4(fb);
  s.full[size_t(fb[0])] -= 1;  // the whole tet is above α for the bins before B0
  const double d10 = f[1] - f[0], d20 = f[2] - f[0], d30 = f[3] - f[0], d31 = f[3] - f[1], d32 = f[3] - f[2],
               h = f[2] - f[1];
  if (fb[1] > fb[0]) {  // d10 > 0
    const double k = vt / (d10 * d20 * d30), ka = 3 * g * k;
    for (int b = fb[0]; b < fb[1]; ++b) {
      const double t = bins.at(b) - f[0], area = ka * t * t;
      s.area[size_t(b)] += area, s.grad[size_t(b)] += g * area;
      s.volume[size_t(b)] += std::max(vt - k * t * t * t, 0.0);
    }
  }
  if (fb[2] > fb[1]) {  // h > 0
    const double r20 = 1 / d20, c = 3 / d30, q = (r20 + 1 / d31) / h, q3 = q / 3, below1 = d10 * d10 * r20 * (c / 3);
    const double ka = g * vt * c;
    for (int b = fb[1]; b < fb[2]; ++b) {
      const double t = bins.at(b) - f[1];
      const double area = ka * ((d10 + 2 * t) * r20 - q * t * t);
      const double below = below1 + c * ((d10 * t + t * t) * r20 - q3 * t * t * t);
      s.area[size_t(b)] += area, s.grad[size_t(b)] += g * area;
      s.volume[size_t(b)] += std::max(vt * (1 - below), 0.0);
    }
  }
  if (fb[3] > fb[2]) {  // d32 > 0
    const double k = vt / (d30 * d31 * d32), ka = 3 * g * k;
    for (int b = fb[2]; b < fb[3]; ++b) {
      const double u = f[3] - bins.at(b), area = ka * u * u;
      s.area[size_t(b)] += area, s.grad[size_t(b)] += g * area;
      s.volume[size_t(b)] += k * u * u * u;
    }
  }
}

// The 6 Freudenthal tets of the cell at corner i of a row: corner 0 to corner 7 along each order
// of the axes. Corner q = x + 2y + 4z has its sample at row[q >> 1][i + (q & 1)] and its first bin
// above at bin_row[q >> 1][...]. A tet with no isovalue strictly inside (its corners' first bins
// above all equal) counts whole.
void add_cell(const float* const row[4], const uint16_t* const bin_row[4], int64_t i, const double sp[3],
              const double inv_sp2[3], const Bins& bins, Sums& s) {
  double c[8];
  int cb[8];
  for (int q = 0; q < 8; ++q) c[q] = row[q >> 1][i + (q & 1)], cb[q] = bin_row[q >> 1][i + (q & 1)];
  const double vt = sp[0] * sp[1] * sp[2] / 6.0;
  s.full[0] += 6;
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& pm : perms) {
    const int c1 = 1 << pm[0], c2 = c1 | (1 << pm[1]);
    if (cb[0] == cb[c1] && cb[0] == cb[c2] && cb[0] == cb[7]) {  // no isovalue strictly inside
      s.full[size_t(cb[0])] -= 1;
      continue;
    }
    // |∇F|² from the path's three steps, each along one axis (no division: 18 per cell cost 25%).
    const double e0 = c[c1] - c[0], e1 = c[c2] - c[c1], e2 = c[7] - c[c2];
    const double g2 = e0 * e0 * inv_sp2[pm[0]] + e1 * e1 * inv_sp2[pm[1]] + e2 * e2 * inv_sp2[pm[2]];
    add_tet({c[0], c[c1], c[c2], c[7]}, {cb[0], cb[c1], cb[c2], cb[7]}, vt, std::sqrt(g2), bins, s);
  }
}

// Cell planes [k0, k1): the first bins above of their samples' planes k0..k1, then the cells.
void add_planes(const Volume& v, int64_t k0, int64_t k1, const double sp[3], const Bins& bins, Sums& s) {
  const size_t plane = size_t(v.dims[0] * v.dims[1]);
  const double inv_sp2[3] = {1 / (sp[0] * sp[0]), 1 / (sp[1] * sp[1]), 1 / (sp[2] * sp[2])};
  std::vector<uint16_t> first(plane * size_t(k1 - k0 + 1));
  const float* at = &v.data[v.index(0, 0, k0)];
  for (size_t q = 0; q < first.size(); ++q) first[q] = uint16_t(bins.first_above(at[q]));
  for (int64_t k = k0; k < k1; ++k)
    for (int64_t j = 0; j + 1 < v.dims[1]; ++j) {
      // rows (j, k), (j+1, k), (j, k+1), (j+1, k+1)
      const size_t r[4] = {v.index(0, j, k), v.index(0, j + 1, k), v.index(0, j, k + 1), v.index(0, j + 1, k + 1)};
      const size_t base = v.index(0, 0, k0);
      const float* const row[4] = {&v.data[r[0]], &v.data[r[1]], &v.data[r[2]], &v.data[r[3]]};
      const uint16_t* const bin_row[4] = {&first[r[0] - base], &first[r[1] - base], &first[r[2] - base], &first[r[3] - base]};
      for (int64_t i = 0; i + 1 < v.dims[0]; ++i) add_cell(row, bin_row, i, sp, inv_sp2, bins, s);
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
  const Bins bins{lo, (hi - lo) / (params.bins - 1), params.bins};  // bin numbers fit uint16_t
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
