// Edge contraction (paper §7): the short edges of the worst tets are collapsed, one end (r) onto
// the other (k), which stays where it is, so a boundary vertex stays on its surface. Allowed when
// r is interior, or r slides on a surface and (k, r) is a boundary edge whose faces, and all of
// r's, carry one tag (boundary to boundary only on the same surface); features, cap, outer and
// tag-meeting vertices are never removed. The link condition (with the boundary coned to a
// virtual vertex, Dey et al.) keeps the mesh a manifold of the same topology; a contraction is
// kept only when the worst quality of the two stars strictly rises, no tet inverts, no edge ratio
// rises above the stars' worst or the mesh's worst before improvement, and no boundary face
// turns over or folds. Only edges much shorter (kShort) than their tet's longest and than the mean
// edge at their ends are tried, so the adaptive grading is not coarsened. Internal to src/quality/improve*.cpp.
#pragma once
#include <cstddef>
#include <vector>

#include "quality/improve_context.hpp"

namespace ivmesh::improve_detail {

inline constexpr double kShort = 0.5;

struct ContractCounts {
  size_t contracted = 0, evaluations = 0;
};

// One round over `bad` (worst first), as flip_round: each tet's best contraction found in
// parallel, then those whose stars share no vertex with one already taken. Rewrites the tets,
// boundary faces, q and the stars; removed vertices stay, unused, for drop_unused_vertices.
ContractCounts contract_round(Context& c, std::vector<double>& q, const std::vector<size_t>& bad, size_t budget);

// Tets whose edge ratio is above this (physical space) have their shortest edge contracted
// where that lowers the stars' worst edge ratio (the goal is 5; the objective alone lets
// short edges be).
inline constexpr double kRatioTarget = 5;

// One round over `tets` (highest edge ratio first) as contract_round, each tet's shortest edge
// contracted where its stars' worst edge ratio falls and their worst quality stays at least
// min(what it was, kTargetQuality).
ContractCounts ratio_contract_round(Context& c, std::vector<double>& q, const std::vector<size_t>& tets, size_t budget);

// Lk(a) ∩ Lk(b) = Lk(ab), the boundary coned to a virtual vertex (for tests).
bool link_condition(const Context& c, uint32_t a, uint32_t b);

// Removes the vertices no tet or face uses, renumbering the rest in order.
void drop_unused_vertices(Mesh& m);

}  // namespace ivmesh::improve_detail
