// Candidate search for one vertex or a group (DESIGN §1 quality/, the star component): the moves
// that untangle, hex untangle and improvement try, each judged by the caller's star score. All in
// fixed order with strict improvements only, so the result never depends on thread count.
#pragma once
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "quality/star.hpp"

namespace ivmesh {

// The best position seen so far for vertex v. consider(p) puts v at p and scores its star with
// eval(v); a score replaces the best only when better_than it. The caller puts v where it wants
// afterwards (restore() puts it back at its starting place).
template <class Eval>
struct BestPosition {
  using Score = std::invoke_result_t<Eval&, uint32_t>;
  Mesh& m;
  uint32_t v;
  Eval eval;
  Vec3 start, best;
  Score score;
  BestPosition(Mesh& mesh, uint32_t vertex, Eval e)
      : m(mesh), v(vertex), eval(e), start(vpos(mesh, vertex)), best(start), score(e(vertex)) {}
  void consider(Vec3 p) {
    set_pos(m, v, p);
    const Score s = eval(v);
    if (s.better_than(score)) score = s, best = p;
  }
  void restore() { set_pos(m, v, start); }
};

// Calls consider(c + step·(a, b, d)) for a, b, d in −n..n (a slowest), skipping the centre and the
// points outside the box of half-width r around box_c; stops as soon as stop() holds.
template <class Consider, class Stop>
void grid_candidates(Vec3 c, double step, int n, Vec3 box_c, double r, Consider consider, Stop stop) {
  for (int a = -n; a <= n; ++a)
    for (int b = -n; b <= n; ++b)
      for (int d = -n; d <= n; ++d) {
        if (stop()) return;
        const Vec3 p = c + Vec3(step * a, step * b, step * d);
        if ((a || b || d) && std::abs(p.x - box_c.x) <= r && std::abs(p.y - box_c.y) <= r &&
            std::abs(p.z - box_c.z) <= r)
          consider(p);
      }
}

// Joint repair of what one-vertex moves cannot fix: the group moves toward its anchors together,
// p = a + λ(p − a), with the largest λ of 0.9 … 0 that leaves no bad item around it. A group that
// fails even at λ = 0 goes back and grows by the movable vertices (movable(v)) of the items it
// spoils there, at most max_tries times in all. Returns the group that was repaired (empty if none).
// Items have `arity` vertices, vert(i, k); bad(i) judges item i where the vertices are now.
template <class VertOf, class Movable, class Bad>
std::vector<uint32_t> pull_toward_anchors(Mesh& m, const Stars& stars, const std::vector<Vec3>& anchor,
                                          std::vector<uint32_t> group, int arity, VertOf vert, Movable movable,
                                          Bad bad, int max_tries) {
  for (int tries = 0; tries < max_tries && !group.empty(); ++tries) {
    const std::vector<size_t> around = items_around(stars, group);
    std::vector<Vec3> keep;
    for (uint32_t v : group) keep.push_back(vpos(m, v));
    auto set_lambda = [&](double lambda) {
      for (size_t g = 0; g < group.size(); ++g)
        set_pos(m, group[g], anchor[group[g]] + lambda * (keep[g] - anchor[group[g]]));
    };
    for (const double lambda : {0.9, 0.75, 0.5, 0.25, 0.1, 0.0}) {
      set_lambda(lambda);
      bool ok = true;
      for (size_t u : around) ok = ok && !bad(u);
      if (ok) return group;
    }
    std::vector<uint32_t> more = group;  // at λ = 0: the movable corners of what is still bad
    for (size_t u : around)
      if (bad(u))
        for (int k = 0; k < arity; ++k)
          if (movable(vert(u, k))) more.push_back(vert(u, k));
    set_lambda(1.0);
    sort_unique(more);
    if (more.size() == group.size()) break;
    group = std::move(more);
  }
  return {};
}

}  // namespace ivmesh
