// iso_distance_vox: how far the boundary vertices lie from their isosurface, in voxels. The
// first-order estimate |F − α| / |∇F| (F the trilinear interpolant, ∇F its exact gradient in index
// units) is cheap but overshoots where |∇F| is small, e.g. on the noisy plateaus of CT; so each vertex
// also walks the line through it along ±∇F to the first crossing of F = α and bisects it, and where
// that crossing is more than a quarter voxel away (a slanted gradient, a missed thin feature) looks
// for a nearer crossing on a fine lattice of the cells around it. Both find points of the isosurface,
// so the distance reported in max/mean is an upper bound on the true one; vertices with no crossing
// within reach keep the first-order estimate and are counted as `unbracketed`. See checker.hpp for
// which vertices are measured against which isovalue.
#include <algorithm>
#include <cmath>

#include "check/check_internal.hpp"
#include "core/field.hpp"

namespace ivmesh::check_detail {

namespace {

// How far x lies outside [lo, up] (0 inside); an infinite end stands for the clamped field's ray
// beyond the outer samples.
double gap(double x, double lo, double up) { return std::max({lo - x, 0.0, x - up}); }

// Distance from p along the unit direction u to the first point where F − α changes sign, or −1 when
// there is none within `reach` voxels inside the image extent. Steps of 1/8 voxel, then bisection.
// Beyond the outer samples F is the clamped field F(clamp(q)), as trilinear_value and the mesher have it.
double crossing_along(const Volume& vol, const Vec3& p, const Vec3& u, double alpha, double f0, double reach) {
  constexpr double step = 0.125;
  auto inside = [&](const Vec3& q) {  // the image extent: half a voxel beyond the outer samples
    for (int a = 0; a < 3; ++a)
      if (!(q[a] >= -0.5 && q[a] <= double(vol.dims[size_t(a)]) - 0.5)) return false;
    return true;
  };
  const bool above = f0 > alpha;
  double t0 = 0;
  for (double t1 = step; t0 < reach; t0 = t1, t1 += step) {
    const Vec3 q = p + t1 * u;
    if (!inside(q)) return -1;
    const double f = trilinear_value(vol, q);
    if ((f > alpha) == above && f != alpha) continue;
    double lo = t0, hi = t1;  // F − α keeps the sign of f0 at lo and not at hi
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double fm = trilinear_value(vol, p + mid * u);
      ((fm > alpha) == above && fm != alpha ? lo : hi) = mid;
    }
    return hi;
  }
  return -1;
}

// Distance from p to the nearest point of F = α that lies on the edges of an 8×8×8 sub-lattice of
// the cells within `radius` voxels, or +∞ when there is none. The trilinear interpolant is linear
// along every axis-parallel line, so each such crossing is exactly on the isosurface: the result is
// an upper bound on the true distance, within about one sub-cell diagonal (0.22 voxel) of it.
// Cells are visited in shells of growing Chebyshev radius around p's cell and skipped when their box
// is farther than the best crossing so far, or when their corners do not straddle α. Outside the
// sample box the field is clamped, so a crossing on the box's face stands for the whole ray out of it
// (the vertices on the image extent's faces, half a voxel out, are measured to that ray).
double nearest_on_sublattice(const Volume& vol, const Vec3& p, double alpha, double radius) {
  constexpr int n = 8;
  int64_t home[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    if (vol.dims[size_t(a)] < 2) return INFINITY;
    hi[a] = vol.dims[size_t(a)] - 2;
    home[a] = std::clamp<int64_t>(int64_t(std::floor(p[a])), 0, hi[a]);
  }
  double best2 = radius * radius;
  double best = radius;
  bool found = false;
  const int64_t R = int64_t(std::ceil(radius)) + 1;
  double f[n + 1][n + 1][n + 1];
  for (int64_t r = 0; r <= R && double(r - 1) < best; ++r)
    for (int64_t dk = -r; dk <= r; ++dk)
      for (int64_t dj = -r; dj <= r; ++dj)
        for (int64_t di = -r; di <= r; ++di) {
          if (std::max({std::llabs(di), std::llabs(dj), std::llabs(dk)}) != r) continue;
          const int64_t c[3] = {home[0] + di, home[1] + dj, home[2] + dk};
          if (c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] > hi[0] || c[1] > hi[1] || c[2] > hi[2]) continue;
          double box2 = 0;
          for (int a = 0; a < 3; ++a) {
            const double g = gap(p[a], c[a] == 0 ? -INFINITY : double(c[a]), c[a] == hi[a] ? INFINITY : double(c[a] + 1));
            box2 += g * g;
          }
          if (box2 >= best2) continue;
          double v[2][2][2], lo = INFINITY, up = -INFINITY;
          for (int z = 0; z < 2; ++z)
            for (int y = 0; y < 2; ++y)
              for (int x = 0; x < 2; ++x) {
                v[z][y][x] = double(vol.at(c[0] + x, c[1] + y, c[2] + z));
                lo = std::min(lo, v[z][y][x]);
                up = std::max(up, v[z][y][x]);
              }
          if (!(lo <= alpha && alpha <= up)) continue;
          // The trilinear interpolant of this cell's corners, written out rather than 729 calls of
          // trilinear_value: its locate() per point cost 1 CPU-s more on the MRI's check.
          for (int z = 0; z <= n; ++z)
            for (int y = 0; y <= n; ++y)
              for (int x = 0; x <= n; ++x) {
                const double u = double(x) / n, w = double(y) / n, t = double(z) / n;
                const double a0 = v[0][0][0] + u * (v[0][0][1] - v[0][0][0]);
                const double a1 = v[0][1][0] + u * (v[0][1][1] - v[0][1][0]);
                const double a2 = v[1][0][0] + u * (v[1][0][1] - v[1][0][0]);
                const double a3 = v[1][1][0] + u * (v[1][1][1] - v[1][1][0]);
                const double b0 = a0 + w * (a1 - a0), b1 = a2 + w * (a3 - a2);
                f[z][y][x] = b0 + t * (b1 - b0) - alpha;
              }
          auto consider = [&](double x, double y, double z) {
            const double q[3] = {double(c[0]) + x / n, double(c[1]) + y / n, double(c[2]) + z / n};
            double d2 = 0;
            for (int a = 0; a < 3; ++a) {  // distance to q's preimage under the clamp
              const double g = gap(p[a], q[a] <= 0 ? -INFINITY : q[a], q[a] >= double(hi[a] + 1) ? INFINITY : q[a]);
              d2 += g * g;
            }
            if (d2 < best2) {
              best2 = d2;
              best = std::sqrt(d2);
              found = true;
            }
          };
          // Along each axis-parallel sub-edge whose ends differ in sign (or touch zero): the crossing.
          for (int z = 0; z <= n; ++z)
            for (int y = 0; y <= n; ++y)
              for (int x = 0; x <= n; ++x) {
                const double f0 = f[z][y][x];
                if (f0 == 0) consider(x, y, z);
                if (x < n && (f0 < 0) != (f[z][y][x + 1] < 0)) consider(x + f0 / (f0 - f[z][y][x + 1]), y, z);
                if (y < n && (f0 < 0) != (f[z][y + 1][x] < 0)) consider(x, y + f0 / (f0 - f[z][y + 1][x]), z);
                if (z < n && (f0 < 0) != (f[z + 1][y][x] < 0)) consider(x, y, z + f0 / (f0 - f[z + 1][y][x]));
              }
        }
  return found ? best : INFINITY;
}

}  // namespace

