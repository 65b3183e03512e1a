// The cut of a mesh's volume elements by one grid plane (`ivmesh slice`): every tet and hex
// whose extent along the plane's axis spans the plane gives one convex polygon, in the plane's two
// in-plane coordinates. Coordinates are the volume's voxel index space (the mesh, in physical
// coordinates as written, is mapped back through Volume::to_index), so the polygons lie on the
// image slice: axis z gives (u, v) = (i, j), axis y (i, k), axis x (j, k).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/mesh.hpp"
#include "core/volume.hpp"

namespace ivmesh {

struct CutPolygon {
  uint32_t first = 0, count = 0;  // corners [first, first + count) of PlaneCut::u / v
  int32_t region = 0;
  double quality = 0;  // tets: min dihedral angle (deg); hexes: scaled Jacobian
  bool hex = false;
};

struct PlaneCut {
  int axis = 2;       // 0 x, 1 y, 2 z (the normal)
  double at = 0;      // the plane's index coordinate along `axis`
  std::vector<double> u, v;
  std::vector<CutPolygon> polygons;
  // The boundary faces' cut: segments (u0, v0, u1, v1) outlining the meshed region in the plane.
  std::vector<std::array<double, 4>> outline;
  size_t tets_cut = 0, hexes_cut = 0;
};

// The two in-plane axes of a plane normal to `axis`: z -> (0, 1), y -> (0, 2), x -> (1, 2).
std::array<int, 2> in_plane_axes(int axis);

// Cuts `mesh` (physical coordinates) by the plane index[axis] = at of `grid` (only its spacing,
// origin and direction are used). Elements that only touch the plane in a vertex, an edge or a
// face lying in it give no polygon (a face in the plane goes to the element below it). Boundary
// triangles and quads give the outline. Parallel over the elements; the order of polygons is the
// elements' order.
PlaneCut cut_mesh(const Mesh& mesh, const Volume& grid, int axis, double at);

}  // namespace ivmesh
