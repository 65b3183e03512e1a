// Hex mesh improvement (issue 18, DESIGN §4 "Quality"), after hex untangle and pillowing
// (quality/pillow.hpp), in voxel index space, judged by the scaled Jacobian in physical space
// (the checker's measure):
//  1. surface vertices off their isosurface go onto it, or as far toward it as their star stays
//     as good as it was or at least kHexImproveTarget (the tet stage's step 1, improve.cpp);
//  2. up to kHexPasses passes of smoothing (hex_smooth.cpp: smart Laplacian, then ascent on the
//     star's worst hexes, a move kept only if the star's worst scaled Jacobian strictly rises)
//     over the vertices of the hexes below kHexImproveTarget, worst first, until one moves
//     nothing; boundary vertices slide on their isosurface (Newton steps on the trilinear
//     interpolant) or cap plane, features and where tags meet stay (quality/vertex_roles.hpp);
//  3. step 1 once more, for what the smoothing made room for.
// The worst scaled Jacobian never falls: every kept move raises its star's worst. Sequential in a
// fixed order (vertex index breaks ties), so the output is the same for any thread count.
#pragma once
#include <cstddef>

#include "core/mesh.hpp"
#include "core/volume.hpp"
#include "quality/improve.hpp"
#include "quality/pillow.hpp"

namespace ivmesh {

inline constexpr double kHexImproveTarget = 0.5;
inline constexpr int kHexPasses = 8;
inline constexpr int kQuadSweeps = 8;  // boundary-quad smoothing sweeps before pillowing

struct HexImproveStats {
  size_t projected = 0;       // surface vertices put onto (or toward) their isosurface
  size_t smoothed = 0;        // vertex moves kept by smoothing (all passes)
  size_t passes = 0;
  size_t fixed_features = 0;  // boundary vertices kept for a sharp feature
  size_t bad_before = 0, bad_after = 0;       // hexes below kHexImproveTarget
  size_t inverted_after = 0;                   // hexes at or below 0 (a corner or a central tet)
  double worst_before = 0, worst_after = 0;   // lowest scaled Jacobian
};

// options.effort high runs kHighEffort times the passes.
HexImproveStats improve_hexes(Mesh& index_mesh, const Volume& volume, const ImproveOptions& options);

// The hex quality stage of `mesh --element hex` and `improve`: the boundary quads' darts and folds
// smoothed (quad_smooth.cpp), the pillow layer (quality/pillow.hpp, unless pillow is false), then
// improve_hexes. Where the smoothed pillowed mesh has a hex at or below 0 by the smoothing's
// measure (an inverted central tet of a twisted layer hex counts), or a lowest scaled Jacobian no
// better than the mesh's before the layer, the layer is taken out again and the mesh as it was
// smoothed instead: never a worse mesh than without it.
struct HexQualityStats {
  PillowStats pillow;
  size_t quads_smoothed = 0;  // boundary-vertex moves of the quad smoothing before the layer
  bool pillow_undone = false;
  // Where undone, what the smoothed pillowed mesh had: its hexes at or below 0 and its worst
  // (where the layer fails, to look at; the mesh returned has neither).
  size_t undone_inverted = 0;
  double undone_worst = 0;
  HexImproveStats improve;
  double pillow_ms = 0, improve_ms = 0;
};
HexQualityStats pillow_and_improve_hexes(Mesh& index_mesh, const Volume& volume, const ImproveOptions& options,
                                         bool pillow);

}  // namespace ivmesh
