#include "synth/phantom.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace ivmesh {

namespace {

namespace g = phantom_geometry;

constexpr double kPi = std::numbers::pi;
// Block bounds and the fin's part outside the block.
constexpr double X0 = g::kBlockCentre[0] - g::kBlockHalf[0], X1 = g::kBlockCentre[0] + g::kBlockHalf[0];
constexpr double Y0 = g::kBlockCentre[1] - g::kBlockHalf[1], Y1 = g::kBlockCentre[1] + g::kBlockHalf[1];
constexpr double Z0 = g::kBlockCentre[2] - g::kBlockHalf[2], Z1 = g::kBlockCentre[2] + g::kBlockHalf[2];
constexpr double FX1 = g::kFinCentre[0] + g::kFinHalf[0];
constexpr double FY0 = g::kFinCentre[1] - g::kFinHalf[1], FY1 = g::kFinCentre[1] + g::kFinHalf[1];
constexpr double FZ0 = g::kFinCentre[2] - g::kFinHalf[2], FZ1 = g::kFinCentre[2] + g::kFinHalf[2];

// Exact box SDF, positive inside.
inline double box_in(double x, double y, double z, const double c[3], const double h[3]) {
  const double qx = std::abs(x - c[0]) - h[0], qy = std::abs(y - c[1]) - h[1], qz = std::abs(z - c[2]) - h[2];
  const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0), oz = std::max(qz, 0.0);
  const double outside = std::sqrt(ox * ox + oy * oy + oz * oz);
  const double inside = std::min(std::max(qx, std::max(qy, qz)), 0.0);
  return -(outside + inside);
}

// In-plane distance from (u, v) to the rectangle [u0,u1]×[v0,v1] (0 inside).
inline double rect2(double u, double v, double u0, double u1, double v0, double v1) {
  const double du = std::max({u0 - u, 0.0, u - u1}), dv = std::max({v0 - v, 0.0, v - v1});
  return std::sqrt(du * du + dv * dv);
}

inline double hyp(double a, double b) { return std::sqrt(a * a + b * b); }

}  // namespace

double phantom_sdf(Vec3 p) {
  const double block = box_in(p.x, p.y, p.z, g::kBlockCentre, g::kBlockHalf);
  const double hole = g::kHoleRadius - hyp(p.x - g::kHoleAxis[0], p.y - g::kHoleAxis[1]);
  const double cx = p.x - g::kCavityCentre[0], cy = p.y - g::kCavityCentre[1], cz = p.z - g::kCavityCentre[2];
  const double cavity = g::kCavityRadius - std::sqrt(cx * cx + (cy * cy + cz * cz));  // as make_phantom's rows
  const double fin = box_in(p.x, p.y, p.z, g::kFinCentre, g::kFinHalf);
  return std::max(std::min(block, std::min(-hole, -cavity)), fin);
}

double phantom_surface_distance(Vec3 p) {
  const double x = p.x, y = p.y, z = p.z;
  const double rho = hyp(x - g::kHoleAxis[0], y - g::kHoleAxis[1]);
  const bool in_disk = rho < g::kHoleRadius;
  double d = 1e300;
  // Block faces x = X0 (full) and x = X1 (less the fin's cross-section, where the fin attaches).
  d = std::min(d, hyp(x - X0, rect2(y, z, Y0, Y1, Z0, Z1)));
  {
    const bool in_fin = y > FY0 && y < FY1 && z > FZ0 && z < FZ1;
    const double inplane = in_fin ? std::min({y - FY0, FY1 - y, z - FZ0, FZ1 - z}) : rect2(y, z, Y0, Y1, Z0, Z1);
    d = std::min(d, hyp(x - X1, inplane));
  }
  // Faces y = Y0, Y1 (full).
  d = std::min(d, hyp(y - Y0, rect2(x, z, X0, X1, Z0, Z1)));
  d = std::min(d, hyp(y - Y1, rect2(x, z, X0, X1, Z0, Z1)));
  // Faces z = Z0, Z1, less the hole's disk (which lies inside the face).
  {
    const double inplane = in_disk ? g::kHoleRadius - rho : rect2(x, y, X0, X1, Y0, Y1);
    d = std::min(d, hyp(z - Z0, inplane));
    d = std::min(d, hyp(z - Z1, inplane));
  }
  // Hole wall: the cylinder between the two z faces.
  d = std::min(d, hyp(rho - g::kHoleRadius, std::max({Z0 - z, 0.0, z - Z1})));
  // Cavity sphere.
  {
    const double cx = x - g::kCavityCentre[0], cy = y - g::kCavityCentre[1], cz = z - g::kCavityCentre[2];
    d = std::min(d, std::abs(std::sqrt(cx * cx + cy * cy + cz * cz) - g::kCavityRadius));
  }
  // Fin faces outside the block: y = FY0, FY1; z = FZ0, FZ1; the end x = FX1.
  d = std::min(d, hyp(y - FY0, rect2(x, z, X1, FX1, FZ0, FZ1)));
  d = std::min(d, hyp(y - FY1, rect2(x, z, X1, FX1, FZ0, FZ1)));
  d = std::min(d, hyp(z - FZ0, rect2(x, y, X1, FX1, FY0, FY1)));
  d = std::min(d, hyp(z - FZ1, rect2(x, y, X1, FX1, FY0, FY1)));
  d = std::min(d, hyp(x - FX1, rect2(y, z, FY0, FY1, FZ0, FZ1)));
  return d;
}

