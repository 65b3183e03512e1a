// The tets of a coarse label-octree leaf (level l ≥ 1, edge 2^l): each face triangulated by a pure
// function of the face and the points on its boundary (its Kuhn diagonal, its four quarter squares
// when finer leaves lie across it, or a fan from its centre over its corners and split edges'
// midpoints), coned to the cell's centre. Every vertex is a sample (the centre and face points of
// a cell of edge ≥ 2 are samples). Uniform leaves are these tets; two-label leaves (--tol) cut them
// as the Kuhn tets are cut (kuhn_cut.hpp). Neighbours agree on every shared face.
#pragma once
#include <array>
#include <cstdint>
#include <functional>

namespace ivmesh {

class LabelOctree;

using CellTet = std::array<std::array<int64_t, 3>, 4>;

// f(tet) for every tet of the level-l leaf c. tree: whose neighbours split the faces and edges;
// nullptr: none do (the cell's faces as two triangles each).
void for_each_coarse_tet(const LabelOctree* tree, int l, const std::array<int64_t, 3>& c, const std::function<void(const CellTet&)>& f);

}  // namespace ivmesh
