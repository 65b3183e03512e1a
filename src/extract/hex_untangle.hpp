// Validity repair for uniform dual-contouring hexahedra (the hex twin of untangle.hpp).
//
// A hex's corners are the minimisers of the 8 voxel cells around its in-sample; with every corner
// at its cell centre the hex is the unit cube, so moving minimisers toward their cell centres
// always ends in a valid mesh. A hex is bad when its scaled Jacobian (the checker's criterion: the
// minimum over the 8 corners of det(e1, e2, e3) / (|e1||e2||e3|)) is at most kHexMinQuality.
//  1. Rounds of single-vertex moves: each movable corner of a bad hex goes, within its own cell,
//     to the best of a few candidates (its raw place, points on the way to the cell centre, a 5×5×5
//     grid over the cell's inner part, then a finer grid around the best): fewest bad hexes around
//     it first, then the worst scaled Jacobian up to kHexTargetQuality, then the nearest to the
//     vertex's isosurface (|F − α| / |∇F| of the trilinear interpolant, as the checker measures it;
//     each candidate is also tried projected onto the surface by Newton steps) and to its raw
//     place, so minimisers leave the surface as little as possible. A vertex without one known
//     isosurface (on the cap, the outer boundary, or on both surfaces) stays near its raw place.
//  2. A joint pull of what single moves cannot fix: the movable corners of a bad hex move together
//     toward their centres, p = a + λ(p − a), with the largest λ that leaves no bad hex around
//     them; the group grows by the corners of the hexes it spoils until it succeeds (it always
//     does: at λ = 0 every hex whose corners are all in the group is a unit cube).
//  3. A polish: every moved vertex steps back toward its raw place or onto its surface as far as
//     its hexes stay good (no worse than kHexTargetQuality or their current worst, if lower).
// Deterministic: vertices in increasing index, fixed candidate order, strict improvements only.
#pragma once
#include <vector>

#include "core/mesh.hpp"
#include "core/vec3.hpp"
#include "core/volume.hpp"

namespace ivmesh {

// A hex at or below kHexMinQuality (index space) is bad; candidates are compared by their worst hex
// up to kHexTargetQuality, then by their distance to the surface. Higher values buy better hexes
// with minimisers farther off the surface (torus 33³: 0.03/0.05 gives iso distance ≤ 0.2 voxel;
// 0.03/0.1 gives 0.8).
inline constexpr double kHexMinQuality = 0.03;
inline constexpr double kHexTargetQuality = 0.05;

struct HexUntangleStats {
  size_t inverted_before = 0, inverted_after = 0;  // scaled Jacobian ≤ 0 (checker: inverted)
  size_t bad_before = 0, bad_after = 0;            // scaled Jacobian ≤ kHexMinQuality
  size_t vertices_moved = 0, group_pulls = 0;
  double min_quality_before = 1, min_quality_after = 1;
};

// Minimum corner scaled Jacobian of hex h (VTK order), as the checker computes it.
double hex_min_scaled_jacobian(const Mesh& m, size_t h);

// The isosurface each vertex should stay on: iso[v] its isovalue, NaN where none is known.
struct HexSurface {
  const Volume* volume = nullptr;
  std::vector<double> iso;
};

// The isovalue of each vertex from the tags of the boundary quads it lies on: α1 for tag 1 only,
// α2 for tag 2 only, NaN otherwise.
HexSurface hex_vertex_surfaces(const Mesh& mesh, const Volume& volume, double iso1, double iso2);

// anchor: cell centre of each vertex; cell_size: its cell's edge (0 for vertices that stay put);
// surface: optional (without it, moved vertices stay near their raw place).
HexUntangleStats untangle_hexes(Mesh& mesh, const std::vector<Vec3>& anchor, const std::vector<double>& cell_size,
                                const HexSurface* surface = nullptr);

}  // namespace ivmesh