double phantom_scale(int n) { return (double(n) - 1.0) / 2.0 - 2.0; }

Vec3 phantom_to_index(int n, Vec3 p) {
  const double c = (double(n) - 1.0) / 2.0, h = phantom_scale(n);
  return {c + h * p.x, c + h * p.y, c + h * p.z};
}

Vec3 phantom_to_normalized(int n, Vec3 q) {
  const double c = (double(n) - 1.0) / 2.0, inv = 1.0 / phantom_scale(n);  // as make_phantom
  return {(q.x - c) * inv, (q.y - c) * inv, (q.z - c) * inv};
}

double phantom_value(int n, Vec3 index_pos) {
  return phantom_scale(n) * phantom_sdf(phantom_to_normalized(n, index_pos));
}

double phantom_volume_normalized() {
  const double block = 8.0 * g::kBlockHalf[0] * g::kBlockHalf[1] * g::kBlockHalf[2];
  const double hole = kPi * g::kHoleRadius * g::kHoleRadius * (Z1 - Z0);
  const double cavity = 4.0 / 3.0 * kPi * g::kCavityRadius * g::kCavityRadius * g::kCavityRadius;
  const double fin_outside = (FX1 - X1) * (FY1 - FY0) * (FZ1 - FZ0);
  return block - hole - cavity + fin_outside;
}

double phantom_volume(int n) {
  const double h = phantom_scale(n);
  return h * h * h * phantom_volume_normalized();
}

PhantomTruth phantom_truth(int n) {
  PhantomTruth t;
  t.volume = phantom_volume(n);
  t.fin_thickness = 2.0 * g::kFinHalf[2] * phantom_scale(n);
  return t;
}

namespace {

// One row (fixed j, k) of the sampled phantom, bit-identical to h·phantom_sdf(p) per sample: the
// x-dependent parts are precomputed per column, and a hole/cavity/fin term is skipped only when a
// cheap bound proves it cannot change the min/max (with a margin, so rounding cannot matter).
struct RowTables {
  std::vector<double> bqx, fqx, hdx, cdx2;  // block/fin |x−c|−h, hole |dx|, cavity dx²
};

RowTables make_tables(size_t n, double c, double inv) {
  RowTables t;
  t.bqx.resize(n), t.fqx.resize(n), t.hdx.resize(n), t.cdx2.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const double x = (double(i) - c) * inv;
    t.bqx[i] = std::abs(x - g::kBlockCentre[0]) - g::kBlockHalf[0];
    t.fqx[i] = std::abs(x - g::kFinCentre[0]) - g::kFinHalf[0];
    const double hx = x - g::kHoleAxis[0], cx = x - g::kCavityCentre[0];
    t.hdx[i] = hx;
    t.cdx2[i] = cx * cx;
  }
  return t;
}

inline double box_from_q(double qx, double qy, double qz) {
  const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0), oz = std::max(qz, 0.0);
  const double outside = std::sqrt(ox * ox + oy * oy + oz * oz);
  const double inside = std::min(std::max(qx, std::max(qy, qz)), 0.0);
  return -(outside + inside);
}

void phantom_row(const RowTables& t, double y, double z, double h, float* row, size_t n) {
  constexpr double kMargin = 1e-9;
  const double bqy = std::abs(y - g::kBlockCentre[1]) - g::kBlockHalf[1];
  const double bqz = std::abs(z - g::kBlockCentre[2]) - g::kBlockHalf[2];
  const double fqy = std::abs(y - g::kFinCentre[1]) - g::kFinHalf[1];
  const double fqz = std::abs(z - g::kFinCentre[2]) - g::kFinHalf[2];
  const double hy = y - g::kHoleAxis[1];
  const double cy = y - g::kCavityCentre[1], cz = z - g::kCavityCentre[2];
  const double cyz2 = cy * cy + cz * cz, cyz = std::sqrt(cyz2);
  for (size_t i = 0; i < n; ++i) {
    double m = box_from_q(t.bqx[i], bqy, bqz);
    // −hole = ρ − r ≥ max(|dx|, |dy|) − r; −cavity = |d| − r ≥ |(dy, dz)| − r.
    if (std::max(std::abs(t.hdx[i]), std::abs(hy)) - g::kHoleRadius < m + kMargin)
      m = std::min(m, -(g::kHoleRadius - hyp(t.hdx[i], hy)));
    if (cyz - g::kCavityRadius < m + kMargin)
      m = std::min(m, -(g::kCavityRadius - std::sqrt(t.cdx2[i] + cyz2)));
    // fin ≤ −max(q) (the box SDF is at least its largest axis excess).
    if (-std::max(t.fqx[i], std::max(fqy, fqz)) > m - kMargin) m = std::max(m, box_from_q(t.fqx[i], fqy, fqz));
    row[i] = float(h * m);
  }
}

}  // namespace

