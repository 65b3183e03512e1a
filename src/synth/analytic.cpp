#include "synth/analytic.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "synth/phantom.hpp"

namespace ivmesh {

namespace {

constexpr double kPi = std::numbers::pi;

Vec3 to_phys(const Grid& g, Vec3 idx) { return {idx.x * g.spacing[0], idx.y * g.spacing[1], idx.z * g.spacing[2]}; }

void check_grid(const Grid& g, const std::string& what) {
  for (int a = 0; a < 3; ++a) {
    if (g.dims[a] < 2) throw usage_error(what + ": every dimension needs at least 2 samples");
    if (!(g.spacing[a] > 0) || !std::isfinite(g.spacing[a])) throw usage_error(what + ": spacing must be positive");
  }
}

// The physical bounding box centre ± half must stay ≥ 2 voxels inside the volume on every axis.
void check_margin(const Grid& g, Vec3 centre, Vec3 half, const std::string& what) {
  for (int a = 0; a < 3; ++a) {
    const double lo = (centre[a] - half[a]) / g.spacing[a], hi = (centre[a] + half[a]) / g.spacing[a];
    if (!(half[a] > 0) || lo < 2.0 - 1e-9 || hi > double(g.dims[a] - 1) - 2.0 + 1e-9) {
      std::ostringstream o;
      o << what << ": the shape does not fit 2 voxels inside the " << g.dims[0] << "x" << g.dims[1] << "x"
        << g.dims[2] << " grid";
      throw usage_error(o.str());
    }
  }
}

AnalyticCase base_case(const std::string& name, const Grid& g, std::function<double(Vec3)> field_phys) {
  AnalyticCase c;
  c.name = name;
  Grid grid = g;
  c.field = [grid, f = std::move(field_phys)](Vec3 idx) { return f(to_phys(grid, idx)); };
  c.volume = sample_field(g, c.field);
  return c;
}

// Midpoint-rule volume of {lo ≤ F ≤ hi} for a separable-trig sheet over the grid's box: tables of
// sin/cos per axis make each sub-sample a few multiplies.
double periodic_volume(const Grid& g, double period, double lo, double hi, bool gyroid) {
  constexpr int m = 256;
  const Vec3 c = grid_centre(g);
  double ext[3];
  std::vector<double> s[3], co[3];
  for (int a = 0; a < 3; ++a) {
    ext[a] = double(g.dims[a] - 1) * g.spacing[a];
    s[a].resize(m);
    co[a].resize(m);
    for (int i = 0; i < m; ++i) {
      const double u = 2.0 * kPi * (ext[a] * (i + 0.5) / m - c[a]) / period;
      s[a][size_t(i)] = std::sin(u);
      co[a][size_t(i)] = std::cos(u);
    }
  }
  const int slabs = thread_count();
  std::vector<int64_t> counts(size_t(slabs), 0);
  parallel_slabs(m, slabs, [&](int slab, size_t k0, size_t k1) {
    int64_t n = 0;
    for (size_t k = k0; k < k1; ++k)
      for (size_t j = 0; j < size_t(m); ++j)
        for (size_t i = 0; i < size_t(m); ++i) {
          const double f = gyroid ? s[0][i] * co[1][j] + s[1][j] * co[2][k] + s[2][k] * co[0][i]
                                  : co[0][i] + co[1][j] + co[2][k];
          n += (f >= lo && f <= hi) ? 1 : 0;
        }
    counts[size_t(slab)] = n;
  });
  int64_t total = 0;
  for (int64_t n : counts) total += n;
  return double(total) / (double(m) * m * m) * ext[0] * ext[1] * ext[2];
}

AnalyticCase make_periodic(const Grid& g, double period, double t, bool gyroid) {
  const std::string what = gyroid ? "gyroid" : "schwarz_p";
  check_grid(g, what);
  if (!(period > 0) || !(t > 0)) throw usage_error(what + ": period and thickness must be positive");
  const Vec3 c = grid_centre(g);
  const double w = 2.0 * kPi / period;
  AnalyticCase out = base_case(what, g, [c, w, gyroid](Vec3 p) {
    const double u = w * (p.x - c.x), v = w * (p.y - c.y), q = w * (p.z - c.z);
    return gyroid ? std::sin(u) * std::cos(v) + std::sin(v) * std::cos(q) + std::sin(q) * std::cos(u)
                  : std::cos(u) + std::cos(v) + std::cos(q);
  });
  out.iso = -t;
  out.iso2 = t;
  out.interval = true;
  out.cut_by_edge = true;
  out.volume_exact = periodic_volume(g, period, -t, t, gyroid);
  out.volume_numeric = true;
  return out;
}

// Trilinear interpolant of a volume at an index position (clamped into the volume).
double trilinear(const Volume& v, Vec3 p) {
  double f[3];
  int64_t i0[3];
  for (int a = 0; a < 3; ++a) {
    const double x = std::clamp(p[a], 0.0, double(v.dims[a] - 1));
    i0[a] = std::min<int64_t>(int64_t(std::floor(x)), v.dims[a] - 2);
    f[a] = x - double(i0[a]);
  }
  double r = 0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double w = (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]);
    r += w * v.at(i0[0] + dx, i0[1] + dy, i0[2] + dz);
  }
  return r;
}

