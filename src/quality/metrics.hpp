// Element quality metrics (DESIGN §4 "Quality"), plus small statistics helpers shared by the
// checker, the quality stages and reports. Pure functions of the element's corner positions.
//
// Tet metrics (corners a, b, c, d; positive orientation means det(b−a, c−a, d−a) > 0):
//   signed volume   det(b−a, c−a, d−a) / 6
//   edge ratio      longest / shortest of the 6 edges (+inf when an edge has length 0)
//   Joe-Liu         12 (3|V|)^{2/3} / Σ lᵢ², signed like V: 1 for the regular tet, 0 for a
//                   degenerate one, negative for an inverted one (so "min Joe-Liu > 0" means
//                   "no inverted or flat tet"). This is the paper's Eq. 6 with |s| = 6V.
//   dihedral        the 6 interior dihedral angles in degrees, each in [0, 180], measured between
//                   the two faces at an edge independently of orientation; min and max reported
//   radius ratio    3 r_in / r_circ, signed like V: 1 for the regular tet, 0 when degenerate
// Hex metrics (VTK_HEXAHEDRON order: 0-1-2-3 the bottom quad counter-clockwise seen from the top,
// 4-5-6-7 above them):
//   corner Jacobian at corner i: det(e1, e2, e3) of the three edges leaving i, ordered so a
//                   right-handed hex gives a positive value
//   scaled Jacobian min over the 8 corners of det / (|e1||e2||e3|): 1 for a box, ≤ 0 when some
//                   corner is inverted or flat
//   volume          exact volume of the trilinear hex (2×2×2 Gauss rule of det J, exact since
//                   det J has degree ≤ 2 in each parametric variable)
//   edge ratio      longest / shortest of the 12 edges
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/vec3.hpp"

namespace ivmesh {

struct TetQuality {
  double volume = 0;       // signed
  double edge_ratio = 0;   // longest / shortest
  double joe_liu = 0;      // signed, 1 = regular
  double min_dihedral = 0; // degrees
  double max_dihedral = 0; // degrees
  double radius_ratio = 0; // signed, 1 = regular
  double max_edge = 0;     // longest edge length (the tet's local length scale)
};

double tet_signed_volume(Vec3 a, Vec3 b, Vec3 c, Vec3 d);
double tet_joe_liu(Vec3 a, Vec3 b, Vec3 c, Vec3 d);
double tet_radius_ratio(Vec3 a, Vec3 b, Vec3 c, Vec3 d);
double tet_edge_ratio(Vec3 a, Vec3 b, Vec3 c, Vec3 d);
// min and max interior dihedral angle, degrees.
std::array<double, 2> tet_dihedral_range(Vec3 a, Vec3 b, Vec3 c, Vec3 d);
// All tet metrics at once (cheaper than calling each).
TetQuality tet_quality(Vec3 a, Vec3 b, Vec3 c, Vec3 d);

// The three corner neighbours of each hex corner, in the order whose determinant is positive for
// a right-handed VTK hexahedron.
inline constexpr int kHexCornerNeighbors[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
                                                  {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
// The 12 edges of a VTK hexahedron.
inline constexpr int kHexEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                         {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

struct HexQuality {
  double volume = 0;
  double edge_ratio = 0;
  double scaled_jacobian = 0;  // min over corners of the normalized corner determinant
  double min_corner_det = 0;   // min over corners of the raw corner determinant
  double max_edge = 0;
};

// Corner Jacobian determinant at corner i (raw, not normalized).
double hex_corner_jacobian(const std::array<Vec3, 8>& p, int corner);
double hex_scaled_jacobian(const std::array<Vec3, 8>& p);
double hex_volume(const std::array<Vec3, 8>& p);
HexQuality hex_quality(const std::array<Vec3, 8>& p);

// Running min / max / sum over a set of values, merged in a fixed order for determinism.
struct Stats {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  double sum = 0;
  size_t count = 0;
  void add(double v) {
    if (v < min) min = v;
    if (v > max) max = v;
    sum += v;
    ++count;
  }
  void merge(const Stats& o) {
    if (o.min < min) min = o.min;
    if (o.max > max) max = o.max;
    sum += o.sum;
    count += o.count;
  }
  double mean() const { return count ? sum / double(count) : 0.0; }
};

// A fixed-bin histogram over [lo, hi): `bins` equal bins, plus counts below lo and at/above hi
// (NaN counts as above).
struct Histogram {
  double lo = 0, hi = 1;
  std::vector<uint64_t> counts;
  uint64_t below = 0, above = 0;
  Histogram() = default;
  Histogram(double lo_, double hi_, int bins) : lo(lo_), hi(hi_), counts(size_t(bins), 0) {}
  void add(double v) {
    if (v < lo) {
      ++below;
      return;
    }
    if (!(v < hi)) {
      ++above;
      return;
    }
    size_t b = size_t((v - lo) / (hi - lo) * double(counts.size()));
    if (b >= counts.size()) b = counts.size() - 1;
    ++counts[b];
  }
  void merge(const Histogram& o) {
    for (size_t i = 0; i < counts.size() && i < o.counts.size(); ++i) counts[i] += o.counts[i];
    below += o.below;
    above += o.above;
  }
};

}  // namespace ivmesh
