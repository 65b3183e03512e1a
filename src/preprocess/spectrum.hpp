// The contour spectrum (Bajaj, Pascucci & Schikore 1997; paper §3): for a range of isovalues α, the
// isosurface's area, the volume of F ≥ α and the gradient integral ∫_{F=α} |∇F| dA, from which the
// isovalues where material boundaries are sharpest are suggested.
//
// The field is the samples' piecewise-linear interpolant on the Freudenthal split of each voxel
// cell into 6 tets around its main diagonal (the contour spectrum's own setting). Per tet every
// quantity is exact and closed-form in the four sorted values alone: F is linear there, so the
// volume below α is the CDF of a quadratic B-spline with those knots, the section's area is |∇F|
// times its density (coarea), and |∇F| is constant. Under refinement of the sampling this converges to the trilinear field's
// figures. On a 65³ sphere SDF the volume is within 0.1% of 4/3πr³ at a radius of 25 voxels and
// 1.3% at 6 (the interpolant rounds the cone of |x| at the centre), the area within half that.
//
// Lengths are physical (spacing applied; the direction matrix, a rotation, changes none of them).
#pragma once
#include <cstdint>
#include <vector>

#include "core/volume.hpp"

namespace ivmesh {

struct SpectrumParams {
  int bins = 256;        // isovalues, evenly spaced over [lo, hi]
  bool range_set = false;
  double lo = 0, hi = 0; // default: the samples' range, each end moved half a bin inward
};

struct Spectrum {
  std::vector<double> isovalues;
  std::vector<double> area;               // physical units²
  std::vector<double> volume;             // of F ≥ α, physical units³
  std::vector<double> gradient_integral;  // ∫ |∇F| dA, data units · physical units
  std::vector<double> suggested;          // strongest first
};

// Throws a usage Error for bins < 2 or an empty range, an input Error for a volume with fewer
// than 2 samples on an axis.
Spectrum contour_spectrum(const Volume& volume, const SpectrumParams& params);

// Isovalues where the mean gradient on the surface (gradient_integral / area) peaks: local maxima
// of that curve inside the range, over the isovalues whose surface has at least kMinAreaShare of
// the largest area, ranked by prominence; at most `most`, each at least 5% of the strongest one's
// prominence.
std::vector<double> suggest_isovalues(const Spectrum& s, int most = 4);

// Isovalues whose surface is smaller than this share of the largest one are not suggested: a few
// voxels of metal or noise can have the steepest edges of all, but are not a material boundary.
inline constexpr double kMinAreaShare = 0.01;

}  // namespace ivmesh
