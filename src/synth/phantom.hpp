// The bundled phantom (`ivmesh phantom`): one solid body, sampled as a signed-distance-like field
// in voxel units (positive inside, 0 on the surface), that exercises every hard case of the mesher
// at once:
//   * a through-hole (genus 1): a cylinder along z through a sharp-edged block;
//   * an inner cavity: a spherical void inside the block (a second boundary component);
//   * sharp edges and corners: the block and the fin are exact box SDFs combined with min/max;
//   * a thin part: a plate ("fin") sticking out of the block's +x face, 1.8 voxels thick at N=65.
//
// Geometry, in normalized coordinates p ∈ [−1, 1]³ (all extents ≤ 0.85, so the body keeps
// 2 + 0.15·h voxels away from the volume edge; at N=9 that is 2.3 voxels):
//   block   box centred (−0.25, 0, 0), half extents (0.5, 0.585, 0.47): x∈[−0.75,0.25],
//           y∈[−0.585,0.585], z∈[−0.47,0.47]
//   hole    cylinder along z, axis (x,y) = (−0.25, −0.22), radius 0.17, through the whole block
//   cavity  sphere centre (−0.25, 0.3, 0), radius 0.15 (0.135 from the block's +y face, 0.2 from
//           the hole)
//   fin     box x∈[0.15,0.85], y∈[−0.39,0.39], z∈[−0.03,0.03] (overlaps the block by 0.1 in x)
// The flat faces sit off the sample planes for the usual sizes (h = 14, 30, 62, 126: x faces on
// half-integers, the others ≥ 0.1 voxel away), so no face is degenerate (samples exactly at 0).
//   F = max(min(block, −hole, −cavity), fin), each term an exact SDF positive inside.
// Normalized → voxel index: idx = c + h·p with c = (N−1)/2 and h = (N−1)/2 − 2 voxels per unit
// (h = 30 at N = 65). The sampled value is h·phantom_sdf(p): |∇F| = 1 in voxel units wherever one
// term is active, i.e. everywhere near the surface except exactly on its edges. The field is
// 1-Lipschitz and 0 on the surface, so |F| is a lower bound of the distance to the surface (equal
// to it away from edges; at worst √3 below it near a corner); phantom_surface_distance() is exact.
// The fin is centred on z = 0, a sample plane for odd N, so it always holds a row of inside samples
// even where it is thinner than a voxel (N < 37). Its thickness scales with N: 0.06·h voxels.
//
// Truth at iso 0 (interior mode, F ≥ 0): the solid is one piece whose boundary has 2 components:
//   the outer surface, genus 1 (one through-hole), and the cavity's sphere, genus 0.
// Euler characteristic of the whole boundary: (2−2·1) + (2−0) = 2.
// Volume (index units, voxels³) = h³ · V₁ with the exact
//   V₁ = 1.0·1.17·0.94 − π·0.17²·0.94 − (4/3)·π·0.15³ + 0.6·0.78·0.06 ≈ 1.0283983,
// which is 27766.75 voxels³ at N = 65 (h = 30).
//
// The phantom ignores spacing: the field is in voxel units; a --spacing only changes the volume's
// physical transform (so the physical body is stretched).
#pragma once
#include <array>
#include <vector>

#include "core/vec3.hpp"
#include "core/volume.hpp"

namespace ivmesh {

namespace phantom_geometry {
inline constexpr double kBlockCentre[3] = {-0.25, 0.0, 0.0};
inline constexpr double kBlockHalf[3] = {0.5, 0.585, 0.47};
inline constexpr double kHoleAxis[2] = {-0.25, -0.22};  // (x, y) of the z-parallel axis
inline constexpr double kHoleRadius = 0.17;
inline constexpr double kCavityCentre[3] = {-0.25, 0.3, 0.0};
inline constexpr double kCavityRadius = 0.15;
inline constexpr double kFinCentre[3] = {0.5, 0.0, 0.0};
inline constexpr double kFinHalf[3] = {0.35, 0.39, 0.03};
}  // namespace phantom_geometry

inline constexpr int kPhantomMinSize = 9;
inline constexpr int kPhantomMaxSize = 1025;
inline constexpr int kPhantomDefaultSize = 65;

// The phantom field in normalized units (positive inside, 1-Lipschitz, exact SDF near faces).
double phantom_sdf(Vec3 p_normalized);
// Exact unsigned distance (normalized units) from p to the phantom's surface (the F = 0 set).
double phantom_surface_distance(Vec3 p_normalized);

// Voxels per normalized unit, h = (n−1)/2 − 2, and the conversions between the two spaces.
double phantom_scale(int n);
Vec3 phantom_to_index(int n, Vec3 p_normalized);
Vec3 phantom_to_normalized(int n, Vec3 index_pos);
// The sampled field at an index position (voxel units): h·phantom_sdf(normalized(index_pos)).
double phantom_value(int n, Vec3 index_pos);

struct PhantomTruth {
  int components = 2;              // boundary components at iso 0
  std::vector<int> genus{0, 1};    // ascending: cavity 0, outer surface 1
  int through_holes = 1;
  int pieces = 1;                  // connected pieces of the solid
  double volume = 0;               // exact, voxels³ (index units)
  double fin_thickness = 0;        // voxels
};
PhantomTruth phantom_truth(int n);
// Exact volume of {F ≥ 0} in voxels³ (index units): h³·V₁.
double phantom_volume(int n);
// Exact volume in normalized units, V₁.
double phantom_volume_normalized();

// The n³ phantom volume (n in [9, 1025], else a usage Error); spacing 1, origin 0, identity
// directions. Sampled in parallel over z-slabs; deterministic.
Volume make_phantom(int n);

// Deterministic points on the true surface (normalized coordinates), about `per_piece` on each of
// its pieces (block faces, hole wall, cavity sphere, fin faces); every one has phantom_sdf = 0 up
// to rounding. For measuring a mesh against the truth.
std::vector<Vec3> phantom_surface_points(int per_piece);

}  // namespace ivmesh
