// Analytic test volumes with known truth: each maker samples a closed-form field on a grid of any
// dims and spacing and returns the Volume together with what a correct mesh of it must have.
//
// Conventions.
//  * Geometry is given in physical units, relative to the grid's physical box [0,(dims−1)·spacing]
//    (origin 0, identity directions), and the field is a physical signed distance (positive inside
//    where a maker says so). With spacing 1 — the default — physical units are voxels. Non-unit
//    spacing keeps the physical shape (a sphere stays a sphere; in index space it is an ellipsoid).
//  * `field` and `distance_to_surface` take an INDEX-space position (what the mesher works in) and
//    convert it to physical as spacing ⊙ p; they return physical values.
//  * Truth is about the in-region {iso ≤ F} (interval: {iso ≤ F ≤ iso2}) of the continuous field.
//    `components`/`genus` count the connected components of its boundary surface and the genus of
//    each (ascending); −1 / empty when a maker does not state them. `pieces` counts connected
//    pieces of the in-region. `volume_exact` is the physical volume of the in-region inside the
//    grid's box; `volume_numeric` says it comes from quadrature rather than a formula.
//  * Sphere, torus, box, shell and genus-3 plate keep the in-region at least 2 voxels (index
//    units) inside the volume when their parameters fit, and makers check that they do: a shape
//    that would be cut by the volume edge is a usage Error.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "core/volume.hpp"

