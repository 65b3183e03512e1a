// Smoothing of one vertex (improve.hpp, step 2): smart Laplacian, then ascent on the star's worst
// tets. Every candidate is constrained to the vertex's role and kept only if the star's worst
// quality strictly improves with no boundary face flipped.
#include <algorithm>
#include <cmath>

#include "core/field.hpp"
#include "quality/improve_context.hpp"
#include "quality/star_search.hpp"

namespace ivmesh::improve_detail {
namespace {

// Tets within this of the star's worst are active: the ascent serves them together.
constexpr double kActive = 0.02;
constexpr int kAscentSteps = 4;  // ascent iterations per vertex
constexpr int kLineSteps = 5;    // halvings of the step, from a quarter of the star's mean edge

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
// the first tets looked at (star_min's floor).
void worst_tets_first(Context& c, uint32_t v) {
  std::vector<std::pair<double, uint32_t>> k;
  for (const uint32_t* t = c.tets.begin(v); t != c.tets.end(v); ++t) k.push_back({c.tet_q(*t), *t});
  std::sort(k.begin(), k.end());
  uint32_t* out = c.tets.list.data() + c.tets.start[v];
  for (const auto& e : k) *out++ = e.second;
}

// The allowed directions at p: all for interior vertices, the tangent plane of the isosurface or
// the cap plane for boundary ones.
Vec3 tangential(const Context& c, uint32_t v, Vec3 d) {
  const Role r = c.roles.role[v];
  if (r == Role::plane) d[c.roles.plane_axis[v]] = 0;
  if (r == Role::surface1 || r == Role::surface2) {
    const Vec3 g = interpolant_gradient_index(c.vol, vpos(c.m, v));
    const double g2 = norm2(g);
    if (g2 > 0) d = d - (dot(d, g) / g2) * g;
  }
  return d;
}

// Ascent direction: the sum of the normalised gradients (central differences) of the active tets.
Vec3 ascent_direction(Context& c, uint32_t v, double worst, double h) {
  const Vec3 p = vpos(c.m, v);
  Vec3 dir;
  for (const uint32_t* t = c.tets.begin(v); t != c.tets.end(v); ++t) {
    if (c.tet_q(*t) > worst + kActive) continue;
    Vec3 g;
    const double here = c.tet_q(*t);  // forward differences: h is tiny against the tet
    for (int a = 0; a < 3; ++a) {
      Vec3 e;
      e[a] = h;
      set_pos(c.m, v, p + e);
      g[a] = (c.tet_q(*t) - here) / h;
    }
    set_pos(c.m, v, p);
    const double l = norm(g);
    if (l > 0) dir = dir + (1.0 / l) * g;
  }
  return tangential(c, v, dir);
}

}  // namespace

bool smooth_vertex(Context& c, uint32_t v) {
  if (c.roles.role[v] == Role::fixed || c.tets.size(v) == 0) return false;
  worst_tets_first(c, v);
  const Context::Guard guard = c.guard(v);
  double floor = -1e300;  // the best so far: a candidate at or below it is rejected at its first such tet
  auto eval = [&](uint32_t u) {
    const double q = c.star_min(u, floor);
    return Score{q > floor && !c.kept(u, guard) ? -2.0 : q};
  };
  BestPosition bp(c.m, v, eval);
  auto try_at = [&](Vec3 p) {
    floor = bp.score.worst;
    if (c.constrain(v, p)) bp.consider(p);
  };
  try_at(laplacian(c, v));
  set_pos(c.m, v, bp.best);
  const double scale = mean_edge(c, v);
  for (int it = 0; it < kAscentSteps; ++it) {
    const Vec3 here = bp.best;
    const Vec3 d = ascent_direction(c, v, bp.score.worst, 1e-5 * scale);
    const double l = norm(d);
    if (!(l > 0)) break;
    const double before = bp.score.worst;
    double step = 0.25 * scale;
    for (int k = 0; k < kLineSteps && !(bp.score.worst > before); ++k, step *= 0.5) try_at(here + (step / l) * d);
    set_pos(c.m, v, bp.best);
    if (!(bp.score.worst > before)) break;
  }
  return !(bp.best == bp.start);
}

}  // namespace ivmesh::improve_detail