// Volume of {F ≥ α} in the Fig. 11 cell, F = −1 + 2[(1−x)(1−y)(1−z) + xyz]. F is linear in z for
// fixed (x, y), so the z-extent is exact and a 2000² midpoint rule over (x, y) does the rest.
double fig11_cell_volume(double alpha) {
  constexpr int m = 2000;
  double sum = 0;
  for (int j = 0; j < m; ++j) {
    const double y = (j + 0.5) / m;
    double row = 0;
    for (int i = 0; i < m; ++i) {
      const double x = (i + 0.5) / m;
      const double a = -1.0 + 2.0 * (1 - x) * (1 - y), b = 2.0 * (x * y - (1 - x) * (1 - y));
      double len;
      if (b == 0) len = a >= alpha ? 1.0 : 0.0;
      else if (b > 0) len = std::clamp(1.0 - (alpha - a) / b, 0.0, 1.0);
      else len = std::clamp((alpha - a) / b, 0.0, 1.0);
      row += len;
    }
    sum += row;
  }
  return sum / (double(m) * m);
}

// Volume of {−1 + 2xyz ≥ α} in the unit cube (one positive corner): with k = (1+α)/2 and
// s = ln(1/k), −ln x etc. are Exp(1), so the volume is P(Gamma(3) ≤ s) = 1 − k(1 + s + s²/2).
double single_corner_volume(double alpha) {
  const double k = (1.0 + alpha) / 2.0;
  if (k <= 0) return 1.0;
  if (k >= 1) return 0.0;
  const double s = std::log(1.0 / k);
  return 1.0 - k * (1.0 + s + 0.5 * s * s);
}

void fig11_truth(AnalyticCase& c, bool tunnel) {
  c.iso = tunnel ? kFig11IsoTunnel : kFig11IsoDisks;
  c.components = tunnel ? 1 : 2;
  c.genus = tunnel ? std::vector<int>{0} : std::vector<int>{0, 0};
  c.pieces = tunnel ? 1 : 2;
  c.volume_numeric = true;
  const Volume vol = c.volume;
  c.field = [vol](Vec3 p) { return trilinear(vol, p); };
}

}  // namespace

Vec3 grid_centre(const Grid& g) {
  return {0.5 * double(g.dims[0] - 1) * g.spacing[0], 0.5 * double(g.dims[1] - 1) * g.spacing[1],
          0.5 * double(g.dims[2] - 1) * g.spacing[2]};
}

