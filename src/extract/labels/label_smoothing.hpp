// --smooth-labels S (issue 19): label boundaries are voxel staircases; smoothing each label's
// indicator with a Gaussian of S voxels and taking, per sample, the label of the largest smoothed
// indicator rounds them off, and placing each interface where the two smoothed indicators cross
// (LabelVolume::crossing) takes it off the voxel midpoints. Smoothing shrinks convex parts, so each
// label's indicator gets a bias that gives it back its sample count; a label that would still
// vanish keeps its original samples. Each indicator is smoothed only over its bounding box grown by 3 S.
#pragma once
#include "extract/labels/label_volume.hpp"

namespace ivmesh {

// Replaces labels.label by the argmax labels and fills labels.smoothed; recounts labels.voxels.
void smooth_labels(LabelVolume& labels, double sigma);

}  // namespace ivmesh
