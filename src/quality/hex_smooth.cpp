// Smoothing of one hex-mesh vertex (hex_improve.hpp): smart Laplacian, then ascent on the star's
// worst hexes, every candidate constrained to the vertex's role (quality/vertex_roles.hpp) and kept
// only if the star's worst scaled Jacobian strictly improves. No fold guard is needed: after
// pillowing each boundary face bounds one layer hex, which a fold would invert.
#include <algorithm>

#include "quality/ascent.hpp"
#include "quality/metrics.hpp"

namespace ivmesh::improve_detail {
namespace {

struct Score {
  double worst;
  bool better_than(const Score& o) const { return worst > o.worst; }
};

double hex_star_min(const Context& c, uint32_t v) {
  double q = 1e300;
  for (const uint32_t* h = c.hexes.begin(v); h != c.hexes.end(v); ++h) q = std::min(q, c.hex_q(*h));
  return q;
}

// v's neighbours along hex edges (for a boundary vertex only those on the boundary, so it stays
// in its surface's neighbourhood), sorted, each once.
std::vector<uint32_t> edge_neighbors(const Context& c, uint32_t v) {
  const bool inner = c.roles.role[v] == Role::interior;
  std::vector<uint32_t> nb;
  for (const uint32_t* h = c.hexes.begin(v); h != c.hexes.end(v); ++h) {
    const uint32_t* e = &c.m.hexes[8 * size_t(*h)];
    const int k = int(std::find(e, e + 8, v) - e);
    for (int j = 0; j < 3; ++j) {
      const uint32_t u = e[kHexCornerNeighbors[k][j]];
      if (inner || c.roles.role[u] != Role::interior) nb.push_back(u);
    }
  }
  sort_unique(nb);
  return nb;
}

}  // namespace

bool smooth_hex_vertex(Context& c, uint32_t v) {
  if (c.roles.role[v] == Role::fixed || c.hexes.size(v) == 0) return false;
  BestPosition bp(c.m, v, [&](uint32_t u) { return Score{hex_star_min(c, u)}; });
  auto try_at = [&](Vec3 p) {
    if (c.constrain(v, p)) bp.consider(p);
  };
  const std::vector<uint32_t> nb = edge_neighbors(c, v);
  Vec3 centroid;
  double edge = 0;
  for (uint32_t u : nb) centroid = centroid + vpos(c.m, u), edge += norm(vpos(c.m, u) - bp.start);
  if (nb.empty()) return false;
  try_at((1.0 / double(nb.size())) * centroid);
  set_pos(c.m, v, bp.best);
  ascend(c, c.hexes, [&](uint32_t h) { return c.hex_q(h); }, v, edge / double(nb.size()), bp, try_at);
  return !(bp.best == bp.start);
}

}  // namespace ivmesh::improve_detail
