// 2-3 flips and the flip rounds (quality/flips.hpp).
#include "quality/flips.hpp"

#include <algorithm>

#include "core/parallel.hpp"

namespace ivmesh::improve_detail {
namespace {

bool holds(const uint32_t* v, int n, uint32_t x) { return std::find(v, v + n, x) != v + n; }

}  // namespace

bool is_boundary_face(const Context& c, uint32_t a, uint32_t b, uint32_t x) {
  for (const uint32_t* f = c.tris.begin(a); f != c.tris.end(a); ++f)
    if (holds(&c.m.tris[3 * size_t(*f)], 3, b) && holds(&c.m.tris[3 * size_t(*f)], 3, x)) return true;
  return false;
}

bool has_face(const Context& c, uint32_t a, uint32_t b, uint32_t x) {
  for (const uint32_t* t = c.tets.begin(a); t != c.tets.end(a); ++t)
    if (holds(&c.m.tets[4 * size_t(*t)], 4, b) && holds(&c.m.tets[4 * size_t(*t)], 4, x)) return true;
  return is_boundary_face(c, a, b, x);
}

bool has_edge(const Context& c, uint32_t p, uint32_t q) {
  for (const uint32_t* t = c.tets.begin(p); t != c.tets.end(p); ++t)
    if (holds(&c.m.tets[4 * size_t(*t)], 4, q)) return true;
  return false;
}

bool improves(const Context& c, Flip& f) {
  double was = 1e300, ratio2 = c.ratio2_cap;
  for (uint32_t t : f.gone) was = std::min(was, c.cached_q(t)), ratio2 = std::max(ratio2, tet_edge_ratio2(c.frame, c.m, t));
  f.made_q.clear();
  f.worst = 1e300;
  for (const auto& t : f.made) {
    const Vec3 p[4] = {vpos(c.m, t[0]), vpos(c.m, t[1]), vpos(c.m, t[2]), vpos(c.m, t[3])};
    ++Context::evals;
    const double q = tet_objective(c.frame, p[0], p[1], p[2], p[3]);
    if (!(q > 0) || tet_edge_ratio2(c.frame, p[0], p[1], p[2], p[3]) > ratio2) return false;
    f.made_q.push_back(q);
    f.worst = std::min(f.worst, q);
  }
  return f.worst > was + 1e-9;
}

Flip flip23(const Context& c, size_t t, int k) {
  const uint32_t* v = &c.m.tets[4 * t];
  const uint32_t d = v[k];
  uint32_t f[3], n = 0;
  for (int i = 0; i < 4; ++i)
    if (i != k) f[n++] = v[i];
  if (k == 0 || k == 2) std::swap(f[0], f[1]);  // (f0, f1, f2, d) positive: an even permutation
  if (is_boundary_face(c, f[0], f[1], f[2])) return {};
  size_t other = t;
  for (const uint32_t* u = c.tets.begin(f[0]); u != c.tets.end(f[0]) && other == t; ++u)
    if (*u != t && holds(&c.m.tets[4 * size_t(*u)], 4, f[1]) && holds(&c.m.tets[4 * size_t(*u)], 4, f[2])) other = *u;
  if (other == t) return {};
  if (!c.m.tet_region.empty() && c.m.tet_region[t] != c.m.tet_region[other]) return {};
  const uint32_t* w = &c.m.tets[4 * other];
  const uint32_t e = w[0] + w[1] + w[2] + w[3] - f[0] - f[1] - f[2];
  if (has_edge(c, d, e)) return {};
  // The new edge (d, e); around it, seen from d, the face's corners turn as f0, f2, f1.
  Flip r{{uint32_t(t), uint32_t(other)}, {{d, e, f[0], f[2]}, {d, e, f[2], f[1]}, {d, e, f[1], f[0]}}, {}, -2, {}};
  if (!improves(c, r)) return {};
  return r;
}

namespace {

// Tet t's best change among its 6 edge removals and 4 2-3 flips.
Flip best_flip(const Context& c, size_t t) {
  static constexpr int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  Flip best;
  const uint32_t* v = &c.m.tets[4 * t];
  for (const auto& e : kEdges) {
    Flip f = remove_edge(c, v[e[0]], v[e[1]]);
    if (f.none()) f = remove_boundary_edge(c, v[e[0]], v[e[1]]);
    if (!f.none() && f.worst > best.worst) best = std::move(f);
  }
  for (int k = 0; k < 4; ++k) {
    Flip f = flip23(c, t, k);
    if (!f.none() && f.worst > best.worst) best = std::move(f);
  }
  return best;
}

// Puts flip f into the mesh: its new tets in the slots of the old ones, then appended; slots left
// over are marked dead (~0 in their first corner) for compact().
void apply(Mesh& m, std::vector<double>& q, const Flip& f) {
  const int32_t region = m.tet_region.empty() ? 0 : m.tet_region[f.gone[0]];
  for (size_t i = 0; i < std::max(f.gone.size(), f.made.size()); ++i) {
    if (i >= f.made.size()) {
      m.tets[4 * size_t(f.gone[i])] = ~0u;
      continue;
    }
    size_t slot = i < f.gone.size() ? f.gone[i] : m.num_tets();
    if (slot == m.num_tets()) {
      m.tets.resize(m.tets.size() + 4);
      q.push_back(0);
      if (!m.tet_region.empty()) m.tet_region.push_back(region);
    }
    std::copy(f.made[i].begin(), f.made[i].end(), m.tets.begin() + std::ptrdiff_t(4 * slot));
    q[slot] = f.made_q[i];
  }
  for (const auto& [face, corners] : f.faces) std::copy(corners.begin(), corners.end(), m.tris.begin() + std::ptrdiff_t(3 * size_t(face)));
}

}  // namespace

void drop_dead_tets(Mesh& m, std::vector<double>& q) {
  size_t n = 0;
  for (size_t t = 0; t < m.num_tets(); ++t) {
    if (m.tets[4 * t] == ~0u) continue;
    std::copy(m.tets.begin() + std::ptrdiff_t(4 * t), m.tets.begin() + std::ptrdiff_t(4 * t + 4),
              m.tets.begin() + std::ptrdiff_t(4 * n));
    q[n] = q[t];
    if (!m.tet_region.empty()) m.tet_region[n] = m.tet_region[t];
    ++n;
  }
  m.tets.resize(4 * n);
  q.resize(n);
  if (!m.tet_region.empty()) m.tet_region.resize(n);
}

FlipCounts flip_round(Context& c, std::vector<double>& q, const std::vector<size_t>& bad, size_t budget) {
  FlipCounts n;
  // A flip round may start a block with the budget exactly spent (budget + 1: "at most budget").
  c.cached = &q;
  const std::vector<Flip> found = search_in_blocks(c, bad, budget + 1, n.evaluations, best_flip);
  c.cached = nullptr;
  std::vector<uint8_t> taken(c.m.num_vertices(), 0);
  for (const Flip& f : found) {
    if (f.none()) continue;
    bool free = true;
    for (uint32_t t : f.gone)
      for (int k = 0; k < 4; ++k) {
        const uint32_t v = c.m.tets[4 * size_t(t) + size_t(k)];
        free = free && v != ~0u && !taken[v];  // ~0: a slot an earlier flip emptied
      }
    if (!free) continue;
    for (uint32_t t : f.gone)
      for (int k = 0; k < 4; ++k) taken[c.m.tets[4 * size_t(t) + size_t(k)]] = 1;
    ++(!f.faces.empty() ? n.boundary : f.made.size() == 3 && f.gone.size() == 2 ? n.flips23 : n.removals);
    apply(c.m, q, f);
  }
  if (n.flips23 + n.removals + n.boundary == 0) return n;
  drop_dead_tets(c.m, q);
  c.tets = build_stars(c.m.num_vertices(), c.m.tets, 4);
  if (n.boundary) c.tris = build_stars(c.m.num_vertices(), c.m.tris, 3);
  return n;
}

}  // namespace ivmesh::improve_detail
