// Ascent on a star's worst elements (internal to the smoothing of tets, smooth.cpp, and of hexes,
// hex_smooth.cpp): the direction is the sum of the normalised gradients (forward differences) of
// the elements within kActive of the star's worst, kept in the vertex's allowed directions; a
// halving line search from a quarter of the star's mean edge takes the first strict improvement.
#pragma once
#include <cstdint>

#include "quality/improve_context.hpp"
#include "quality/star_search.hpp"

namespace ivmesh::improve_detail {

// Elements within this of the star's worst are active: the ascent serves them together.
inline constexpr double kActive = 0.02;
inline constexpr int kAscentSteps = 4;  // ascent iterations per vertex
inline constexpr int kLineSteps = 5;    // halvings of the step, from a quarter of the star's mean edge

// The ascent direction at v over the active elements of `star` (q(e) their quality where v is now;
// `known`, if given, holds those values in star order, each read counted as an evaluation).
template <class Quality>
Vec3 ascent_direction(const Context& c, const Stars& star, Quality q, uint32_t v, double worst, double h,
                      const std::vector<double>* known) {
  const Vec3 p = vpos(c.m, v);
  Vec3 dir;
  for (const uint32_t* t = star.begin(v); t != star.end(v); ++t) {
    const double here = known ? (++Context::evals, (*known)[size_t(t - star.begin(v))]) : q(*t);
    if (here > worst + kActive) continue;
    ++Context::evals;  // `here` again: the budgets count it as before it was kept
    Vec3 g;  // forward differences: h is tiny against the element
    for (int a = 0; a < 3; ++a) {
      Vec3 e;
      e[a] = h;
      set_pos(c.m, v, p + e);
      g[a] = (q(*t) - here) / h;
    }
    set_pos(c.m, v, p);
    const double l = norm(g);
    if (l > 0) dir = dir + (1.0 / l) * g;
  }
  return c.tangential(v, dir);
}

// Up to kAscentSteps ascent steps from bp.best (a BestPosition whose score has `worst`), each
// candidate through try_at; v ends at bp.best. `known`: the star's values at bp.best, if the
// caller keeps them (ascent_direction).
template <class Quality, class BestPos, class TryAt>
void ascend(const Context& c, const Stars& star, Quality q, uint32_t v, double scale, BestPos& bp, TryAt try_at,
            const std::vector<double>* known = nullptr) {
  for (int it = 0; it < kAscentSteps; ++it) {
    const Vec3 here = bp.best;
    const Vec3 d = ascent_direction(c, star, q, v, bp.score.worst, 1e-5 * scale, known);
    const double l = norm(d);
    if (!(l > 0)) break;
    const double before = bp.score.worst;
    double step = 0.25 * scale;
    for (int k = 0; k < kLineSteps && !(bp.score.worst > before); ++k, step *= 0.5) try_at(here + (step / l) * d);
    set_pos(c.m, v, bp.best);
    if (!(bp.score.worst > before)) break;
  }
}

}  // namespace ivmesh::improve_detail
