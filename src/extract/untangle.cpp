#include "extract/untangle.hpp"

#include <algorithm>
#include <cmath>

#include "core/parallel.hpp"
#include "extract/dual_context.hpp"
#include "quality/star.hpp"
#include "quality/star_search.hpp"

namespace ivmesh {
namespace {

// A tet with Joe-Liu below 1e-6 counts as bad (the checker's zero-volume bound is far below); the
// comparison is on the cube.
constexpr double kMinQuality = 1e-18;
// A repaired star whose worst Joe-Liu is at least 0.02 is good enough (the quality stage improves
// it): then the position nearest the vertex's minimiser wins.
constexpr double kAcceptable = 0.02 * 0.02 * 0.02;
// Two boundary triangles on one edge whose normals are within 0.6° of opposite are a fold (the
// checker's bound, 1e-8 on the cosine in physical coordinates, is far tighter; this one holds
// under the anisotropic spacing that maps index space to physical space).
constexpr double kFoldCos = 5e-5;

// The things that can be bad: the tets, then the pairs of boundary triangles on each boundary edge.
// Each has four vertices; a vertex's star is the items it belongs to.
struct Items {
  const Mesh& m;
  size_t nt = 0;
  std::vector<uint32_t> pair_tris;   // 2 per pair (triangle indices)
  std::vector<uint32_t> pair_verts;  // 4 per pair: the triangle, then the other's far vertex
  Stars stars;                       // each vertex's items (build_stars)

