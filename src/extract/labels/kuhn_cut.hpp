// A mixed Kuhn tet cut and placed in space (issue 19): split_kuhn_tet's pieces with their points
// at the crossings of LabelVolume::crossing. Shared by the mesher, which emits the pieces, and the
// component bias solver (component_bias.hpp), which adds up their volumes, so both see the same cut.
#pragma once
#include <array>
#include <cstdint>

#include "extract/labels/kuhn_split.hpp"
#include "extract/labels/label_volume.hpp"

namespace ivmesh {

using Sample3 = std::array<int64_t, 3>;
using Pos3 = std::array<double, 3>;

struct PlacedCut {
  std::array<uint16_t, 4> label{};
  KuhnSplit split;              // one piece when the labels are all equal
  std::array<Pos3, 16> pos{};   // per split point
  bool coned = false;           // moved cut points twisted a prism: the coned split instead
};

// Kuhn tet t (0..5) of the voxel cell whose lowest sample is c: 0, e_a, e_a + e_b, (1,1,1) for
// the t-th order (a, b, ·) of the axes; kuhn_tets: all six.
std::array<Sample3, 4> kuhn_tet(const Sample3& c, int t);
std::array<std::array<Sample3, 4>, 6> kuhn_tets(const Sample3& c);

// Tet q (its corners' samples) cut by its labels.
PlacedCut cut_kuhn_tet(const LabelVolume& v, const std::array<Sample3, 4>& q);

// |6 × volume| of a tet given by four points.
double abs_volume6(const Pos3& a, const Pos3& b, const Pos3& c, const Pos3& d);

}  // namespace ivmesh
