// Validity repair for raw minimisers: a QEF minimiser can sit where one of its tets inverts or
// flattens, or where two boundary triangles fold onto each other. For each such tet or fold, one
// of its vertices is moved within its own cell (the segment toward the cell centre, then grids over
// the cell): the vertex and position that repair its star with the smallest move from the
// minimiser. Rounds repeat until nothing is bad; what is left is pulled toward the cell centres as
// a group.
#pragma once
#include <vector>

#include "core/mesh.hpp"
#include "core/vec3.hpp"

namespace ivmesh {

struct UntangleStats {
  size_t inverted_before = 0, inverted_after = 0, vertices_moved = 0;
  size_t folds_before = 0, folds_after = 0;  // boundary folds (pairs of triangles on one edge)
};

// anchor: cell centre of each vertex; cell_size: its cell's edge (0 for vertices that stay put).
UntangleStats untangle(Mesh& mesh, const std::vector<Vec3>& anchor, const std::vector<double>& cell_size);

}  // namespace ivmesh
