// The colours of slice pictures. Regions: a fixed palette of 10 (matplotlib's "tab10"), region r
// drawn in kRegionPalette[r mod 10], so region 1 is orange, 2 green, 3 red, 4 purple, ...
// Quality: the viridis ramp (dark purple = bad, yellow = good) over [0, 70.53] degrees of minimum
// dihedral angle for tets (70.53 is the regular tet's) and [0, 1] of scaled Jacobian for hexes.
#pragma once
#include <cstdint>

namespace ivmesh {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

inline constexpr Rgb kRegionPalette[10] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},  {214, 39, 40},
                                           {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127},
                                           {188, 189, 34},  {23, 190, 207}};
inline constexpr double kTetQualityMax = 70.528779;  // degrees: the regular tet's dihedral angle

Rgb region_colour(int32_t region);
// t in [0, 1] (clamped) along viridis.
Rgb ramp_colour(double t);
// The ramp position of an element's quality (tets: min dihedral in degrees; hexes: scaled Jacobian).
double quality_position(double quality, bool hex);
// `c` scaled towards black by `f` in [0, 1] (element edges are drawn in a darker shade of their fill).
Rgb darker(Rgb c, double f);

}  // namespace ivmesh