  // Finds the pairs: boundary edges shared by exactly two stored triangles (through each vertex's
  // triangles: small fresh memory, unlike a hash of all edges).
  // only_folded: keep just the pairs folded now (a cheap first look).
  Items(const Mesh& mesh, bool only_folded) : m(mesh), nt(mesh.num_tets()) {
    const size_t ntri = m.num_tris();
    const Stars tri_stars = ivmesh::build_stars(m.num_vertices(), m.tris, 3);
    auto has = [&](uint32_t t, uint32_t v) {
      const uint32_t* c = &m.tris[3 * t];
      return c[0] == v || c[1] == v || c[2] == v;
    };
    for (size_t t = 0; t < ntri; ++t)
      for (int e = 0; e < 3; ++e) {
        const uint32_t a = m.tris[3 * t + e], b = m.tris[3 * t + (e + 1) % 3];
        uint32_t other = ~0u, count = 0;
        for (const uint32_t* u = tri_stars.begin(a); u != tri_stars.end(a); ++u)
          if (*u != t && has(*u, b)) other = *u, ++count;
        if (count != 1 || other < t) continue;  // each pair once, from its lower triangle
        const uint32_t* tb = &m.tris[3 * other];
        uint32_t opp = tb[0];
        for (int k = 0; k < 3; ++k)
          if (tb[k] != a && tb[k] != b) opp = tb[k];
        pair_tris.insert(pair_tris.end(), {uint32_t(t), other});
        pair_verts.insert(pair_verts.end(), {m.tris[3 * t], m.tris[3 * t + 1], m.tris[3 * t + 2], opp});
        if (only_folded && !bad(nt + pair_verts.size() / 4 - 1)) {
          pair_tris.resize(pair_tris.size() - 2);
          pair_verts.resize(pair_verts.size() - 4);
        }
      }
  }
  // Each vertex's items (only needed when something is bad: big and fresh memory).
  void build_stars() {
    stars = ivmesh::build_stars(m.num_vertices(), size(), 4, [this](size_t i, int k) { return vert(i, k); });
  }
  size_t size() const { return nt + pair_verts.size() / 4; }
  bool is_tet(size_t i) const { return i < nt; }
  uint32_t vert(size_t i, int k) const { return i < nt ? m.tets[4 * i + size_t(k)] : pair_verts[4 * (i - nt) + size_t(k)]; }
  // Joe-Liu cubed of a tet (≤ 0 inverted or flat); for a pair, +1 or −1 (folded).
  double quality(size_t i) const {
    if (is_tet(i)) {
      const uint32_t* q = &m.tets[4 * i];
      return joe_liu_cubed(vpos(m, q[0]), vpos(m, q[1]), vpos(m, q[2]), vpos(m, q[3]));
    }
    const size_t p = i - nt;
    const Vec3 na = tri_normal(m, pair_tris[2 * p]), nb = tri_normal(m, pair_tris[2 * p + 1]);
    const double l = norm(na) * norm(nb);
    return l > 0 && dot(na, nb) < -(1.0 - kFoldCos) * l ? -1.0 : 1.0;
  }
  bool bad(size_t i) const { return quality(i) <= kMinQuality; }
};

}  // namespace

std::vector<Vec3> cell_anchors(const Mesh& m, const std::vector<float>& cell_size) {
  std::vector<Vec3> anchor(m.num_vertices());
  for (size_t v = 0; v < anchor.size(); ++v) {
    const double h = cell_size[v];
    if (h > 0)
      anchor[v] = {std::floor(m.x[v] / h) * h + 0.5 * h, std::floor(m.y[v] / h) * h + 0.5 * h,
                   std::floor(m.z[v] / h) * h + 0.5 * h};
  }
  return anchor;
}

UntangleStats untangle(Mesh& m, const std::vector<float>& cell_size_f) {
  UntangleStats st;
  const size_t nt = m.num_tets(), nv = m.num_vertices();
  // The bad tets, in order (slabs of tets in parallel, concatenated in slab order).
  std::vector<size_t> bad;
  {
    const int slabs = std::max(1, std::min(thread_count(), int(nt / 65536)));
    std::vector<std::vector<size_t>> part(static_cast<size_t>(slabs));
    parallel_slabs(nt, slabs, [&](int s, size_t b, size_t e) {
      for (size_t t = b; t < e; ++t)
        if (joe_liu_cubed(vpos(m, m.tets[4 * t]), vpos(m, m.tets[4 * t + 1]), vpos(m, m.tets[4 * t + 2]),
                          vpos(m, m.tets[4 * t + 3])) <= kMinQuality)
          part[size_t(s)].push_back(t);
    });
    for (const auto& p : part) bad.insert(bad.end(), p.begin(), p.end());
  }
  st.inverted_before = bad.size();
  st.folds_before = Items(m, true).size() - nt;
  if (bad.empty() && st.folds_before == 0) return st;
  Items items(m, false);
  for (size_t i = nt; i < items.size(); ++i)
    if (items.bad(i)) bad.push_back(i);
  items.build_stars();
  // Where each vertex may go: a box of half-width reach[v] around anchor[v]. A minimiser stays in
  // its cell (shrunk by 10%) around the cell centre; the lattice points stay put at first.
  std::vector<double> reach(nv);
  for (size_t v = 0; v < nv; ++v) reach[v] = 0.45 * double(cell_size_f[v]);
  std::vector<Vec3> anchor = cell_anchors(m, cell_size_f);
  // A star is judged first by how many of its items are bad (a vertex that cannot fix every tet
  // around it can still fix some; a neighbour's move may fix the rest), then whether its worst tet
  // is acceptable, then, among acceptable positions, by the distance from the vertex's own
  // minimiser (it lies on the surface: move it as little as needed), else by its worst tet.
  struct Score {
    size_t bad;
    bool acceptable;
    double worst, dist2, deficit;
    bool better_than(const Score& o) const {
      if (bad != o.bad) return bad < o.bad;
      if (acceptable != o.acceptable) return acceptable;
      if (acceptable) return dist2 < o.dist2;
      return by_deficit && bad > 0 ? deficit < o.deficit : worst > o.worst;
    }
    bool by_deficit;
  };
  bool by_deficit = false;
  std::vector<Vec3> home(nv);
  for (size_t v = 0; v < nv; ++v) home[v] = vpos(m, uint32_t(v));
  auto star_quality = [&](uint32_t v) {
    Score s{0, false, 1e300, norm2(vpos(m, v) - home[v]), 0.0, by_deficit};
    for (const uint32_t* i = items.stars.begin(v); i != items.stars.end(v); ++i) {
      const double q = items.quality(*i);
      s.bad += q <= kMinQuality;
      if (q <= kMinQuality) s.deficit += kMinQuality - q;
      s.worst = std::min(s.worst, q);
    }
    s.acceptable = s.worst >= kAcceptable;
    return s;
  };
  // The best position for v (its place restored afterwards): the segment toward the anchor (the
  // smallest move that helps), a coarse search over the cell around the anchor, then a fine one
  // around the best so far (a sliver between minimisers on a shared feature line needs a small,
  // exact move).
  auto search = [&](uint32_t v, Score& best_q) {
    BestPosition bp(m, v, star_quality);
    auto consider = [&](Vec3 p) { bp.consider(p); };
    for (int i = 1; i <= 10; ++i) consider(bp.start + (0.1 * i) * (anchor[v] - bp.start));
    const bool repaired = bp.score.bad == 0 && bp.score.acceptable;  // by the segment: no grids
    const double r = reach[v];
    for (const double step : {r * (4.0 / 9.0), r * (0.8 / 9.0)})
      if (!repaired) grid_candidates(step > r * 0.2 ? anchor[v] : bp.best, step, 2, anchor[v], r, consider, [] { return false; });
    bp.restore();
    best_q = bp.score;
    return bp.best;
  };
  std::vector<uint8_t> moved(nv, 0);
  auto vert = [&](size_t i, int k) { return items.vert(i, k); };
  // One repair: rounds of one-vertex moves, then the joint pull of what is left.
  auto repair = [&] {
    for (int round = 0; round < 32 && !bad.empty(); ++round) {
      std::vector<uint32_t> verts;
      // Each bad item in turn: of its movable vertices, move the one whose best position is best
      // (fixes its star with the smallest move from its minimiser), so the vertex that is really
      // out of place moves, not the first one found.
      for (size_t t : bad) {
        if (!items.bad(t)) continue;
        uint32_t pick = ~0u;
        Vec3 pick_at;
        Score pick_q{};
        // by_deficit: the vertex that gains most (fewer bad items, then less deficit), since stars
        // that cannot be repaired differ in what else is bad in them
        double pick_gain_bad = 0, pick_gain = 0;
        for (int k = 0; k < 4; ++k) {
          const uint32_t v = items.vert(t, k);
          if (reach[v] <= 0) continue;
          const Score before = star_quality(v);
          Score q;
          const Vec3 at = search(v, q);
          if (by_deficit) {
            const double gain_bad = double(before.bad) - double(q.bad), gain = before.deficit - q.deficit;
            if (gain_bad > pick_gain_bad || (gain_bad == pick_gain_bad && gain > pick_gain))
              pick = v, pick_at = at, pick_gain_bad = gain_bad, pick_gain = gain;
          } else if (pick == ~0u || q.better_than(pick_q)) {
            pick = v, pick_at = at, pick_q = q;
          }
        }
        if (pick == ~0u) continue;
        if (!(pick_at == vpos(m, pick))) moved[pick] = 1;
        set_pos(m, pick, pick_at);
        verts.push_back(pick);
      }
      if (verts.empty()) break;
      const std::vector<size_t> next = items_around(items.stars, verts);
      bad.clear();
      for (size_t t : next)
        if (items.bad(t)) bad.push_back(t);
    }
    // Joint repair of what one-vertex moves cannot fix (minimisers of several cells collapsed onto
    // their shared edge): pull a group of vertices toward their anchors together, p = a + λ(p − a),
    // with the largest λ that leaves no bad item around the group. Near λ = 0 the vertices sit at
    // their cell centres, where the dual tets are positive except at some 2:1 transitions; a failing
    // group grows by the vertices of the items it spoils.
    auto movable = [&](uint32_t v) { return reach[v] > 0; };
    auto is_bad = [&](size_t i) { return items.bad(i); };
    for (size_t t : bad) {
      if (!items.bad(t)) continue;
      std::vector<uint32_t> group;
      for (int k = 0; k < 4; ++k)
        if (movable(items.vert(t, k))) group.push_back(items.vert(t, k));
      for (uint32_t v : pull_toward_anchors(m, items.stars, anchor, group, 4, vert, movable, is_bad, 4)) moved[v] = 1;
    }
  };
  // A full look (an item with no movable vertex drops out of the rounds' list, and a move may
  // spoil an item it was not looking at).
  auto all_bad = [&] {
    std::vector<size_t> b;
    for (size_t i = 0; i < items.size(); ++i)
      if (items.bad(i)) b.push_back(i);
    return b;
  };
  repair();
  bad = all_bad();
  // What is still bad sits between fixed lattice points and minimisers pinned against their cell
  // faces (2:1 transitions, where the cell centres themselves make a flat tet). Interior lattice
  // points (not on the boundary, so the surface stays where it is) may then move too, within a
  // third of their shortest edge, and the repair runs again.
  std::vector<uint8_t> on_boundary(nv, 0);
  auto mobilise = [&](uint32_t v) {
    if (reach[v] > 0 || on_boundary[v]) return;
    double shortest = 1e300;
    for (const uint32_t* i = items.stars.begin(v); i != items.stars.end(v); ++i) {
      const size_t u = *i;
      if (!items.is_tet(u)) continue;
      for (int j = 0; j < 4; ++j)
        if (items.vert(u, j) != v) shortest = std::min(shortest, norm(vpos(m, items.vert(u, j)) - vpos(m, v)));
    }
    if (shortest < 1e300) reach[v] = shortest / 3, anchor[v] = vpos(m, v);
  };
  if (!bad.empty()) {
    for (uint32_t v : m.tris) on_boundary[v] = 1;
    for (size_t t : bad)
      for (int k = 0; k < 4; ++k) mobilise(items.vert(t, k));
    by_deficit = true;
    repair();
    bad = all_bad();
  }
  // Still bad: the neighbours make room. Sweeps over the vertices within two rings of what is bad
  // (lattice points included), each moved to its star's best position (fewest bad items, least
  // deficit, else the best worst tet), until nothing is bad or a sweep moves nothing.
  std::vector<uint8_t> widened(bad.empty() ? 0 : nv, 0);
  const bool sweeps = !bad.empty();
  for (int sweep = 0; sweep < 24 && !bad.empty(); ++sweep) {
    std::vector<uint32_t> region;
    for (size_t t : bad)
      for (int k = 0; k < 4; ++k) region.push_back(items.vert(t, k));
    for (int ring = 0; ring < 2; ++ring) region = vertices_of(items_around(items.stars, region), 4, vert);
    bool changed = false;
    for (uint32_t v : region) {
      mobilise(v);
      if (!widened[v] && reach[v] > 0) reach[v] *= 1.5, widened[v] = 1;
      if (reach[v] <= 0) continue;
      Score q;
      const Vec3 at = search(v, q);
      if (at == vpos(m, v)) continue;
      set_pos(m, v, at);
      moved[v] = 1, changed = true;
    }
    bad.clear();
    for (size_t i : items_around(items.stars, region))
      if (items.bad(i)) bad.push_back(i);
    if (!changed) break;
  }
  // What is left (the sweeps looked only around themselves); bad tets that are merely flat do not
  // count as inverted.
  if (sweeps) bad = all_bad();
  for (size_t i : bad)
    if (!items.is_tet(i) || items.quality(i) <= 0) ++(items.is_tet(i) ? st.inverted_after : st.folds_after);
  for (uint8_t b : moved) st.vertices_moved += b;
  return st;
}

}  // namespace ivmesh
