// Leaf selection (paper §6, DESIGN §4 "Error and leaf selection"): which octree cells become the
// mesh's leaves. Bottom-up over the levels, a cell merges its 8 children when all of them merged:
//   - freely when all its samples share one state (interior or empty);
//   - as a boundary cell when it holds one surface only, no outer or volume-edge boundary, its 8
//     corners give a manifold contour, Ju's topology-safety test passes (reduce_level's safe bit)
//     and its error is within the tolerance: Eq. 5 (E*, `err`) or the geometric error, the larger
//     of the QEF residual (the RMS distance of its Hermite planes from its minimiser, Ju et al.
//     2002) and the minimiser's first-order distance |F − α| / |∇F| from the isosurface, in
//     voxels, and the distance of the fine cells' minimisers from the merged cell's plane
//     (fine_vertex_deviation), made monotone the same way (the residual alone misses saddles, where
//     every tangent plane passes near a point off the surface).
// A cell merges only inside the volume's cells, and (interior and boundary cells) no larger than
// the size limits allow there: --max-size, --refine boxes, a size-field volume. Below --min-size a
// boundary cell merges whatever its error (the topology tests still hold).
// The result is the leaf level of every voxel cell, which LeafSet balances 2:1 and subdivides; the
// minimisers of coarse leaves are their octree cells' (LevelMinimizers).
// Stages: the host computes each level's per-cell flags (the error measure and the size limits,
// in double); the bottom-up merge is the select_merge backend stage (select_device.hpp: the
// shader shaders/select_merge.comp and its CPU twin ref/select_merge, where the rules live); the
// top-down fill of the voxel cells' levels runs on the host.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "core/volume.hpp"
#include "octree/lattice.hpp"
#include "octree/octree.hpp"
#include "octree/select_device.hpp"
#include "octree/sampler.hpp"

namespace ivmesh {

enum class ErrorMeasure { eq5, qef };

struct RefineBox {
  Vec3 lo, hi;         // index space (voxels)
  double size = 1;     // largest cell edge inside, voxels
};

struct SelectionParams {
  double tol = 0;  // voxels; 0: every voxel cell a leaf
  ErrorMeasure error = ErrorMeasure::qef;
  double max_size = 0;  // voxels; 0: no limit
  double min_size = 0;  // voxels; 0: none
  std::vector<RefineBox> refine;
  const Volume* size_field = nullptr;  // largest edge in voxels at every sample (same grid)
  // True when a size option is set (adaptive even at tol 0).
  bool sized() const { return max_size > 0 || min_size > 0 || !refine.empty() || size_field; }
};

// The octree minimisers of the levels above the voxel.
struct LevelMinimizers {
  struct Level {
    std::vector<uint32_t> key;
    std::vector<double> x, y, z;  // relative to the cell's corner, voxels
  };
  std::vector<Level> levels;  // [m]: octree level m (index 0 unused)
  // The minimiser (index space) of the octree cell of coarse leaf l, if the octree has it.
  bool find(const Leaf& l, Vec3& x) const;
};

struct LeafSelection {
  std::vector<uint8_t> levels;  // leaf level (lattice levels, ≥ kDepth) of every extended voxel cell
  LevelMinimizers minimizers;
  std::vector<size_t> chosen;   // [m]: cells chosen at octree level m (before balance)
};

// `octree`: all levels of run_octree for the region's surfaces (one build serves any number of
// selections); `out1_surface`: the octree surface (1 or 2) whose crossings the sampler's st_out1
// states are. The merge runs on `backend` (run_select_merge; auto falls back to the CPU twin).
LeafSelection select_leaves(const FieldSampler& sampler, const OctreeResult& octree, const SelectionParams& params,
                            int out1_surface, BackendChoice& backend);

// What select_leaves hands the merge: the sampler's states and the host's per-level flags (tests
// compare the backends' masks on it). Throws a usage Error when the size field's grid differs.
SelectMergeInput select_merge_input(const FieldSampler& sampler, const OctreeResult& octree,
                                    const SelectionParams& params, int out1_surface);

// How far the fine dual vertices (the level-0 minimisers: the uniform mesh's boundary vertices,
// which the checker measures) inside level-m cell i lie from the merged cell's surface, the plane
// through its minimiser normal to its QEF's main direction: the largest distance, in voxels. The
// merged cell's facets lie near that plane, so this is how far merging moves the boundary from
// where the fine vertices put it. A curved patch scores its sagitta, a sharp edge a good part of
// the cell (0.87 voxel for 4-voxel cells over a box's edges), so cells along features stay small.
// Unlike the spread of the Hermite normals (the chord estimate it replaces), it does not grow with
// the normals' noise on real images, only with where the vertices are. `fine` is the octree's
// level 0 (key and minimiser), `level` its level m ≥ 1.
double fine_vertex_deviation(const OctreeLevel& fine, const OctreeLevel& level, int m, size_t i,
                             const double spacing[3]);

// QEF residual of one cell as an RMS distance in voxels (qef_leaf.hpp layout; x relative to the
// cell's corner in voxels).
double qef_rms_voxels(const double* q, const double x[3], const double spacing[3]);

std::string to_string(ErrorMeasure e);

}  // namespace ivmesh
