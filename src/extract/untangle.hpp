// Validity repair for raw minimisers: a QEF minimiser can sit where one of its tets inverts or
// flattens, or where two boundary triangles fold onto each other. For each such tet or fold, one
// of its vertices is moved within its own cell (the segment toward the cell centre, then grids over
// the cell): the vertex and position that repair its star with the smallest move from the
// minimiser. Rounds repeat until nothing is bad; what is left is pulled toward the cell centres as
// a group. Should anything still be bad (2:1 transitions, where the cell centres themselves make a
// flat tet), the interior lattice points of those tets may move too and the repair runs again,
// each move then chosen by how much it reduces the bad tets' negative quality. Last, sweeps over
// two rings around what is still bad let the neighbours make room, in boxes 1.5 times as wide (a
// vertex may then leave its cell by up to a sixth of it; every move keeps its star valid).
#pragma once
#include <vector>

#include "core/mesh.hpp"
#include "core/vec3.hpp"

namespace ivmesh {

struct UntangleStats {
  size_t inverted_before = 0, inverted_after = 0, vertices_moved = 0;
  size_t folds_before = 0, folds_after = 0;  // boundary folds (pairs of triangles on one edge)
};

// cell_size: the edge of each vertex's cell (0 for vertices that stay put; a power of two in index
// units). A movable vertex lies strictly inside its cell, so the cell and its centre (the vertex's
// anchor) follow from the vertex's position before untangling and this size.
UntangleStats untangle(Mesh& mesh, const std::vector<float>& cell_size_f);

// The anchors (cell centres) of the movable vertices, from their positions and cell sizes (exact in
// binary: cells' corners are multiples of their power-of-two size); zero for fixed vertices.
std::vector<Vec3> cell_anchors(const Mesh& mesh, const std::vector<float>& cell_size);

}  // namespace ivmesh