namespace ivmesh {

struct Grid {
  std::array<int64_t, 3> dims{0, 0, 0};
  std::array<double, 3> spacing{1, 1, 1};
};
inline Grid cube_grid(int64_t n, double spacing = 1.0) { return Grid{{n, n, n}, {spacing, spacing, spacing}}; }

struct AnalyticCase {
  std::string name;
  Volume volume;
  double iso = 0, iso2 = 0;  // interior: [iso, +∞); interval: [iso, iso2]
  bool interval = false;
  int components = -1;       // boundary components of the in-region (−1: not stated)
  std::vector<int> genus;    // genus of each boundary component, ascending
  int pieces = -1;           // connected pieces of the in-region (−1: not stated)
  bool cut_by_edge = false;  // the in-region reaches the volume's edge (tag-4 faces expected)
  double volume_exact = 0;   // physical volume of the in-region inside the grid box
  bool volume_numeric = false;
  // The continuous field at an index-space position (what was sampled; for the Fig. 11 cases,
  // the trilinear interpolant of the samples, which is the field itself).
  std::function<double(Vec3)> field;
  // Exact physical distance from an index-space position to the true isosurface(s) (not to the
  // volume edge); empty when no closed form is known.
  std::function<double(Vec3)> distance_to_surface;
};

// Samples f(index position) into a Volume of the grid's dims and spacing, in parallel over z-slabs.
Volume sample_field(const Grid& grid, const std::function<double(Vec3)>& f);

// The grid's physical centre, spacing ⊙ (dims−1)/2.
Vec3 grid_centre(const Grid& grid);

// Exact signed distance to an axis-aligned box (centre, half extents), positive inside; its
// absolute value is the exact distance to the box surface, inside and outside.
double box_sdf_inside(Vec3 p, Vec3 centre, Vec3 half);

// Volume of {lo ≤ f ≤ hi} over the physical box [0, extent] by the midpoint rule on a
// samples[0]×samples[1]×samples[2] grid of sub-cells (f takes physical positions). Deterministic,
// parallel over z. Error ~ surface area × cell size / samples, i.e. ~1e−3 relative at 256³.
double quadrature_volume(const std::function<double(Vec3)>& f_physical, Vec3 extent, double lo, double hi,
                         std::array<int, 3> samples);

// --- The catalogue. Each shape is centred at the grid's centre. ---

// Ball of radius r: F = r − |p − c|. Truth: 1 component, genus 0, volume 4/3·π·r³.
AnalyticCase make_sphere(const Grid& grid, double r);
inline AnalyticCase make_sphere(int64_t n, double r) { return make_sphere(cube_grid(n), r); }

// Solid torus about the z axis, radii R > r: F = r − |(ρ − R, z)|. Truth: 1 component, genus 1,
// volume 2π²·R·r².
AnalyticCase make_torus(const Grid& grid, double R, double r);
inline AnalyticCase make_torus(int64_t n, double R, double r) { return make_torus(cube_grid(n), R, r); }

// A genus-3 plate: a rounded box (exact SDF, rounding radius 0.06·L) of half extents
// (0.4, 0.25, 0.12)·L with three z-parallel cylindrical holes of radius 0.07·L at x = −0.22·L,
// 0, 0.22·L (y = 0), where L is the smallest physical extent of the grid. F = min(plate, ρᵢ − r):
// exact inside. Truth: 1 component, genus 3; exact volume and exact distance.
AnalyticCase make_genus3(const Grid& grid);
inline AnalyticCase make_genus3(int64_t n) { return make_genus3(cube_grid(n)); }

// A spherical shell for interval mode: F = |p − c| meshed as [r1, r2]. Truth: 2 components
// (tag 1 the inner sphere F = r1, tag 2 the outer F = r2), genus {0, 0}, 1 piece,
// volume 4/3·π·(r2³ − r1³).
AnalyticCase make_shell(const Grid& grid, double r1, double r2);
inline AnalyticCase make_shell(int64_t n, double r1, double r2) { return make_shell(cube_grid(n), r1, r2); }

// Axis-aligned box of half extents `half`, centred at centre + offset (offset lets the faces sit
// off or on sample planes): exact SDF positive inside, sharp edges and corners. Truth: 1
// component, genus 0, volume 8·hx·hy·hz; distance = |box_sdf_inside|.
AnalyticCase make_box(const Grid& grid, Vec3 half, Vec3 offset = {0, 0, 0});
inline AnalyticCase make_box(int64_t n, Vec3 half, Vec3 offset = {0, 0, 0}) {
  return make_box(cube_grid(n), half, offset);
}

// Triply periodic sheets, F(u) with u = 2π·(p − c)/period, meshed as the interval [−t, t]
// (a thickened minimal surface filling the box and cut by the volume edge). Truth: the volume of
// the in-region inside the box (numeric, 256³-sample midpoint quadrature); topology not stated.
//   gyroid:    F = sin u cos v + sin v cos w + sin w cos u   (|F| ≤ 1.5)
//   Schwarz P: F = cos u + cos v + cos w                      (|F| ≤ 3)
// Choose a period that is not a whole number of samples, or a non-round t: otherwise many samples
// fall exactly on F = ±t (e.g. Schwarz P with 24 samples a period and t = ½), a degenerate input.
AnalyticCase make_gyroid(const Grid& grid, double period, double t);
AnalyticCase make_schwarz_p(const Grid& grid, double period, double t);

// The ambiguous cell of paper Fig. 11. One cell whose corners are +1 at (0,0,0) and (1,1,1) and
// −1 at the other six. Its trilinear interpolant is F = −1 + 2[(1−x)(1−y)(1−z) + xyz]; along the
// body diagonal F(t,t,t) = 1 − 6t + 6t², and the only critical point of F in the cell is the body
// saddle at the centre, F(½,½,½) = −½ (the faces hold one positive corner each, so no face is
// ambiguous). Hence {F ≥ α} for α ∈ (−1, 1):
//   α > −½: two separate corner pieces (the isosurface is two disks in the cell)  — kFig11IsoDisks
//   α < −½: one piece, the corners joined by a tube along the diagonal (the isosurface in the cell
//           is a tunnel, an open cylinder)                                         — kFig11IsoTunnel
// Either way every piece is a topological ball, so the boundary's components have genus 0.
inline constexpr double kFig11Saddle = -0.5;
inline constexpr double kFig11IsoDisks = 0.0;
inline constexpr double kFig11IsoTunnel = -0.75;
// The bare 2×2×2 volume (a single cell; the in-region touches the cell faces, so cut_by_edge).
// Truth: tunnel → 1 component (genus 0), 1 piece; disks → 2 components (genus 0, 0), 2 pieces.
AnalyticCase make_fig11_cell(bool tunnel);
// The same cell padded to 4×4×4: samples (1,1,1) and (2,2,2) are +1, all 62 others −1, so the
// inner cell [1,2]³ is the ambiguous one and the in-region is closed inside the volume (every
// face on the volume edge is all −1). Truth as for the bare cell, not cut by the edge; the volume
// is the trilinear interpolant's (numeric quadrature).
AnalyticCase make_fig11_padded(bool tunnel);

// The bundled phantom (synth/phantom.hpp) as a case: n³ samples, iso 0, 2 components with genus
// {0, 1}, exact volume h³·V₁ and exact distance (voxels). Spacing 1 (the phantom is in voxels).
AnalyticCase make_phantom_case(int n);

// Every case above (phantom included) at a moderate size on a cube grid of n samples (n ≥ 33), plus
// the four Fig. 11 volumes, for sweeping tests.
std::vector<AnalyticCase> analytic_catalogue(int64_t n = 49);

}  // namespace ivmesh
