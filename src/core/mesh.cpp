#include "core/mesh.hpp"

#include <cmath>
#include <utility>

#include "core/error.hpp"
#include "core/volume.hpp"

namespace ivmesh {

namespace {

// Mirrored: swap two vertices of each tet / face, and mirror each hex (swap its two quads'
// orientation by exchanging vertices 1<->3 and 5<->7), which restores positive orientation. Its
// own inverse.
void mirror_orders(Mesh& mesh) {
  for (size_t t = 0; t < mesh.num_tets(); ++t) std::swap(mesh.tets[4 * t + 1], mesh.tets[4 * t + 2]);
  for (size_t h = 0; h < mesh.num_hexes(); ++h) {
    std::swap(mesh.hexes[8 * h + 1], mesh.hexes[8 * h + 3]);
    std::swap(mesh.hexes[8 * h + 5], mesh.hexes[8 * h + 7]);
  }
  for (size_t f = 0; f < mesh.num_tris(); ++f) std::swap(mesh.tris[3 * f + 1], mesh.tris[3 * f + 2]);
  for (size_t f = 0; f < mesh.num_quads(); ++f) std::swap(mesh.quads[4 * f + 1], mesh.quads[4 * f + 3]);
}

}  // namespace

void apply_physical_transform(Mesh& mesh, const Volume& volume) {
  for (size_t v = 0; v < mesh.num_vertices(); ++v) {
    const auto p = volume.to_physical(mesh.x[v], mesh.y[v], mesh.z[v]);
    mesh.x[v] = p[0];
    mesh.y[v] = p[1];
    mesh.z[v] = p[2];
  }
  if (volume.transform_determinant() < 0) mirror_orders(mesh);
}

void apply_index_transform(Mesh& mesh, const Volume& volume) {
  double a[3][3];  // direction · diag(spacing), inverted by cofactors
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a[r][c] = volume.direction[size_t(r)][size_t(c)] * volume.spacing[size_t(c)];
  const double det = volume.transform_determinant();
  if (!(std::fabs(det) > 0) || !std::isfinite(det)) throw input_error("the volume's direction·spacing matrix is singular");
  double inv[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv[r][c] = (a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1]) / det;
    }
  for (size_t v = 0; v < mesh.num_vertices(); ++v) {
    const double d[3] = {mesh.x[v] - volume.origin[0], mesh.y[v] - volume.origin[1], mesh.z[v] - volume.origin[2]};
    mesh.x[v] = inv[0][0] * d[0] + inv[0][1] * d[1] + inv[0][2] * d[2];
    mesh.y[v] = inv[1][0] * d[0] + inv[1][1] * d[1] + inv[1][2] * d[2];
    mesh.z[v] = inv[2][0] * d[0] + inv[2][1] * d[1] + inv[2][2] * d[2];
  }
  if (det < 0) mirror_orders(mesh);
}

}  // namespace ivmesh
