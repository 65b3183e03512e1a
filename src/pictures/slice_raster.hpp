// A slice scene drawn into pixels (for PNG): grey voxels as blocks, cut polygons filled over them
// (fill_alpha), element edges in a darker shade when big enough, the boundary's outline in
// black, and the legend (region swatches with their numbers, or the quality colour bar from 0 at
// the bottom to the maximum at the top).
#pragma once
#include "pictures/raster.hpp"
#include "pictures/slice_scene.hpp"

namespace ivmesh {

Raster render_slice(const SliceScene& scene);

}  // namespace ivmesh