Volume sample_field(const Grid& grid, const std::function<double(Vec3)>& f) {
  Volume v = make_volume(grid.dims[0], grid.dims[1], grid.dims[2]);
  v.spacing = grid.spacing;
  const size_t nx = size_t(grid.dims[0]), ny = size_t(grid.dims[1]), nz = size_t(grid.dims[2]);
  parallel_slabs(nz, thread_count(), [&](int, size_t k0, size_t k1) {
    for (size_t k = k0; k < k1; ++k)
      for (size_t j = 0; j < ny; ++j) {
        float* row = v.data.data() + (k * ny + j) * nx;
        for (size_t i = 0; i < nx; ++i) row[i] = float(f(Vec3(double(i), double(j), double(k))));
      }
  });
  return v;
}

double box_sdf_inside(Vec3 p, Vec3 c, Vec3 h) {
  const double qx = std::abs(p.x - c.x) - h.x, qy = std::abs(p.y - c.y) - h.y, qz = std::abs(p.z - c.z) - h.z;
  const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0), oz = std::max(qz, 0.0);
  return -(std::sqrt(ox * ox + oy * oy + oz * oz) + std::min(std::max(qx, std::max(qy, qz)), 0.0));
}

double quadrature_volume(const std::function<double(Vec3)>& f, Vec3 extent, double lo, double hi,
                         std::array<int, 3> samples) {
  for (int a = 0; a < 3; ++a)
    if (samples[size_t(a)] < 1) throw usage_error("quadrature_volume: sample counts must be positive");
  const int slabs = thread_count();
  std::vector<int64_t> counts(size_t(slabs), 0);
  const size_t mx = size_t(samples[0]), my = size_t(samples[1]), mz = size_t(samples[2]);
  parallel_slabs(mz, slabs, [&](int slab, size_t k0, size_t k1) {
    int64_t n = 0;
    for (size_t k = k0; k < k1; ++k)
      for (size_t j = 0; j < my; ++j)
        for (size_t i = 0; i < mx; ++i) {
          const double v = f({extent.x * (double(i) + 0.5) / double(mx), extent.y * (double(j) + 0.5) / double(my),
                              extent.z * (double(k) + 0.5) / double(mz)});
          n += (v >= lo && v <= hi) ? 1 : 0;
        }
    counts[size_t(slab)] = n;
  });
  int64_t total = 0;
  for (int64_t n : counts) total += n;
  return double(total) / (double(mx) * double(my) * double(mz)) * extent.x * extent.y * extent.z;
}

AnalyticCase make_sphere(const Grid& g, double r) {
  check_grid(g, "sphere");
  const Vec3 c = grid_centre(g);
  check_margin(g, c, {r, r, r}, "sphere");
  AnalyticCase out = base_case("sphere", g, [c, r](Vec3 p) { return r - norm(p - c); });
  out.components = 1;
  out.genus = {0};
  out.pieces = 1;
  out.volume_exact = 4.0 / 3.0 * kPi * r * r * r;
  out.distance_to_surface = [c, r, g](Vec3 idx) { return std::abs(norm(to_phys(g, idx) - c) - r); };
  return out;
}

AnalyticCase make_torus(const Grid& g, double R, double r) {
  check_grid(g, "torus");
  if (!(r > 0) || !(R > r)) throw usage_error("torus: needs radii R > r > 0");
  const Vec3 c = grid_centre(g);
  check_margin(g, c, {R + r, R + r, r}, "torus");
  auto tube = [c, R](Vec3 p) {
    const Vec3 d = p - c;
    return std::hypot(std::hypot(d.x, d.y) - R, d.z);
  };
  AnalyticCase out = base_case("torus", g, [tube, r](Vec3 p) { return r - tube(p); });
  out.components = 1;
  out.genus = {1};
  out.pieces = 1;
  out.volume_exact = 2.0 * kPi * kPi * R * r * r;
  out.distance_to_surface = [tube, r, g](Vec3 idx) { return std::abs(tube(to_phys(g, idx)) - r); };
  return out;
}