Volume make_phantom(int n) {
  if (n < kPhantomMinSize || n > kPhantomMaxSize)
    throw usage_error("phantom: size " + std::to_string(n) + " is out of range [" +
                      std::to_string(kPhantomMinSize) + ", " + std::to_string(kPhantomMaxSize) + "]");
  Volume v = make_volume(n, n, n);
  const double c = (double(n) - 1.0) / 2.0, h = phantom_scale(n), inv = 1.0 / h;
  const size_t nn = size_t(n);
  const RowTables tables = make_tables(nn, c, inv);
  parallel_slabs(nn, thread_count(), [&](int, size_t k0, size_t k1) {
    for (size_t k = k0; k < k1; ++k) {
      const double z = (double(k) - c) * inv;
      for (size_t j = 0; j < nn; ++j)
        phantom_row(tables, (double(j) - c) * inv, z, h, v.data.data() + (k * nn + j) * nn, nn);
    }
  });
  return v;
}

std::vector<Vec3> phantom_surface_points(int per_piece) {
  std::vector<Vec3> out;
  if (per_piece < 1) return out;
  const int m = std::max(1, int(std::ceil(std::sqrt(double(per_piece)))));
  auto keep = [&](Vec3 p) {
    if (std::abs(phantom_sdf(p)) < 1e-12) out.push_back(p);
  };
  // A rectangle on the plane axis = w, spanned by the other two axes (a, b) over the given ranges.
  auto rect = [&](int axis, double w, double a0, double a1, double b0, double b1) {
    const int ia = (axis + 1) % 3, ib = (axis + 2) % 3;
    for (int s = 0; s < m; ++s)
      for (int t = 0; t < m; ++t) {
        Vec3 p;
        p[axis] = w;
        p[ia] = a0 + (a1 - a0) * (s + 0.5) / m;
        p[ib] = b0 + (b1 - b0) * (t + 0.5) / m;
        keep(p);
      }
  };
  // rect's (a, b) are the cyclic successors of the axis: x → (y, z), y → (z, x), z → (x, y).
  rect(0, X0, Y0, Y1, Z0, Z1);
  rect(0, X1, Y0, Y1, Z0, Z1);
  rect(1, Y0, Z0, Z1, X0, X1);
  rect(1, Y1, Z0, Z1, X0, X1);
  rect(2, Z0, X0, X1, Y0, Y1);
  rect(2, Z1, X0, X1, Y0, Y1);
  rect(1, FY0, FZ0, FZ1, X1, FX1);
  rect(1, FY1, FZ0, FZ1, X1, FX1);
  rect(2, FZ0, X1, FX1, FY0, FY1);
  rect(2, FZ1, X1, FX1, FY0, FY1);
  rect(0, FX1, FY0, FY1, FZ0, FZ1);
  for (int s = 0; s < m; ++s)  // hole wall
    for (int t = 0; t < m; ++t) {
      const double a = 2.0 * kPi * (s + 0.5) / m, zz = Z0 + (Z1 - Z0) * (t + 0.5) / m;
      keep({g::kHoleAxis[0] + g::kHoleRadius * std::cos(a), g::kHoleAxis[1] + g::kHoleRadius * std::sin(a), zz});
    }
  const double golden = kPi * (3.0 - std::sqrt(5.0));  // cavity: a Fibonacci sphere
  for (int s = 0; s < per_piece; ++s) {
    const double zz = 1.0 - 2.0 * (s + 0.5) / per_piece, r = std::sqrt(std::max(0.0, 1.0 - zz * zz));
    const double a = golden * s;
    keep({g::kCavityCentre[0] + g::kCavityRadius * r * std::cos(a),
          g::kCavityCentre[1] + g::kCavityRadius * r * std::sin(a), g::kCavityCentre[2] + g::kCavityRadius * zz});
  }
  return out;
}

}  // namespace ivmesh
