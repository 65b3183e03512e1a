// The quality that improvement maximises, per tet, in physical space: the smaller of its minimum
// dihedral sine (normalised to 1 for the regular tet: penalises angles near 0° and near 180° alike,
// the slivers and caps that make stiffness matrices ill-conditioned), its Joe-Liu quality (which
// also penalises needles) and Frame::ratio_weight / its edge ratio (short edges). Signed: ≤ 0 for a flat or
// inverted tet (index-space orientation).
// For hexes, the scaled Jacobian.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

#include "core/mesh.hpp"
#include "core/vec3.hpp"
#include "core/volume.hpp"

namespace ivmesh {

// The edge ratio's term, weight / ratio: 0.3 (kTargetQuality) at the goal of 5, so a tet
// whose shortest edge is under a fifth of its longest counts as bad however good its angles (on the
// CT bone, tets above 6.9 fell from 681 to 124).
inline constexpr double kRatioWeight = 1.5;

// Index space → physical space without the origin (shapes only); mirrored maps keep the sign.
struct Frame {
  double m[3][3];
  double sign;  // of det: a mirror flips orientation, undone here
  // The weight of tet_objective's edge-ratio term (0: none). Labels meshes go without: their
  // coned uniform cells' long tets are the grading, which no change may undo.
  double ratio_weight = kRatioWeight;
  explicit Frame(const Volume& vol);
  Vec3 apply(Vec3 p) const {
    return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z, m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z,
            m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z};
  }
};

// The quality of the tet with index-space corners a..d (see above).
double tet_objective(const Frame& f, Vec3 a, Vec3 b, Vec3 c, Vec3 d);
// The same for tet t of the mesh.
double tet_objective(const Frame& f, const Mesh& m, size_t t);
// The same, with tet_edge_ratio2 of the tet into ratio2 (from the same edge lengths, the same value).
double tet_objective(const Frame& f, const Mesh& m, size_t t, double& ratio2);
// Hexes: the scaled Jacobian of hex h (VTK order) in physical space, as the checker measures it:
// the minimum over the 8 corners of det(e1, e2, e3) / (|e1||e2||e3|); 1 for a box, ≤ 0 inverted.
// A twisted hex can have all 8 corners positive and the central tet of a 5-tet split (which
// meshfacts and some solvers use) inverted: such a hex scores its worst central tet's scaled value
// (1 for the cube's, here in [−1, 0]), and one with a corner at or below 0 its scaled Jacobian − 1,
// so no move trades a corner for a central tet.
double hex_objective(const Frame& f, const Mesh& m, size_t h);
// The same for index-space corners p (sign −1 for a mirroring frame).
double hex_objective(const std::array<Vec3, 8>& p, double sign = 1);
// The corners' part alone: the scaled Jacobian (what the checker calls valid when > 0), cheaper
// than metrics' hex_quality.
double hex_corner_quality(const std::array<Vec3, 8>& p, double sign = 1);
// The square of tet t's edge ratio (longest / shortest edge), in physical space: moves may not
// raise a star's worst edge ratio (the objective alone trades short edges for angles).
double tet_edge_ratio2(const Frame& f, const Mesh& m, size_t t);
// The same for the tet with index-space corners a..d (a flip's new tets).
double tet_edge_ratio2(const Frame& f, Vec3 a, Vec3 b, Vec3 c, Vec3 d);

}  // namespace ivmesh
