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
  std::vector<double> area, volume, grad, full;  // full: difference array of whole-tet volumes
  explicit Sums(size_t bins) : area(bins), volume(bins), grad(bins), full(bins + 1) {}
};

struct Bins {
  double lo, step;
  int n;
  // First bin whose isovalue is above f (n when none).
  int first_above(double f) const {
    const double t = std::floor((f - lo) / step) + 1;
    int b = t < 0 ? 0 : t > n ? n : int(t);
    while (b > 0 && lo + (b - 1) * step > f) --b;
    while (b < n && lo + b * step <= f) ++b;
    return b;
  }
  double at(int b) const { return lo + b * step; }
};

Vec3 crossing(const Vec3& a, const Vec3& b, double fa, double fb, double alpha) {
  return a + ((alpha - fa) / (fb - fa)) * (b - a);
}

// One tet: vertices p with values f (any order), its volume vt and |∇F| g. F is linear, so with
// the values sorted the section F = α has area A(α) = g · dV/dα (V the volume below α, coarea),
// quadratic on each of [f0, f1], [f1, f2], [f2, f3]: near the ends a triangle's, k·(α − f0)²
// and k'·(f3 − α)²; between them a quadrilateral's, the quadratic through A(f1), A(f2) and the
// area at the midpoint from its corners. V integrates A / g in closed form. Every divisor is at
// least the distance of α from the end of its piece, so nothing cancels.
void add_tet(std::array<Vec3, 4> p, std::array<double, 4> f, double vt, double g, const Bins& bins, Sums& s) {
  for (int i = 1; i < 4; ++i)  // sort by value (insertion sort of 4)
    for (int j = i; j > 0 && f[size_t(j)] < f[size_t(j - 1)]; --j) std::swap(f[size_t(j)], f[size_t(j - 1)]), std::swap(p[size_t(j)], p[size_t(j - 1)]);
  const int b0 = bins.first_above(f[0]);
  s.full[0] += vt;  // F ≥ α on the whole tet for α ≤ f0
  s.full[size_t(b0)] -= vt;
  if (b0 >= bins.n || bins.at(b0) >= f[3]) return;
  const double d10 = f[1] - f[0], d20 = f[2] - f[0], d30 = f[3] - f[0], d31 = f[3] - f[1], d32 = f[3] - f[2],
               h = f[2] - f[1];
  const double a1 = 3 * vt * g * d10 / (d20 * d30), v1 = vt * d10 * d10 / (d20 * d30);  // A and V at f1
  const double a2 = 3 * vt * g * d32 / (d30 * d31);                                      // A at f2
  double qb = 0, qc = 0;  // the middle piece: A(f1 + t) = a1 + qb t + qc t²
  if (h > 0) {
    const double am = 0.5 * (f[1] + f[2]);
    const Vec3 qa = crossing(p[0], p[2], f[0], f[2], am), qb0 = crossing(p[0], p[3], f[0], f[3], am),
               qc0 = crossing(p[1], p[3], f[1], f[3], am), qd = crossing(p[1], p[2], f[1], f[2], am);
    const double mid = 0.5 * norm(cross(qc0 - qa, qd - qb0));
    qc = 2 * (a2 + a1 - 2 * mid) / (h * h);
    qb = (a2 - a1 - qc * h * h) / h;
  }
  for (int b = b0; b < bins.n; ++b) {
    const double a = bins.at(b);
    if (a >= f[3]) break;
    double area, above;
    if (a <= f[1]) {
      const double t = a - f[0], r = t / d10;  // r in (0, 1]
      area = a1 * r * r;
      above = vt - v1 * r * r * r;
    } else if (a >= f[2]) {
      const double u = (f[3] - a) / d32;  // in (0, 1]
      area = a2 * u * u;
      above = vt * (d32 * d32 / (d30 * d31)) * u * u * u;
    } else {
      const double t = a - f[1];
      area = a1 + qb * t + qc * t * t;
      above = vt - v1 - (a1 * t + qb * t * t / 2 + qc * t * t * t / 3) / g;
    }
    s.area[size_t(b)] += area;
    s.grad[size_t(b)] += g * area;
    s.volume[size_t(b)] += std::max(above, 0.0);
  }
}

// The 6 Freudenthal tets of cell (i, j, k): corner 0 to corner 7 along each order of the axes.
void add_cell(const Volume& v, int64_t i, int64_t j, int64_t k, const Bins& bins, Sums& s) {
  double c[8];
  double lo = 1e300, hi = -1e300;
  for (int q = 0; q < 8; ++q) {
    c[q] = v.at(i + (q & 1), j + ((q >> 1) & 1), k + (q >> 2));
    lo = std::min(lo, c[q]), hi = std::max(hi, c[q]);
  }
  const double sp[3] = {v.spacing[0], v.spacing[1], v.spacing[2]};
  const double vt = sp[0] * sp[1] * sp[2] / 6.0;
  const int b0 = bins.first_above(lo);
  if (b0 >= bins.n || bins.at(b0) >= hi) {  // no isovalue strictly inside: whole-cell volumes only
    s.full[0] += 6 * vt;
    s.full[size_t(b0)] -= 6 * vt;
    return;
  }
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  const Vec3 o(double(i) * sp[0], double(j) * sp[1], double(k) * sp[2]);
  for (const auto& pm : perms) {
    std::array<Vec3, 4> p;
    std::array<double, 4> f;
    int corner = 0;
    Vec3 at = o, grad(0, 0, 0);
    p[0] = at, f[0] = c[0];
    for (int step = 0; step < 3; ++step) {
      const int a = pm[step];
      const int next = corner | (1 << a);
      Vec3 e(0, 0, 0);
      e[a] = sp[a];
      at = at + e;
      grad[a] = (c[next] - c[corner]) / sp[a];
      corner = next;
      p[size_t(step + 1)] = at, f[size_t(step + 1)] = c[corner];
    }
    add_tet(p, f, vt, norm(grad), bins, s);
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
  std::vector<Sums> per(tasks, Sums(nb));
  parallel_tasks(tasks, thread_count(), [&](int, size_t t) {
    for (int64_t k = int64_t(t) * kBlock; k < std::min(planes, int64_t(t + 1) * kBlock); ++k)
      for (int64_t j = 0; j + 1 < v.dims[1]; ++j)
        for (int64_t i = 0; i + 1 < v.dims[0]; ++i) add_cell(v, i, j, k, bins, per[t]);
  });
  Spectrum s;
  s.area.assign(nb, 0), s.volume.assign(nb, 0), s.gradient_integral.assign(nb, 0);
  std::vector<double> full(nb + 1, 0.0);
  for (const Sums& p : per)
    for (size_t b = 0; b < nb; ++b) {
      s.area[b] += p.area[b], s.volume[b] += p.volume[b], s.gradient_integral[b] += p.grad[b];
      full[b] += p.full[b];
    }
  double run = 0;
  for (size_t b = 0; b < nb; ++b) {
    s.isovalues.push_back(bins.at(int(b)));
    run += full[b];
    s.volume[b] += run;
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
