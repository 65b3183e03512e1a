// Each connected component of a label keeps its voxel count (issue 19). Unbiased, an interface
// crosses every Kuhn edge between two labels at its midpoint: flat voxel-face steps, exact where
// flat, but chamfered at convex edges and corners, so small components lose volume (a lone sample
// keeps half its voxel). A bias b per component moves its crossings: on edge u→v the interface
// lies where (1 + b_u)(1 − t) = (1 + b_v) t (LabelVolume::crossing). Every cut point still depends
// only on the samples of its own edge, face or tet, so the mesh stays conforming.
// Components join a label's samples along the Kuhn triangulation's edges (as the mesh joins
// them). Only a component whose unbiased meshed volume is off its voxel count by more than 2% gets
// a bias, solved by safeguarded secant rounds on the exact meshed volume of its mixed voxel cells;
// the others (large, flat ones) keep 0, so their interfaces stay at the voxel mid-faces. A sample
// on the volume's box counts the part of its voxel inside the box (the mesh ends at the samples).
#pragma once
#include <cstddef>

#include "extract/labels/label_volume.hpp"

namespace ivmesh {

struct ComponentBiasStats {
  size_t components = 0, biased = 0;
  double worst_before = 0, worst_after = 0;  // largest relative volume error of a component
};

// Fills labels.component and labels.component_bias (left empty when no component needs a bias).
ComponentBiasStats balance_components(LabelVolume& labels);

}  // namespace ivmesh
