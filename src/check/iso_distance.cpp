// iso_distance_vox: how far the boundary vertices lie from their isosurface, in voxels (first-order
// estimate |F − α| / |∇F| with F the trilinear interpolant and ∇F its exact gradient in index
// units). See checker.hpp for which vertices are measured against which isovalue.
#include <cmath>

#include "check/check_internal.hpp"
#include "core/field.hpp"

namespace ivmesh::check_detail {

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
      const double g = norm(interpolant_gradient_index(vol, p));
      double best = INFINITY;
      for (int i = 0; i < na; ++i) best = std::min(best, std::fabs(F - alphas[i]));
      if (best == 0) {
        dist[v] = 0;
      } else if (!(g > 0) || !std::isfinite(best / g)) {
        dist[v] = -2;
      } else {
        dist[v] = best / g;
      }
    }
  });
  double mx = 0, sum = 0;
  size_t count = 0, flat = 0;
  for (size_t v = 0; v < nv; ++v) {
    if (dist[v] == -2) ++flat;
    if (dist[v] < 0) continue;
    mx = std::max(mx, dist[v]);
    sum += dist[v];
    ++count;
  }
  nlohmann::json j;
  j["max"] = count ? nlohmann::json(mx) : nlohmann::json(nullptr);
  j["mean"] = count ? nlohmann::json(sum / double(count)) : nlohmann::json(nullptr);
  j["count"] = count;
  j["flat"] = flat;
  j["gradient"] = "interpolant_gradient_index";
  return j;
}

}  // namespace ivmesh::check_detail
