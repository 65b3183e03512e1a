// Vertex roles for a labels mesh (issue 19; quality/vertex_roles.hpp for the others): tri_tag is
// an interface number there, so roles come from the label pairs of each vertex's triangles.
//  - in one region, on no interface: interior, free;
//  - on exactly one interface (one label pair, 0 = outside) whose triangles at it are coplanar:
//    slides in that plane without bound (the interface stays the same point set, volumes exact);
//  - on one smooth, curved interface (`curved`: --smooth-labels; every triangle's normal within
//    kTangentDeg of the fan's): slides in the fan's tangent plane, at most kTangentSlide from
//    where it was (on a radius R it leaves the surface by about kTangentSlide² / 2R), and no
//    farther than leaves any of its triangles' planes by kTangentOff;
//  - on a crease of one interface, its triangles in exactly two planes through it (voxel steps,
//    chamfers): slides along the crease line (each triangle stays in its plane);
//  - the rest stay: junction curves and points (two or more pairs), the volume's box, other
//    creases and corners.
// Index space throughout (the volume's affine frame keeps planes planes).
#pragma once
#include "quality/vertex_roles.hpp"

namespace ivmesh {

inline constexpr double kTangentDeg = 50;
inline constexpr double kTangentSlide = 0.3, kTangentOff = 0.1;  // index units (voxels)

VertexRoles label_vertex_roles(const Mesh& index_mesh, const Volume& volume, bool curved);

}  // namespace ivmesh
