// Pillowing (Mitchell & Tautges 1995, as Sandia's Sculpt does for hexes from voxels): one layer of
// hexes inserted along the boundary. Every boundary vertex v gets an interior copy v' a little
// inside (along the mean normal of its quads, kPillowDepth of its quads' mean edge); the existing
// hexes use the copies instead, and each boundary quad (a, b, c, d) gets the hex
// (a', b', c', d', a, b, c, d) (VTK order: the quad is outward, so its copy is the bottom face).
// The boundary quads, their vertices and tags stay as they were, so the boundary's topology and
// place do not change; the mesh stays conforming (one copy per vertex, shared by all its hexes).
// What it buys: a uniform dual hex at a step of the voxel staircase has two or three faces on the
// smooth surface, nearly coplanar, so its scaled Jacobian is near 0 wherever its corners go; after
// pillowing, every hex has at most one face on the boundary and the former boundary hexes are
// interior, free for smoothing (quality/hex_improve.hpp).
// Each copy starts 2^−kPillowHalvings of that depth inside, where the old hexes are nearly as they
// were and the layer hexes thin but valid, then doubles its depth, sweep by sweep in vertex order,
// while its hexes stay above kPillowFloor (or no worse than they were): a former boundary hex on a
// step of the staircase stays nearly flat whatever the depth, and the smoothing lifts it afterwards. Pillowing is skipped (the mesh unchanged)
// where the boundary is not a 2-manifold (one copy per vertex would not be conforming) or a hex
// would stay inverted. Deterministic: copies are numbered in vertex order, layer hexes in quad order.
#pragma once
#include <cstddef>

#include "core/mesh.hpp"

namespace ivmesh {

inline constexpr double kPillowDepth = 0.4;
inline constexpr double kPillowFloor = 0.01;
inline constexpr int kPillowHalvings = 8;

struct PillowStats {
  bool done = false;         // false: the mesh was left as it was
  size_t layer_hexes = 0;    // hexes inserted, one per boundary quad
  size_t copies = 0;         // interior vertices inserted, one per boundary vertex
  size_t shallower = 0;      // copies left short of the full depth to keep their hexes valid
  double min_quality = 0;    // the lowest scaled Jacobian (index space) of the hexes at copies after pillowing
};

PillowStats pillow_boundary(Mesh& index_mesh);

}  // namespace ivmesh
