// What the improvement steps share (internal to src/quality/improve*.cpp, smooth.cpp, hex_*.cpp): the mesh,
// the field, each vertex's role and stars, and the checks every move passes.
#pragma once
#include <algorithm>
#include <array>
#include <utility>
#include <vector>

#include "core/mesh.hpp"
#include "core/parallel.hpp"
#include "core/volume.hpp"
#include "quality/objective.hpp"
#include "quality/star.hpp"
#include "quality/vertex_roles.hpp"

namespace ivmesh::improve_detail {

inline constexpr double kFoldCos = -0.9;
// Boundary vertices nearer their surface than this (first order, voxels) keep their offset.
inline constexpr double kProjectFrom = 0.2;

struct Context {
  Mesh& m;
  const Volume& vol;
  Frame frame;
  double iso[2];
  VertexRoles roles;
  Stars tets, tris;  // vertex → tets, vertex → boundary triangles
  Stars hexes;       // vertex → hexes (hex meshes, quality/hex_improve.hpp)
  double ratio2_cap = 0;  // the squared worst edge ratio before improvement
  // Per surface tag (1, 2): the sign of ∇F · n on the raw mesh's faces (n their outward normal), by
  // majority; 0 where unknown (labels meshes, no such faces). A face turned against the isosurface
  // (the sign reversed) is a fold of the boundary, which steps of small turns could build.
  std::array<int, 3> iso_side{0, 0, 0};
  // f's normal against F's gradient at its centroid, as a cosine with iso_side's sign: below 0, f
  // faces the wrong way; 1 where the side is unknown, or where f is sub-voxel (every edge below
  // 0.5 voxel: the subdivision's specks, where the gradient at a centroid says little).
  double iso_alignment(uint32_t f, Vec3 normal) const;
  // What iso_alignment measures against: F's gradient at f's centroid and the side (0: none), so
  // several normals of one face share one gradient.
  std::pair<Vec3, int> iso_reference(uint32_t f) const;

