// Uniform hexahedral extraction (paper §4.3): one hex per in-sample, from the minimisers of its 8
// surrounding voxel cells (cell centres for interior cells), in VTK_HEXAHEDRON order. Boundary quads
// are the hex faces toward out-samples, tagged by the surface crossed.
#pragma once
#include "extract/dual_context.hpp"

namespace ivmesh {

struct HexStats {
  size_t hexes = 0;
};

HexStats hexahedralize(DualContext& ctx);

}  // namespace ivmesh
