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
  const Mat3 inv = volume.index_matrix();
  for (size_t v = 0; v < mesh.num_vertices(); ++v) {
    const auto p = volume.to_index(inv, mesh.x[v], mesh.y[v], mesh.z[v]);
    mesh.x[v] = p[0], mesh.y[v] = p[1], mesh.z[v] = p[2];
  }
  if (volume.transform_determinant() < 0) mirror_orders(mesh);
}

}  // namespace ivmesh
