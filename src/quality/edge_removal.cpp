// Edge removal (quality/flips.hpp): the tets around an interior edge (a, b) are replaced by the
// best triangulation of their ring, each triangle joined to a and to b (Shewchuk, "Two
// discrete optimization algorithms for the topological improvement of tetrahedral meshes").
#include <algorithm>

#include "quality/flips.hpp"

namespace ivmesh::improve_detail {

// Tet t's corners other than a and b, ordered so that (a, b, p, q) is positively oriented: an
// even permutation of t's own order.
std::pair<uint32_t, uint32_t> opposite_pair(const Mesh& m, size_t t, uint32_t a, uint32_t b) {
  const uint32_t* v = &m.tets[4 * t];
  int pos[4], n = 2;
  for (int k = 0; k < 4; ++k) pos[v[k] == a ? 0 : v[k] == b ? 1 : n++] = k;
  int inversions = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) inversions += pos[i] > pos[j];
  const uint32_t p = v[pos[2]], q = v[pos[3]];
  return inversions % 2 == 0 ? std::pair{p, q} : std::pair{q, p};
}

namespace {

// The ring around (a, b) in the order (a, b, ring[i], ring[i+1]) is positive; empty when the tets
// do not close around the edge (a boundary edge) or the ring is too long.
std::vector<uint32_t> edge_ring(const Context& c, uint32_t a, uint32_t b, std::vector<uint32_t>& tets) {
  std::vector<std::pair<uint32_t, uint32_t>> arcs;
  for (const uint32_t* t = c.tets.begin(a); t != c.tets.end(a); ++t) {
    const uint32_t* v = &c.m.tets[4 * size_t(*t)];
    if (v[0] == b || v[1] == b || v[2] == b || v[3] == b) {
      if (arcs.size() == kMaxRing) return {};
      tets.push_back(*t);
      arcs.push_back(opposite_pair(c.m, *t, a, b));
    }
  }
  if (arcs.size() < 3) return {};
  std::vector<uint32_t> ring{arcs[0].first};
  uint32_t next = arcs[0].second;
  while (next != ring[0]) {
    if (ring.size() == arcs.size()) return {};
    ring.push_back(next);
    const auto it = std::find_if(arcs.begin(), arcs.end(), [&](const auto& e) { return e.first == next; });
    if (it == arcs.end()) return {};
    next = it->second;
  }
  return ring.size() == arcs.size() ? ring : std::vector<uint32_t>{};
}

// The triangle (i, k, j) of the ring, i < k < j, makes (ring i, k, j, b) and (ring k, i, j, a).
std::array<std::array<uint32_t, 4>, 2> pair_of(const std::vector<uint32_t>& r, size_t i, size_t k, size_t j,
                                               uint32_t a, uint32_t b) {
  return {{{r[i], r[k], r[j], b}, {r[k], r[i], r[j], a}}};
}

}  // namespace

Triangulation best_triangulation(const Context& c, const std::vector<uint32_t>& ring, uint32_t a, uint32_t b,
                                 std::vector<std::array<uint32_t, 4>>& made) {
  const size_t n = ring.size();
  Triangulation out;
  if (n < 3) return out;
  // Klincsek: best[i][j], the best worst quality of a triangulation of the sub-polygon i..j.
  constexpr double kNone = -1e300;
  double best[kMaxRing][kMaxRing];
  size_t pick[kMaxRing][kMaxRing] = {};
  for (size_t len = 1; len < n; ++len)
    for (size_t i = 0; i + len < n; ++i) {
      const size_t j = i + len;
      best[i][j] = len == 1 ? 1e300 : kNone;
      // A chord that is already an edge elsewhere would duplicate it (the closing one is the
      // ring's own edge, or a new boundary edge checked by the caller).
      if (len > 1 && len < n - 1 && has_edge(c, ring[i], ring[j])) continue;
      for (size_t k = i + 1; k < j; ++k) {
        double w = std::min(best[i][k], best[k][j]);
        if (w <= best[i][j]) continue;
        for (const auto& t : pair_of(ring, i, k, j, a, b)) {
          ++Context::evals;
          w = std::min(w, tet_objective(c.frame, vpos(c.m, t[0]), vpos(c.m, t[1]), vpos(c.m, t[2]), vpos(c.m, t[3])));
        }
        if (w > best[i][j]) best[i][j] = w, pick[i][j] = k;
      }
    }
  out.worst = best[0][n - 1];
  out.top = pick[0][n - 1];
  if (!(out.worst > 0)) return out;
  std::vector<std::pair<size_t, size_t>> todo{{0, n - 1}};
  while (!todo.empty()) {
    const auto [i, j] = todo.back();
    todo.pop_back();
    if (j - i < 2) continue;
    const size_t k = pick[i][j];
    for (const auto& t : pair_of(ring, i, k, j, a, b)) made.push_back(t);
    todo.push_back({i, k});
    todo.push_back({k, j});
  }
  return out;
}

Flip remove_edge(const Context& c, uint32_t a, uint32_t b) {
  Flip f;
  const std::vector<uint32_t> ring = edge_ring(c, a, b, f.gone);
  const size_t n = ring.size();
  if (n == 0) return {};
  for (uint32_t t : f.gone)
    if (!c.m.tet_region.empty() && c.m.tet_region[t] != c.m.tet_region[f.gone[0]]) return {};
  for (uint32_t p : ring)
    if (is_boundary_face(c, a, b, p)) return {};
  if (n == 3 && has_face(c, ring[0], ring[1], ring[2])) return {};  // a 3-2 flip's new face exists
  if (!(best_triangulation(c, ring, a, b, f.made).worst > 0)) return {};
  if (!improves(c, f)) return {};
  return f;
}

}  // namespace ivmesh::improve_detail
