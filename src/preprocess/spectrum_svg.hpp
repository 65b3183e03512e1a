// spectrum_svg: the contour spectrum as a page a person reads at a glance: area, volume of F >= α
// and gradient integral in three stacked panels over one isovalue axis, each with its own scale,
// and the suggested isovalues as labelled dashed lines across all three.
#pragma once
#include <string>

#include "preprocess/spectrum.hpp"

namespace ivmesh {

std::string spectrum_svg(const Spectrum& s, const std::string& title);

}  // namespace ivmesh
