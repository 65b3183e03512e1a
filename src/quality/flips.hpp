// Topological improvement (DESIGN §4 "Quality", after Klingner & Shewchuk 2007): 2-3 flips and
// edge removal (3-2, 4-4 and rings of up to kMaxRing tets, the best triangulation of the ring by
// Klincsek's dynamic programme), tried on the edges and faces of the worst tets. A change replaces
// a cavity's tets by others with the same outer faces, so the boundary surface, its tags and the
// vertices stay; it is kept only when the cavity's worst quality (the smoothing's objective)
// strictly rises, every new tet is positively oriented and no edge ratio rises above the cavity's
// worst or the mesh's worst before improvement. Internal to src/quality/improve*.cpp.
#pragma once
#include <array>
#include <cstddef>
#include <vector>

#include "quality/improve_context.hpp"

namespace ivmesh::improve_detail {

inline constexpr size_t kMaxRing = 7;

// A candidate change: the cavity `gone` (tet indices) becomes `made` (positively oriented, ordered
// corners), whose qualities are `made_q` and worst `worst`. Empty `made`: none.
struct Flip {
  std::vector<uint32_t> gone;
  std::vector<std::array<uint32_t, 4>> made;
  std::vector<double> made_q;
  double worst = -2;
  // Boundary faces rewritten (remove_boundary_edge): face index, new outward corners.
  std::vector<std::pair<uint32_t, std::array<uint32_t, 3>>> faces;
  bool none() const { return gone.empty(); }
};

// Whether (a, b, x) is a boundary face, a face of a tet or boundary, and whether p and q share an
// edge (through the stars).
bool is_boundary_face(const Context& c, uint32_t a, uint32_t b, uint32_t x);
bool has_face(const Context& c, uint32_t a, uint32_t b, uint32_t x);
bool has_edge(const Context& c, uint32_t p, uint32_t q);
// Fills f.made_q and f.worst, and says whether f improves its cavity as above.
bool improves(const Context& c, Flip& f);

// Tet t's corners other than a and b, ordered so that (a, b, p, q) is positively oriented.
std::pair<uint32_t, uint32_t> opposite_pair(const Mesh& m, size_t t, uint32_t a, uint32_t b);

// Klincsek's dynamic programme over the polygon `ring` (at most kMaxRing corners, in the order
// that makes (a, b, ring[i], ring[i+1]) positive), each triangle joined to b and to a: the
// triangulation whose worst tet is best, its tets appended to `made` (none when worst ≤ 0), and
// `top`, the corner of the triangle on the closing chord (0, n − 1). Chords that are edges
// already are not used, the closing one apart (the caller's to check).
struct Triangulation {
  double worst = -1e300;
  size_t top = 0;
};
Triangulation best_triangulation(const Context& c, const std::vector<uint32_t>& ring, uint32_t a, uint32_t b,
                                 std::vector<std::array<uint32_t, 4>>& made);

// The best removal of edge (a, b): none when it is a boundary edge, its ring is longer than
// kMaxRing, crosses regions or no triangulation improves it.
Flip remove_edge(const Context& c, uint32_t a, uint32_t b);
// The same for a boundary edge (boundary_flip.cpp): its open fan re-triangulated, the two boundary
// faces at it turned to the new edge between their far corners; none where the surface would move.
Flip remove_boundary_edge(const Context& c, uint32_t a, uint32_t b);
// The 2-3 flip of tet t's face opposite its corner k: none on the boundary or without gain.
Flip flip23(const Context& c, size_t t, int k);

struct FlipCounts {
  size_t flips23 = 0, removals = 0, boundary = 0;
  size_t evaluations = 0;
};

// One round over `bad` (worst first): each tet's best change (computed in parallel on the mesh as
// it is), then in that order those whose cavities share no vertex with one already taken. Rewrites
// m.tets, m.tet_region, the cached qualities q and c.tets. Stops taking tets once `budget`
// evaluations are spent (checked per block, on exact counts), so the result never depends on
// threads.
// Drops the tets marked dead (~0 in their first corner), in order, with their q and region.
void drop_dead_tets(Mesh& m, std::vector<double>& q);

FlipCounts flip_round(Context& c, std::vector<double>& q, const std::vector<size_t>& bad, size_t budget);

}  // namespace ivmesh::improve_detail
