// Validity repair for raw minimisers: a QEF minimiser can sit where one of its tets inverts or
// flattens. Each such vertex is moved, within its own cell, to the best of a few candidate
// positions (its current place, the cell centre, and a 5×5×5 grid over the cell's inner part):
// the one whose surrounding tets have the best worst Joe-Liu. Rounds repeat until no tet is bad.
#pragma once
#include <vector>

#include "core/mesh.hpp"
#include "core/vec3.hpp"

namespace ivmesh {

struct UntangleStats {
  size_t inverted_before = 0, inverted_after = 0, vertices_moved = 0;
};

// cell_size: the edge of each vertex's cell (0 for vertices that stay put; a power of two in index
// units). A movable vertex lies strictly inside its cell, so the cell and its centre (the vertex's
// anchor) follow from the vertex's position before untangling and this size.
UntangleStats untangle(Mesh& mesh, const std::vector<float>& cell_size_f);

}  // namespace ivmesh
