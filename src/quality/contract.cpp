// Edge contraction (quality/contract.hpp).
#include "quality/contract.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <tuple>

#include "core/parallel.hpp"
#include "quality/flips.hpp"
#include "quality/improve.hpp"

namespace ivmesh::improve_detail {
namespace {

constexpr uint32_t kOmega = ~0u;  // the virtual vertex the boundary is coned to
constexpr double kNone = -2;

bool holds(const uint32_t* v, int n, uint32_t x) { return std::find(v, v + n, x) != v + n; }
const uint32_t* tet_of(const Context& c, uint32_t t) { return &c.m.tets[4 * size_t(t)]; }
const uint32_t* tri_of(const Context& c, uint32_t f) { return &c.m.tris[3 * size_t(f)]; }

using Edge = std::pair<uint32_t, uint32_t>;
Edge edge(uint32_t a, uint32_t b) { return a < b ? Edge{a, b} : Edge{b, a}; }

// A link as vertices, edges and triangles, each sorted (kOmega, the largest, last).
struct Link {
  std::vector<uint32_t> verts;
  std::vector<Edge> edges;
  std::vector<std::array<uint32_t, 3>> tris;
  void finish() { sort_unique(verts), sort_unique(edges), sort_unique(tris); }
};

// The link of vertex a: its tets' opposite triangles, and (x, y, ω) for its boundary faces.
Link vertex_link(const Context& c, uint32_t a) {
  Link l;
  for (const uint32_t* t = c.tets.begin(a); t != c.tets.end(a); ++t) {
    std::array<uint32_t, 3> o;
    int n = 0;
    for (int k = 0; k < 4; ++k)
      if (tet_of(c, *t)[k] != a) o[size_t(n++)] = tet_of(c, *t)[k];
    std::sort(o.begin(), o.end());
    l.verts.insert(l.verts.end(), o.begin(), o.end());
    l.edges.insert(l.edges.end(), {edge(o[0], o[1]), edge(o[0], o[2]), edge(o[1], o[2])});
    l.tris.push_back(o);
  }
  for (const uint32_t* f = c.tris.begin(a); f != c.tris.end(a); ++f) {
    std::array<uint32_t, 3> o{0, 0, kOmega};
    int n = 0;
    for (int k = 0; k < 3; ++k)
      if (tri_of(c, *f)[k] != a) o[size_t(n++)] = tri_of(c, *f)[k];
    std::sort(o.begin(), o.begin() + 2);
    l.verts.insert(l.verts.end(), {o[0], o[1], kOmega});
    l.edges.insert(l.edges.end(), {edge(o[0], o[1]), edge(o[0], kOmega), edge(o[1], kOmega)});
    l.tris.push_back(o);
  }
  l.finish();
  return l;
}

template <class T>
std::vector<T> common(const std::vector<T>& a, const std::vector<T>& b) {
  std::vector<T> out;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

}  // namespace

// The contraction keeps the complex a manifold of the same topology.
bool link_condition(const Context& c, uint32_t a, uint32_t b) {
  const Link la = vertex_link(c, a), lb = vertex_link(c, b);
  Link lab;  // the edge's link: (c, d) for its tets, (x, ω) for its boundary faces
  for (const uint32_t* t = c.tets.begin(a); t != c.tets.end(a); ++t) {
    if (!holds(tet_of(c, *t), 4, b)) continue;
    uint32_t o[2], n = 0;
    for (int k = 0; k < 4; ++k)
      if (tet_of(c, *t)[k] != a && tet_of(c, *t)[k] != b) o[n++] = tet_of(c, *t)[k];
    lab.verts.insert(lab.verts.end(), {o[0], o[1]});
    lab.edges.push_back(edge(o[0], o[1]));
  }
  for (const uint32_t* f = c.tris.begin(a); f != c.tris.end(a); ++f) {
    if (!holds(tri_of(c, *f), 3, b)) continue;
    const uint32_t* v = tri_of(c, *f);
    const uint32_t x = v[0] + v[1] + v[2] - a - b;
    lab.verts.insert(lab.verts.end(), {x, kOmega});
    lab.edges.push_back(edge(x, kOmega));
  }
  lab.finish();
  return common(la.verts, lb.verts) == lab.verts && common(la.edges, lb.edges) == lab.edges &&
         common(la.tris, lb.tris).empty();
}

namespace {

// Whether r may go onto k: r interior, or r on a surface with (k, r) a boundary edge and all of
// r's faces of one tag.
bool may_remove(const Context& c, uint32_t k, uint32_t r) {
  const Role role = c.roles.role[r];
  if (role == Role::interior) return true;
  if ((role != Role::surface1 && role != Role::surface2) || c.tris.size(r) == 0) return false;
  bool on_edge = false;
  for (const uint32_t* f = c.tris.begin(r); f != c.tris.end(r); ++f) {
    if (c.m.tri_tag[*f] != c.m.tri_tag[*c.tris.begin(r)]) return false;
    on_edge = on_edge || holds(tri_of(c, *f), 3, k);
  }
  return on_edge;
}

Vec3 corner(const Context& c, uint32_t v, uint32_t k, uint32_t r) { return vpos(c.m, v == r ? k : v); }

Vec3 tri_normal(const Context& c, const uint32_t* v, uint32_t k, uint32_t r) {
  const Vec3 a = corner(c, v[0], k, r);
  return cross(corner(c, v[1], k, r) - a, corner(c, v[2], k, r) - a);
}

// The faces that may border a face of r's fan after the contraction: those at r, k and the fan's
// other corners (original indices, each once).
std::vector<uint32_t> faces_near(const Context& c, uint32_t k, uint32_t r) {
  std::vector<uint32_t> near;
  for (const uint32_t* f = c.tris.begin(r); f != c.tris.end(r); ++f)
    for (int j = 0; j < 3; ++j) {
      const uint32_t x = tri_of(c, *f)[j];
      near.insert(near.end(), c.tris.begin(x), c.tris.end(x));
    }
  near.insert(near.end(), c.tris.begin(k), c.tris.end(k));
  sort_unique(near);
  return near;
}

// No boundary face of r turns over, and no face of its fan folds past kFoldCos against any face
// it shares an edge with afterwards (at k, or across its far edge).
bool faces_ok(const Context& c, uint32_t k, uint32_t r) {
  const std::vector<uint32_t> near = faces_near(c, k, r);
  std::vector<std::array<uint32_t, 3>> now(near.size());
  std::vector<Vec3> normal(near.size());
  std::vector<uint8_t> alive(near.size(), 1);
  for (size_t i = 0; i < near.size(); ++i) {
    const uint32_t* v = tri_of(c, near[i]);
    alive[i] = !(holds(v, 3, k) && holds(v, 3, r));  // the faces at the edge die
    for (int j = 0; j < 3; ++j) now[i][size_t(j)] = v[j] == r ? k : v[j];
    normal[i] = tri_normal(c, v, k, r);
    if (alive[i] && holds(v, 3, r) && !(dot(normal[i], tri_normal(c, v, r, r)) > 0)) return false;
  }
  for (size_t i = 0; i < near.size(); ++i) {
    if (!alive[i] || !holds(tri_of(c, near[i]), 3, r)) continue;  // pairs with a changed face
    for (size_t j = 0; j < near.size(); ++j) {
      if (j == i || !alive[j]) continue;
      int shared = 0;
      for (uint32_t x : now[i]) shared += holds(now[j].data(), 3, x);
      const double l = norm(normal[i]) * norm(normal[j]);
      if (shared >= 2 && !(shared == 2 && l > 0 && dot(normal[i], normal[j]) >= kFoldCos * l)) return false;
    }
  }
  return true;
}

// The worst quality of the two stars after r goes onto k, kNone when that is not allowed or no
// better than before. `link`: the link condition of the edge if known (it is symmetric), else −1;
// set when found.
double contraction_worst(const Context& c, uint32_t k, uint32_t r, int& link) {
  double before = 1e300, after = 1e300, ratio2 = c.ratio2_cap;
  for (const uint32_t* t = c.tets.begin(k); t != c.tets.end(k); ++t)
    if (!holds(tet_of(c, *t), 4, r)) after = std::min(after, c.cached_q(*t));
  before = after;
  for (const uint32_t* t = c.tets.begin(r); t != c.tets.end(r); ++t) before = std::min(before, c.cached_q(*t));
  if (!(after > before)) return kNone;  // the stars' worst survives: nothing to gain (the common case)
  for (const uint32_t* t = c.tets.begin(r); t != c.tets.end(r); ++t)
    ratio2 = std::max(ratio2, tet_edge_ratio2(c.frame, c.m, *t));
  for (const uint32_t* t = c.tets.begin(r); t != c.tets.end(r) && after > before; ++t) {
    const uint32_t* v = tet_of(c, *t);
    if (holds(v, 4, k)) continue;
    const Vec3 p[4] = {corner(c, v[0], k, r), corner(c, v[1], k, r), corner(c, v[2], k, r), corner(c, v[3], k, r)};
    ++Context::evals;
    const double q = tet_objective(c.frame, p[0], p[1], p[2], p[3]);
    if (!(q > 0) || tet_edge_ratio2(c.frame, p[0], p[1], p[2], p[3]) > ratio2) return kNone;
    after = std::min(after, q);
  }
  if (!(after > before + 1e-9) || !faces_ok(c, k, r)) return kNone;
  if (link < 0) link = link_condition(c, k, r);
  return link ? after : kNone;
}

// For a tet too long for its shortest edge: the worst squared edge ratio of the two stars after r
// goes onto k, kNone unless it falls below what it was, while the worst quality stays at least
// min(what it was, kTargetQuality) and nothing inverts, turns over or folds.
double contraction_ratio2(const Context& c, uint32_t k, uint32_t r) {
  if (!may_remove(c, k, r)) return kNone;
  double q_before = 1e300, q_after = 1e300, r2_before = 0, r2_after = 0;
  for (const uint32_t* t = c.tets.begin(k); t != c.tets.end(k); ++t) {
    const double q = c.cached_q(*t), r2 = tet_edge_ratio2(c.frame, c.m, *t);
    q_before = std::min(q_before, q), r2_before = std::max(r2_before, r2);
    if (!holds(tet_of(c, *t), 4, r)) q_after = std::min(q_after, q), r2_after = std::max(r2_after, r2);
  }
  for (const uint32_t* t = c.tets.begin(r); t != c.tets.end(r); ++t)
    q_before = std::min(q_before, c.cached_q(*t)), r2_before = std::max(r2_before, tet_edge_ratio2(c.frame, c.m, *t));
  const double floor = std::min(q_before, kTargetQuality);
  for (const uint32_t* t = c.tets.begin(r); t != c.tets.end(r); ++t) {
    const uint32_t* v = tet_of(c, *t);
    if (holds(v, 4, k)) continue;
    const Vec3 p[4] = {corner(c, v[0], k, r), corner(c, v[1], k, r), corner(c, v[2], k, r), corner(c, v[3], k, r)};
    ++Context::evals;
    q_after = std::min(q_after, tet_objective(c.frame, p[0], p[1], p[2], p[3]));
    r2_after = std::max(r2_after, tet_edge_ratio2(c.frame, p[0], p[1], p[2], p[3]));
    if (!(q_after > 0) || q_after < floor || !(r2_after < r2_before)) return kNone;
  }
  if (!faces_ok(c, k, r) || !link_condition(c, k, r)) return kNone;
  return r2_after;
}

// The physical lengths of the edges at each vertex, summed over its tets (3 per tet), each found
// once per round when first asked (the mesh does not change while a round searches; threads that
// meet at a vertex store the same sum).
class EdgeSums {
 public:
  explicit EdgeSums(const Context& c) : c_(c), sum_(c.m.num_vertices(), -1.0) {}
  double at(uint32_t v) const {
    std::atomic_ref<double> slot(sum_[v]);
    double s = slot.load(std::memory_order_relaxed);
    if (s >= 0) return s;
    s = 0;
    for (const uint32_t* t = c_.tets.begin(v); t != c_.tets.end(v); ++t)
      for (int k = 0; k < 4; ++k)
        if (tet_of(c_, *t)[k] != v) s += norm(c_.frame.apply(vpos(c_.m, tet_of(c_, *t)[k]) - vpos(c_.m, v)));
    slot.store(s, std::memory_order_relaxed);
    return s;
  }
  // The mean physical length of the edges at a and at b.
  double mean(uint32_t a, uint32_t b) const {
    const size_t n = 3 * (c_.tets.size(a) + c_.tets.size(b));
    return n ? (at(a) + at(b)) / double(n) : 0.0;
  }