nlohmann::json iso_distance(const Mesh& m, const std::vector<BFace>& faces, const std::vector<int32_t>& face_tag,
                            const Volume& vol, double iso1, std::optional<double> iso2) {
  const size_t nv = m.num_vertices();
  // Per vertex: bit 0 on a tag-1 face, bit 1 on tag 2, bit 2 on tag 3/4, bit 3 on an untagged face.
  std::vector<uint8_t> flags(nv, 0);
  for (size_t f = 0; f < faces.size(); ++f) {
    const int32_t t = face_tag[f];
    const uint8_t bit = t == 1 ? 1 : t == 2 ? 2 : (t == 3 || t == 4) ? 4 : 8;
    for (int i = 0; i < faces[f].nv(); ++i) flags[faces[f].v[size_t(i)]] |= bit;
  }
  // Inverse of A = direction · diag(spacing): idx = A⁻¹ (p − origin).
  double A[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) A[r][c] = vol.direction[size_t(r)][size_t(c)] * vol.spacing[size_t(c)];
  const double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                     A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                     A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  if (!(std::fabs(det) > 0) || !std::isfinite(det))
    throw input_error("check: the volume's direction·spacing matrix is singular");
  double inv[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv[r][c] = (A[r1][c1] * A[r2][c2] - A[r1][c2] * A[r2][c1]) / det;
    }
  std::vector<double> dist(nv, -1.0);  // −1: not measured, −2: flat gradient
  std::vector<double> first(nv, -1.0);  // first-order estimate, where measured
  std::vector<uint8_t> unbracketed(nv, 0);
  const int slabs = std::max(1, std::min(thread_count(), int(nv / 16384 + 1)));
  parallel_slabs(nv, slabs, [&](int, size_t v0, size_t v1) {
    for (size_t v = v0; v < v1; ++v) {
      const uint8_t f = flags[v];
      if (!f) continue;
      double alphas[2];
      int na = 0;
      if (f & 1) alphas[na++] = iso1;
      if ((f & 2) && iso2) alphas[na++] = *iso2;
      if (na == 0) {
        if (f & 4) continue;  // only on the outer boundary / volume edge
        if (f & 2) continue;  // tag 2 without an iso2
        alphas[na++] = iso1;
        if (iso2) alphas[na++] = *iso2;
      }
      const double d[3] = {m.x[v] - vol.origin[0], m.y[v] - vol.origin[1], m.z[v] - vol.origin[2]};
      Vec3 p;
      for (int r = 0; r < 3; ++r) p[r] = inv[r][0] * d[0] + inv[r][1] * d[1] + inv[r][2] * d[2];
      const double F = trilinear_value(vol, p);
      const Vec3 grad = interpolant_gradient_index(vol, p);
      const double g = norm(grad);
      double best = INFINITY;
      for (int i = 0; i < na; ++i) best = std::min(best, std::fabs(F - alphas[i]));
      if (best == 0) {
        dist[v] = first[v] = 0;
        continue;
      }
      if (!(g > 0) || !std::isfinite(best / g)) {
        dist[v] = -2;
        continue;
      }
      first[v] = best / g;
      // Look a little past the first-order estimate, at least 2 and at most 8 voxels.
      const double reach = std::clamp(2 * first[v], 2.0, 8.0);
      // The walk follows the clamped field: beyond the outer samples it is constant across the face.
      Vec3 dir = grad;
      for (int a = 0; a < 3; ++a)
        if (p[a] < 0 || p[a] > double(vol.dims[size_t(a)] - 1)) dir[a] = 0;
      const double dn = norm(dir);
      const Vec3 u = dn > 0 ? (1 / dn) * dir : (1 / g) * grad, w = -1.0 * u;
      double line = INFINITY;
      for (int i = 0; i < na; ++i)
        for (const Vec3* way : {&u, &w}) {
          const double t = crossing_along(vol, p, *way, alphas[i], F, std::min(reach, line));
          if (t >= 0) line = std::min(line, t);
        }
      // Where the line's answer is not clearly small (a slanted or missed crossing), search the
      // cells around v for a nearer point of the isosurface.
      if (!(line <= 0.25))
        for (int i = 0; i < na; ++i)
          line = std::min(line, nearest_on_sublattice(vol, p, alphas[i], std::min(line, 8.0)));
      if (std::isfinite(line)) {
        dist[v] = line;
      } else {
        dist[v] = first[v];
        unbracketed[v] = 1;
      }
    }
  });
  double mx = 0, sum = 0, fmx = 0, fsum = 0;
  size_t count = 0, flat = 0, nunbracketed = 0;
  for (size_t v = 0; v < nv; ++v) {
    if (dist[v] == -2) ++flat;
    if (dist[v] < 0) continue;
    mx = std::max(mx, dist[v]);
    sum += dist[v];
    fmx = std::max(fmx, first[v]);
    fsum += first[v];
    nunbracketed += unbracketed[v];
    ++count;
  }
  nlohmann::json j;
  j["max"] = count ? nlohmann::json(mx) : nlohmann::json(nullptr);
  j["mean"] = count ? nlohmann::json(sum / double(count)) : nlohmann::json(nullptr);
  j["count"] = count;
  j["flat"] = flat;
  j["unbracketed"] = nunbracketed;
  j["first_order_max"] = count ? nlohmann::json(fmx) : nlohmann::json(nullptr);
  j["first_order_mean"] = count ? nlohmann::json(fsum / double(count)) : nlohmann::json(nullptr);
  j["method"] = "gradient_line_then_sublattice";
  j["gradient"] = "interpolant_gradient_index";
  return j;
}

}  // namespace ivmesh::check_detail