AnalyticCase make_genus3(const Grid& g) {
  check_grid(g, "genus3");
  double L = 1e300;
  for (int a = 0; a < 3; ++a) L = std::min(L, double(g.dims[a] - 1) * g.spacing[a]);
  const Vec3 c = grid_centre(g);
  const Vec3 half{0.4 * L, 0.25 * L, 0.12 * L};
  const double rr = 0.06 * L, rh = 0.07 * L, hz = half.z;
  const Vec3 inner{half.x - rr, half.y - rr, half.z - rr};
  check_margin(g, c, half, "genus3");
  const std::array<double, 3> hx{-0.22 * L, 0.0, 0.22 * L};
  // Rounded plate, positive inside: exact (a box dilated by rr).
  auto plate = [c, inner, rr](Vec3 p) { return rr + box_sdf_inside(p, c, inner); };
  auto rho = [c, hx](Vec3 p, int i) { return std::hypot(p.x - c.x - hx[size_t(i)], p.y - c.y); };
  AnalyticCase out = base_case("genus3", g, [plate, rho, rh](Vec3 p) {
    double f = plate(p);
    for (int i = 0; i < 3; ++i) f = std::min(f, rho(p, i) - rh);
    return f;
  });
  out.components = 1;
  out.genus = {3};
  out.pieces = 1;
  const double Lx = 2 * inner.x, Ly = 2 * inner.y, Lz = 2 * inner.z;
  out.volume_exact = Lx * Ly * Lz + 2 * rr * (Lx * Ly + Ly * Lz + Lz * Lx) + kPi * rr * rr * (Lx + Ly + Lz) +
                     4.0 / 3.0 * kPi * rr * rr * rr - 3.0 * kPi * rh * rh * (2.0 * hz);
  // Exact distance: inside a hole's cylinder the nearest boundary point is on that hole's wall
  // (every other boundary point lies outside the cylinder with |z| ≤ hz); outside all cylinders,
  // the nearest point of the rounded box's surface is never inside a removed disk, so the
  // distance is the smaller of that and the walls'.
  out.distance_to_surface = [plate, rho, rh, hz, c, g](Vec3 idx) {
    const Vec3 p = to_phys(g, idx);
    const double dz = std::max(std::abs(p.z - c.z) - hz, 0.0);
    double walls = 1e300;
    for (int i = 0; i < 3; ++i) {
      const double r = rho(p, i);
      const double w = std::hypot(r - rh, dz);
      if (r < rh) return w;
      walls = std::min(walls, w);
    }
    return std::min(std::abs(plate(p)), walls);
  };
  return out;
}

AnalyticCase make_shell(const Grid& g, double r1, double r2) {
  check_grid(g, "shell");
  if (!(r1 > 0) || !(r2 > r1)) throw usage_error("shell: needs radii r2 > r1 > 0");
  const Vec3 c = grid_centre(g);
  check_margin(g, c, {r2, r2, r2}, "shell");
  AnalyticCase out = base_case("shell", g, [c](Vec3 p) { return norm(p - c); });
  out.iso = r1;
  out.iso2 = r2;
  out.interval = true;
  out.components = 2;
  out.genus = {0, 0};
  out.pieces = 1;
  out.volume_exact = 4.0 / 3.0 * kPi * (r2 * r2 * r2 - r1 * r1 * r1);
  out.distance_to_surface = [c, r1, r2, g](Vec3 idx) {
    const double d = norm(to_phys(g, idx) - c);
    return std::min(std::abs(d - r1), std::abs(d - r2));
  };
  return out;
}