  // curves: feature-curve vertices slide along their curve (hexes) instead of staying.
  Context(Mesh& mesh, const Volume& volume, double iso1, double iso2, bool curves = false);
  // With roles given (labels meshes: quality/label_roles.hpp).
  Context(Mesh& mesh, const Volume& volume, double iso1, double iso2, VertexRoles roles);
  // Tet evaluations, counted per thread (each vertex's count is its own, so sums are exact
  // whatever the threads): the work budget.
  static inline thread_local size_t evals = 0;
  double tet_q(size_t t) const { return ++evals, tet_objective(frame, m, t); }
  // Each tet's quality where the mesh is now, while a contraction or flip round searches (the
  // rounds' q, exact: kept up to date by every change); null: none. A read counts as an
  // evaluation, so the budgets measure the tets looked at, as before the cache.
  const std::vector<double>* cached = nullptr;
  double cached_q(size_t t) const { return cached ? (++evals, (*cached)[t]) : tet_q(t); }
  double hex_q(size_t h) const { return ++evals, hex_objective(frame, m, h); }
  // The worst quality of v's tets (or hexes) where v is now; with a floor, any value ≤ floor as
  // soon as one element is at or below it (enough to reject a candidate).
  // ratio2 and each, if given: star_ratio2(v) and each tet's quality in star order as well, when
  // the value returned is above floor (all looked at).
  double star_min(uint32_t v, double floor = -1e300, double* ratio2 = nullptr, double* each = nullptr) const;
  // The worst squared edge ratio of v's tets where v is now.
  double star_ratio2(uint32_t v) const;
  // What a move of v must keep: no boundary face turned over, no pair of adjacent boundary faces
  // around it folded further than kFoldCos or than it was (a fold fails the checker), no edge
  // ratio in its star above the
  // star's worst before the move or the mesh's worst before improvement, whichever is larger
  // (so the worst edge ratio never rises).
  struct Guard {
    std::vector<Vec3> normals;
    double ratio2_limit;
    std::vector<std::pair<uint32_t, uint32_t>> pairs;  // v's boundary faces and their neighbours
    std::vector<double> pair_cos;                      // the cosine between their normals
  };
  // star_ratio2: v's, if known (≥ 0).
  Guard guard(uint32_t v, double star_ratio2 = -1) const;
  // star_ratio2: v's, if known (≥ 0).
  bool kept(uint32_t v, const Guard& g, double star_ratio2 = -1) const;
  // The part of d along v's allowed directions at its place: all for interior vertices, the
  // tangent plane of the isosurface or the cap plane for boundary ones.
  Vec3 tangential(uint32_t v, Vec3 d) const;
  // Puts p into v's allowed set (onto its isosurface, or its plane); false when it cannot.
  bool constrain(uint32_t v, Vec3& p) const;
  // Newton steps from p onto F = level; false when they jump far (another sheet), leave the volume
  // or do not converge.
  bool onto_level(double level, Vec3& p, double max_jump) const;
  // Each sliding vertex's own level of F, which its moves keep: its isovalue once step 1 put it
  // there, else F where it was, within kProjectFrom of the isovalue (a QEF minimiser's offset
  // from the trilinear surface is kept: it is often nearer the true surface, and volumes stay).
  std::vector<double> level;
  void take_levels();
  // The normals of v's boundary triangles where v is now, and whether none has turned by 90° or more
  // since, nor turned from facing the isosurface's outside to facing its inside (iso_alignment from
  // ≥ 0 to < 0: a fold in the making; a face facing wrong already, on noise, is free to mend).
  std::vector<Vec3> face_normals(uint32_t v) const;
  bool faces_kept(uint32_t v, const std::vector<Vec3>& before) const;
};

// Each tet of `bad`'s best candidate change, best(c, tet), searched in parallel blocks of 4096
// tets while `evaluations` (tet_q calls, added per block) stays below `budget`. Tasks of 64 tets
// are fixed, so neither the result nor the count depends on the thread count. Returns the
// candidates of the tets searched, in `bad`'s order (flip_round and contract_round).
template <class Best>
auto search_in_blocks(Context& c, const std::vector<size_t>& bad, size_t budget, size_t& evaluations, Best best) {
  constexpr size_t kBlock = 4096, kTask = 64;
  std::vector<decltype(best(c, size_t(0)))> found;
  for (size_t b0 = 0; b0 < bad.size() && evaluations < budget; b0 += kBlock) {
    const size_t b1 = std::min(bad.size(), b0 + kBlock);
    found.resize(b1);
    std::vector<size_t> used((b1 - b0 + kTask - 1) / kTask, 0);
    parallel_tasks(used.size(), thread_count(), [&](int, size_t task) {
      const size_t e0 = Context::evals;
      for (size_t i = b0 + task * kTask; i < std::min(b1, b0 + (task + 1) * kTask); ++i) found[i] = best(c, bad[i]);
      used[task] = Context::evals - e0;
    });
    for (size_t u : used) evaluations += u;
  }
  return found;
}

// Step 1 of the improvement (improve.cpp), tets and hexes alike: boundary vertices onto their
// isosurface where the star stays as good as it was or at least `target`, and no boundary face
// flips. Returns the vertices moved.
std::vector<uint32_t> project_boundary(Context& c, double target);

// Smart Laplacian then ascent for one vertex; true when it moved.
bool smooth_vertex(Context& c, uint32_t v);
// The same for a vertex of a hex mesh, judged by its hexes' scaled Jacobian (hex_smooth.cpp).
bool smooth_hex_vertex(Context& c, uint32_t v);
// Boundary quads of a hex mesh below this worst corner sine are smoothed before pillowing, while
// no hex at the vertex falls below kQuadSmoothHexFloor or what it was (the goal of issue 18).
inline constexpr double kQuadSmoothTarget = 0.35;
inline constexpr double kQuadSmoothHexFloor = 0.2;
// Up to `sweeps` sweeps of boundary-quad smoothing (quad_smooth.cpp); returns the moves kept.
size_t smooth_boundary_quads(Context& c, int sweeps);

}  // namespace ivmesh::improve_detail
