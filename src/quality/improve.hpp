// Tet mesh improvement (paper §7, DESIGN §4 "Quality"), after untangle, in voxel index space:
//  1. boundary vertices off their isosurface go onto it (damped Newton steps on the trilinear
//     interpolant), or as far toward it as their star stays as good as it was, or at least
//     kTargetQuality; once more after step 2, which may have made room;
//  2. kCycles cycles of: smoothing passes over the vertices of the tets below kTargetQuality
//     (quality/objective.hpp): smart Laplacian (the neighbours' centroid), then ascent on the
//     star's worst tets (the sum of their normalised gradients, a halving line search). A move is
//     kept only if the star's worst quality strictly improves, no boundary face flips (so nothing
//     inverts) and no edge ratio in the star rises above its worst before or 10 (the objective
//     alone trades short edges for angles). Boundary vertices move within their surface
//     (projected back onto F = α) or cap plane; features, the outer boundary and where tags meet
//     stay (quality/vertex_roles.hpp; labels meshes: quality/label_roles.hpp, interface
//     vertices in their plane, junctions fixed). Then rounds of edge contraction (quality/contract.hpp) and
//     of flips and edge removal (quality/flips.hpp) on the tets still below the target.
// Each pass takes the vertices of the bad tets worst first (by their worst tet, ties by index), in
// batches: in that order, every vertex that is no neighbour of one already in the batch. A batch's
// vertices move in parallel, each seeing only neighbours that stay, so the result is the one of
// moving them one by one. Contraction and flip rounds likewise find each bad tet's best change in
// parallel on the mesh as it is and keep, worst first, those sharing no vertex with one kept.
// Passes and rounds end early when their work budgets (tet evaluations, fixed multiples of the tet
// count, shared out over the cycles, checked between batches on exact counts) are spent: where
// many tets are bad (real images) the worst get the work. Nothing depends on timing or threads:
// the output is the same for any thread count.
#pragma once
#include <cstddef>
#include <functional>

#include "core/mesh.hpp"
#include "core/volume.hpp"

namespace ivmesh {

inline constexpr double kTargetQuality = 0.3;  // a 16.5° dihedral angle, or Joe-Liu 0.3

// How much work the stage may do: high multiplies both budgets and the passes and rounds per cycle
// by kHighEffort (more degrees for more time, `--improve-effort high`).
enum class ImproveEffort { normal, high };
inline constexpr int kHighEffort = 4;

struct ImproveOptions {
  double iso1 = 0, iso2 = 0;  // the isovalues of tags 1 and 2
  // A labels mesh (label pairs on its triangles) takes its roles from them
  // (quality/label_roles.hpp), with no isosurface: curved, its interfaces are smooth surfaces
  // (--smooth-labels), on which vertices slide in their tangent plane, a little.
  bool curved_interfaces = false;
  ImproveEffort effort = ImproveEffort::normal;
  // Called between passes and rounds, from the calling thread, with the share of the stage done
  // (core/progress.hpp); empty: none.
  std::function<void(double)> progress;
};

struct ImproveStats {
  size_t projected = 0;      // boundary vertices put onto their isosurface
  size_t smoothed = 0;       // vertex moves kept by smoothing (all passes)
  size_t passes = 0;
  size_t flips23 = 0, edge_removals = 0;  // topological changes kept (quality/flips.hpp)
  size_t boundary_flips = 0;              // boundary edges removed (quality/boundary_flip.cpp)
  size_t contracted = 0;                  // edges contracted (quality/contract.hpp)
  size_t topo_evaluations = 0;            // tet evaluations of contractions and flips
  bool budget_spent = false; // the work budget ran out before the passes did
  size_t evaluations = 0;    // tet evaluations of the sequential steps
  size_t fixed_features = 0; // boundary vertices kept for a sharp feature
  size_t bad_before = 0, bad_after = 0;  // tets below kTargetQuality
  double worst_before = 0, worst_after = 0;  // lowest objective
};

ImproveStats improve_tets(Mesh& index_mesh, const Volume& volume, const ImproveOptions& options);

}  // namespace ivmesh