AnalyticCase make_box(const Grid& g, Vec3 half, Vec3 offset) {
  check_grid(g, "box");
  const Vec3 c = grid_centre(g) + offset;
  check_margin(g, c, half, "box");
  AnalyticCase out = base_case("box", g, [c, half](Vec3 p) { return box_sdf_inside(p, c, half); });
  out.components = 1;
  out.genus = {0};
  out.pieces = 1;
  out.volume_exact = 8.0 * half.x * half.y * half.z;
  out.distance_to_surface = [c, half, g](Vec3 idx) { return std::abs(box_sdf_inside(to_phys(g, idx), c, half)); };
  return out;
}

AnalyticCase make_gyroid(const Grid& g, double period, double t) { return make_periodic(g, period, t, true); }
AnalyticCase make_schwarz_p(const Grid& g, double period, double t) { return make_periodic(g, period, t, false); }

AnalyticCase make_fig11_cell(bool tunnel) {
  AnalyticCase c;
  c.name = tunnel ? "fig11_cell_tunnel" : "fig11_cell_disks";
  c.volume = make_volume(2, 2, 2);
  for (float& f : c.volume.data) f = -1.0f;
  c.volume.at(0, 0, 0) = 1.0f;
  c.volume.at(1, 1, 1) = 1.0f;
  fig11_truth(c, tunnel);
  c.cut_by_edge = true;
  c.volume_exact = fig11_cell_volume(c.iso);
  return c;
}

AnalyticCase make_fig11_padded(bool tunnel) {
  AnalyticCase c;
  c.name = tunnel ? "fig11_padded_tunnel" : "fig11_padded_disks";
  c.volume = make_volume(4, 4, 4);
  for (float& f : c.volume.data) f = -1.0f;
  c.volume.at(1, 1, 1) = 1.0f;
  c.volume.at(2, 2, 2) = 1.0f;
  fig11_truth(c, tunnel);
  // Each positive sample has 7 cells of its own (one positive corner) besides the shared one.
  c.volume_exact = fig11_cell_volume(c.iso) + 14.0 * single_corner_volume(c.iso);
  return c;
}

AnalyticCase make_phantom_case(int n) {
  AnalyticCase c;
  c.name = "phantom";
  c.volume = make_phantom(n);
  const PhantomTruth t = phantom_truth(n);
  c.components = t.components;
  c.genus = t.genus;
  c.pieces = t.pieces;
  c.volume_exact = t.volume;
  c.field = [n](Vec3 idx) { return phantom_value(n, idx); };
  const double h = phantom_scale(n);
  c.distance_to_surface = [n, h](Vec3 idx) { return h * phantom_surface_distance(phantom_to_normalized(n, idx)); };
  return c;
}

std::vector<AnalyticCase> analytic_catalogue(int64_t n) {
  if (n < 33) throw usage_error("analytic_catalogue: needs n ≥ 33");
  const double e = double(n - 1);
  std::vector<AnalyticCase> out;
  out.push_back(make_sphere(n, 0.3 * e));
  out.push_back(make_torus(n, 0.25 * e, 0.1 * e));
  out.push_back(make_genus3(n));
  out.push_back(make_shell(n, 0.15 * e, 0.35 * e));
  out.push_back(make_box(n, {0.3 * e, 0.25 * e, 0.2 * e}, {0.3, 0.2, 0.1}));
  // Periods that are not a whole number of samples and non-round thicknesses: with a period of
  // exactly 24 samples, say, many samples would sit exactly on F = ±t (cos 60° = ½).
  out.push_back(make_gyroid(cube_grid(n), e / 2.2, 0.35));
  out.push_back(make_schwarz_p(cube_grid(n), e / 2.2, 0.45));
  out.push_back(make_phantom_case(int(std::min<int64_t>(n, kPhantomMaxSize))));
  out.push_back(make_fig11_cell(false));
  out.push_back(make_fig11_cell(true));
  out.push_back(make_fig11_padded(false));
  out.push_back(make_fig11_padded(true));
  return out;
}

}  // namespace ivmesh