 private:
  const Context& c_;
  mutable std::vector<double> sum_;  // −1: not yet
};

struct Contraction {
  uint32_t keep = 0, gone = 0;
  double worst = kNone;
};

// Tet t's best contraction among its short edges: under kShort of its longest edge (cheap, first)
// and of the mean edge at their ends.
Contraction best_contraction(const Context& c, size_t t, const EdgeSums& edges) {
  static constexpr int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  Contraction best;
  const uint32_t* v = tet_of(c, uint32_t(t));
  double len[6], longest = 0;
  for (int e = 0; e < 6; ++e)
    longest = std::max(longest, len[e] = norm(c.frame.apply(vpos(c.m, v[kEdges[e][0]]) - vpos(c.m, v[kEdges[e][1]]))));
  for (int e = 0; e < 6; ++e) {
    const uint32_t a = v[kEdges[e][0]], b = v[kEdges[e][1]];
    const bool a_onto_b = may_remove(c, b, a), b_onto_a = may_remove(c, a, b);
    if (len[e] >= kShort * longest || !(a_onto_b || b_onto_a) || len[e] >= kShort * edges.mean(a, b)) continue;
    int link = -1;
    for (const auto& [k, r, ok] : {std::tuple{a, b, b_onto_a}, std::tuple{b, a, a_onto_b}}) {
      const double w = ok ? contraction_worst(c, k, r, link) : kNone;
      if (w > best.worst) best = {k, r, w};
    }
  }
  return best;
}

// Tet t's best contraction of its shortest edge by the edge ratio (contraction_ratio2, the lower
// the better; its inverse is the score, larger better as for best_contraction).
Contraction best_ratio_contraction(const Context& c, size_t t, const EdgeSums&) {
  static constexpr int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  const uint32_t* v = tet_of(c, uint32_t(t));
  int shortest = 0;
  double len[6];
  for (int e = 0; e < 6; ++e) {
    len[e] = norm2(c.frame.apply(vpos(c.m, v[kEdges[e][0]]) - vpos(c.m, v[kEdges[e][1]])));
    if (len[e] < len[shortest]) shortest = e;
  }
  Contraction best;
  const uint32_t a = v[kEdges[shortest][0]], b = v[kEdges[shortest][1]];
  for (const auto& [k, r] : {std::pair{a, b}, std::pair{b, a}}) {
    const double r2 = contraction_ratio2(c, k, r);
    if (r2 != kNone && 1 / r2 > best.worst) best = {k, r, 1 / r2};
  }
  return best;
}

// Puts r onto k: their common tets and faces die (~0 first corner), the rest of r's take k.
void apply(Context& c, std::vector<double>& q, uint32_t k, uint32_t r) {
  for (const uint32_t* t = c.tets.begin(r); t != c.tets.end(r); ++t) {
    uint32_t* v = &c.m.tets[4 * size_t(*t)];
    if (holds(v, 4, k)) {
      v[0] = ~0u;
      continue;
    }
    std::replace(v, v + 4, r, k);
    q[*t] = c.tet_q(*t);
  }
  for (const uint32_t* f = c.tris.begin(r); f != c.tris.end(r); ++f) {
    uint32_t* v = &c.m.tris[3 * size_t(*f)];
    holds(v, 3, k) ? void(v[0] = ~0u) : void(std::replace(v, v + 3, r, k));
  }
}

void drop_dead_tris(Mesh& m) {
  size_t n = 0;
  const bool pairs = m.has_label_pairs();
  for (size_t f = 0; f < m.num_tris(); ++f) {
    if (m.tris[3 * f] == ~0u) continue;
    std::copy(m.tris.begin() + std::ptrdiff_t(3 * f), m.tris.begin() + std::ptrdiff_t(3 * f + 3),
              m.tris.begin() + std::ptrdiff_t(3 * n));
    if (pairs) m.tri_labels[2 * n] = m.tri_labels[2 * f], m.tri_labels[2 * n + 1] = m.tri_labels[2 * f + 1];
    m.tri_tag[n++] = m.tri_tag[f];
  }
  m.tris.resize(3 * n);
  m.tri_tag.resize(n);
  if (pairs) m.tri_labels.resize(2 * n);
}

}  // namespace

namespace {

template <class Best>
ContractCounts contract_with(Context& c, std::vector<double>& q, const std::vector<size_t>& bad, size_t budget, Best best) {
  ContractCounts n;
  c.cached = &q;
  const EdgeSums edges(c);
  const std::vector<Contraction> found =
      search_in_blocks(c, bad, budget, n.evaluations, [&](const Context& cc, size_t t) { return best(cc, t, edges); });
  c.cached = nullptr;
  std::vector<uint8_t> taken(c.m.num_vertices(), 0);
  auto star_verts = [&](uint32_t v, auto each) {
    for (const uint32_t* t = c.tets.begin(v); t != c.tets.end(v); ++t)
      for (int j = 0; j < 4; ++j) each(tet_of(c, *t)[j]);
  };
  for (const Contraction& f : found) {
    if (f.worst == kNone) continue;
    bool free = true;
    for (uint32_t v : {f.keep, f.gone}) star_verts(v, [&](uint32_t u) { free = free && u != ~0u && !taken[u]; });
    if (!free) continue;
    for (uint32_t v : {f.keep, f.gone}) star_verts(v, [&](uint32_t u) { taken[u] = 1; });
    apply(c, q, f.keep, f.gone);
    ++n.contracted;
  }
  if (n.contracted == 0) return n;
  drop_dead_tets(c.m, q);
  drop_dead_tris(c.m);
  c.tets = build_stars(c.m.num_vertices(), c.m.tets, 4);
  c.tris = build_stars(c.m.num_vertices(), c.m.tris, 3);
  return n;
}

}  // namespace

ContractCounts contract_round(Context& c, std::vector<double>& q, const std::vector<size_t>& bad, size_t budget) {
  return contract_with(c, q, bad, budget, best_contraction);
}

ContractCounts ratio_contract_round(Context& c, std::vector<double>& q, const std::vector<size_t>& tets, size_t budget) {
  return contract_with(c, q, tets, budget, best_ratio_contraction);
}

void drop_unused_vertices(Mesh& m) {
  std::vector<uint32_t> id(m.num_vertices(), ~0u);
  for (uint32_t v : m.tets) id[v] = 0;
  for (uint32_t v : m.tris) id[v] = 0;
  uint32_t n = 0;
  for (size_t v = 0; v < id.size(); ++v)
    if (id[v] == 0) {
      id[v] = n;
      m.x[n] = m.x[v], m.y[n] = m.y[v], m.z[n] = m.z[v];
      ++n;
    }
  m.x.resize(n), m.y.resize(n), m.z.resize(n);
  for (uint32_t& v : m.tets) v = id[v];
  for (uint32_t& v : m.tris) v = id[v];
}

}  // namespace ivmesh::improve_detail
