// Validity repair for raw minimisers: a QEF minimiser can sit where one of its tets inverts. Such
// vertices are pulled toward their cell's centre (halving the offset each round, finally snapping
// to it); with every minimiser at its cell centre the case table's tets are all positive.
#pragma once
#include <vector>

#include "core/mesh.hpp"
#include "core/vec3.hpp"

namespace ivmesh {

struct UntangleStats {
  size_t inverted_before = 0, inverted_after = 0, vertices_moved = 0;
};

UntangleStats untangle(Mesh& mesh, const std::vector<Vec3>& anchor, const std::vector<uint8_t>& movable);

}  // namespace ivmesh
