// The merge test of --tol in labels mode (issue 19): whether a coarse label-octree cell whose
// samples carry exactly two labels may stay one leaf, its tets (coarse_cell.hpp) cut by the
// multi-material rule of the Kuhn tets (kuhn_cut.hpp) instead of its voxel cells' Kuhn tets.
// Let d be the labels' indicator difference at the samples (±(1 + b) unsmoothed, b the sample's
// component bias, so that d_c crosses edges where LabelVolume::crossing does; the smoothed
// indicators' difference with --smooth-labels) and d_c its linear interpolation on each coarse
// tet, whose zero set is the coarse cut. The cell passes when
// - every sample's d has its label's sign;
// - each label's samples in the cell are connected (along Kuhn edges): one interface sheet, no
//   tunnel or island for the coarse cut to miss;
// - every sample lies on its label's side of the coarse cut (d_c ≥ 0 for the first label, ≤ 0
//   for the second);
// - every fine cut point (the crossing on a Kuhn edge between the labels) lies within tol voxels
//   of the coarse cut: |d_c(x)| / |∇d_c| ≤ tol in a coarse tet holding x (tol infinite: cells
//   at most --min-size voxels, where the first three alone decide).
#pragma once
#include <array>
#include <cstdint>

#include "extract/labels/label_volume.hpp"

namespace ivmesh {

class LabelOctree;

// The level-l cell c (l ≥ 1, every sample inside the volume) with labels a ≠ b: the first two
// conditions, which do not depend on how the cell's faces are split.
bool two_label_samples_fit(const LabelVolume& v, int l, const std::array<int64_t, 3>& c, uint16_t a, uint16_t b);
// The last two, on the cell's tets. tree: whose neighbours split its faces (nullptr: none, the
// test before balancing).
bool coarse_cut_within(const LabelVolume& v, const LabelOctree* tree, int l, const std::array<int64_t, 3>& c, uint16_t a,
                       uint16_t b, double tol);
// Label a's meshed volume in the leaf as its tets cut it, less its volume on the voxel cells' Kuhn
// tets (what component_bias.hpp solved the biases on).
double coarse_volume_change(const LabelVolume& v, const LabelOctree& tree, int l, const std::array<int64_t, 3>& c, uint16_t a);

}  // namespace ivmesh
