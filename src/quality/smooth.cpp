// Smoothing of one vertex (improve.hpp, step 2): smart Laplacian, then ascent on the star's worst
// tets. Every candidate is constrained to the vertex's role and kept only if the star's worst
// quality strictly improves with no boundary face flipped.
#include <algorithm>
#include <cmath>

#include "core/field.hpp"
#include "quality/ascent.hpp"

namespace ivmesh::improve_detail {
namespace {

struct Score {
  double worst;
  bool better_than(const Score& o) const { return worst > o.worst; }
};

// The centroid of v's neighbours: over its tets for an interior vertex, over its boundary faces
// for a boundary one (so it stays in its surface's neighbourhood).
Vec3 laplacian(const Context& c, uint32_t v) {
  const bool inner = c.roles.role[v] == Role::interior;
  const Stars& s = inner ? c.tets : c.tris;
  const std::vector<uint32_t>& conn = inner ? c.m.tets : c.m.tris;
  const size_t arity = inner ? 4 : 3;
  std::vector<uint32_t> nb;
  for (const uint32_t* e = s.begin(v); e != s.end(v); ++e)
    for (size_t k = 0; k < arity; ++k)
      if (conn[arity * *e + k] != v) nb.push_back(conn[arity * *e + k]);
  sort_unique(nb);
  Vec3 sum;
  for (uint32_t u : nb) sum = sum + vpos(c.m, u);
  return nb.empty() ? vpos(c.m, v) : (1.0 / double(nb.size())) * sum;
}

// The mean edge length of v's star (index units): the scale of its moves.
double mean_edge(const Context& c, uint32_t v) {
  double sum = 0;
  size_t n = 0;
  for (const uint32_t* t = c.tets.begin(v); t != c.tets.end(v); ++t)
    for (int k = 0; k < 4; ++k) {
      const uint32_t u = c.m.tets[4 * size_t(*t) + size_t(k)];
      if (u != v) sum += norm(vpos(c.m, u) - vpos(c.m, v)), ++n;
    }
  return n ? sum / double(n) : 0.0;
}

// Puts v's star in order of quality, worst first, so a candidate that spoils it is rejected at
// the first tets looked at (star_min's floor). Returns the worst; their qualities, in the new
// order, into `q`, and the star's worst squared edge ratio into ratio2.
double worst_tets_first(Context& c, uint32_t v, std::vector<double>& q, double& ratio2) {
  std::vector<std::pair<double, uint32_t>> k;
  ratio2 = 0;
  for (const uint32_t* t = c.tets.begin(v); t != c.tets.end(v); ++t) {
    double r2 = 0;
    k.push_back({(++Context::evals, tet_objective(c.frame, c.m, *t, r2)), *t});
    ratio2 = std::max(ratio2, r2);
  }
  std::sort(k.begin(), k.end());
  uint32_t* out = c.tets.list.data() + c.tets.start[v];
  q.clear();
  for (const auto& e : k) *out++ = e.second, q.push_back(e.first);
  return k.front().first;
}

}  // namespace

bool smooth_vertex(Context& c, uint32_t v) {
  if (c.roles.role[v] == Role::fixed || c.tets.size(v) == 0) return false;
  // The star's qualities at the best place so far (first where v starts), for the ascent's
  // direction, and at the candidate last scored: so neither is evaluated twice.
  std::vector<double> at_best, at_candidate(c.tets.size(v));
  double ratio2 = 0;
  const double start = worst_tets_first(c, v, at_best, ratio2);
  bool started = false;
  const Context::Guard guard = c.guard(v, ratio2);
  double floor = -1e300;  // the best so far: a candidate at or below it is rejected at its first such tet
  auto eval = [&](uint32_t u) {
    double q = start, r2 = -1;  // the candidate star's worst squared edge ratio, found with q
    if (started) q = c.star_min(u, floor, &r2, at_candidate.data());
    else Context::evals += c.tets.size(u), started = true;  // counted as the star_min it stands for
    return Score{q > floor && !c.kept(u, guard, r2) ? -2.0 : q};
  };
  BestPosition bp(c.m, v, eval);
  auto try_at = [&](Vec3 p) {
    floor = bp.score.worst;
    if (!c.constrain(v, p)) return;
    bp.consider(p);
    if (bp.score.worst > floor) at_best.swap(at_candidate);  // taken: all its tets were looked at
  };
  try_at(laplacian(c, v));
  set_pos(c.m, v, bp.best);
  ascend(c, c.tets, [&](uint32_t t) { return c.tet_q(t); }, v, mean_edge(c, v), bp, try_at, &at_best);
  return !(bp.best == bp.start);
}

}  // namespace ivmesh::improve_detail
