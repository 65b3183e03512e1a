// A slice scene as SVG, in the same layout as the PNG (pictures/slice_scene.hpp): the grey plane
// as an embedded PNG at one pixel per voxel (scaled up, image-rendering pixelated), each cut
// polygon a <polygon>, the outline a <path>, and a legend with text (region numbers, or the
// quality colour bar with its metric's name and range).
#pragma once
#include <string>

#include "pictures/slice_scene.hpp"

namespace ivmesh {

std::string slice_svg(const SliceScene& scene);

}  // namespace ivmesh
