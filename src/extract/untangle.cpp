#include "extract/untangle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/parallel.hpp"
#include "extract/dual_context.hpp"

namespace ivmesh {
namespace {

Vec3 vpos(const Mesh& m, uint32_t v) { return {m.x[v], m.y[v], m.z[v]}; }

// Quality used to judge a tet here: Joe-Liu cubed, ≤ 0 for inverted or flat.
double tet_q(const Mesh& m, size_t t) {
  const uint32_t* q = &m.tets[4 * t];
  return joe_liu_cubed(vpos(m, q[0]), vpos(m, q[1]), vpos(m, q[2]), vpos(m, q[3]));
}

// A tet with Joe-Liu below 1e-6 counts as bad (the checker's zero-volume bound is far below); the
// comparison is on the cube.
constexpr double kMinQuality = 1e-18;

}  // namespace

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
        if (tet_q(m, t) <= kMinQuality) part[size_t(s)].push_back(t);
    });
    for (const auto& p : part) bad.insert(bad.end(), p.begin(), p.end());
  }
  st.inverted_before = bad.size();
  if (bad.empty()) return st;
  // Anchors: the centres of the cells of the movable vertices (all exact in binary: the cells'
  // corners are multiples of their power-of-two size).
  std::vector<double> cell_size(nv);
  std::vector<Vec3> anchor(nv);
  for (size_t v = 0; v < nv; ++v) {
    const double h = cell_size_f[v];
    cell_size[v] = h;
    if (h > 0)
      anchor[v] = {std::floor(m.x[v] / h) * h + 0.5 * h, std::floor(m.y[v] / h) * h + 0.5 * h,
                   std::floor(m.z[v] / h) * h + 0.5 * h};
  }
  std::vector<uint32_t> start(nv + 1, 0), list(4 * nt);
  for (uint32_t v : m.tets) ++start[v + 1];
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 4; ++k) list[fill[m.tets[4 * t + k]]++] = uint32_t(t);
  // A star is judged first by how many of its tets are bad, then by its worst tet: a vertex that
  // cannot fix every tet around it can still fix some (a neighbour's move may fix the rest).
  struct Score {
    size_t bad;
    double worst;
    bool operator>(const Score& o) const { return bad != o.bad ? bad < o.bad : worst > o.worst; }
  };
  auto star_quality = [&](uint32_t v) {
    Score s{0, 1e300};
    for (uint32_t i = start[v]; i < start[v + 1]; ++i) {
      const double q = tet_q(m, list[i]);
      s.bad += q <= kMinQuality;
      s.worst = std::min(s.worst, q);
    }
    return s;
  };
  std::vector<uint8_t> moved(nv, 0);
  for (int round = 0; round < 32 && !bad.empty(); ++round) {
    std::vector<uint32_t> verts;
    for (size_t t : bad)
      for (int k = 0; k < 4; ++k) {
        const uint32_t v = m.tets[4 * t + k];
        if (cell_size[v] > 0) verts.push_back(v);
      }
    std::sort(verts.begin(), verts.end());
    verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
    if (verts.empty()) break;
    for (uint32_t v : verts) {
      const Vec3 keep = vpos(m, v);
      Vec3 best = keep;
      Score best_q = star_quality(v);
      auto consider = [&](Vec3 p) {
        m.x[v] = p.x, m.y[v] = p.y, m.z[v] = p.z;
        const Score q = star_quality(v);
        if (q > best_q) best_q = q, best = p;
      };
      consider(anchor[v]);
      // A coarse search over the cell around the anchor, then a fine one around the best so far
      // (a sliver between minimisers on a shared feature line needs a small, exact move).
      const double h = cell_size[v];
      for (const double step : {0.2 * h, 0.04 * h}) {
        const Vec3 c = step > 0.1 * h ? anchor[v] : best;
        for (int a = -2; a <= 2; ++a)
          for (int b = -2; b <= 2; ++b)
            for (int d = -2; d <= 2; ++d) {
              const Vec3 p = c + Vec3(step * a, step * b, step * d);
              if ((a || b || d) && std::abs(p.x - anchor[v].x) <= 0.45 * h && std::abs(p.y - anchor[v].y) <= 0.45 * h &&
                  std::abs(p.z - anchor[v].z) <= 0.45 * h)
                consider(p);
            }
      }
      m.x[v] = best.x, m.y[v] = best.y, m.z[v] = best.z;
      if (!(best == keep)) moved[v] = 1;
    }
    std::vector<size_t> next;
    for (uint32_t v : verts)
      for (uint32_t i = start[v]; i < start[v + 1]; ++i) next.push_back(list[i]);
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    bad.clear();
    for (size_t t : next)
      if (tet_q(m, t) <= kMinQuality) bad.push_back(t);
  }
  // Joint repair of what one-vertex moves cannot fix (minimisers of several cells collapsed onto
  // their shared edge): pull a group of vertices toward their anchors together, p = a + λ(p − a),
  // with the largest λ that leaves no bad tet around the group. At λ = 0 every vertex sits at its
  // cell centre, where the dual tets are positive; a failing group grows by the vertices of the
  // tets it spoils.
  for (size_t t : bad) {
    if (tet_q(m, t) > kMinQuality) continue;
    std::vector<uint32_t> group;
    for (int k = 0; k < 4; ++k)
      if (cell_size[m.tets[4 * t + k]] > 0) group.push_back(m.tets[4 * t + k]);
    for (int grow = 0; grow < 4 && !group.empty(); ++grow) {
      std::vector<size_t> around;
      for (uint32_t v : group)
        for (uint32_t i = start[v]; i < start[v + 1]; ++i) around.push_back(list[i]);
      std::sort(around.begin(), around.end());
      around.erase(std::unique(around.begin(), around.end()), around.end());
      std::vector<Vec3> keep;
      for (uint32_t v : group) keep.push_back(vpos(m, v));
      auto set_lambda = [&](double lambda) {
        for (size_t g = 0; g < group.size(); ++g) {
          const Vec3 p = anchor[group[g]] + lambda * (keep[g] - anchor[group[g]]);
          m.x[group[g]] = p.x, m.y[group[g]] = p.y, m.z[group[g]] = p.z;
        }
      };
      bool fixed = false;
      for (const double lambda : {0.9, 0.75, 0.5, 0.25, 0.0}) {
        set_lambda(lambda);
        bool ok = true;
        for (size_t u : around) ok = ok && tet_q(m, u) > kMinQuality;
        if (std::getenv("DBGU")) { size_t nb = 0; double w = 1; for (size_t u : around) { double q = tet_q(m, u); if (q <= kMinQuality) ++nb; w = std::min(w, q);} std::fprintf(stderr, "t%zu group %zu lambda %g bad %zu worst %g\n", t, group.size(), lambda, nb, w); }
        if (ok) {
          fixed = true;
          for (uint32_t v : group) moved[v] = 1;
          break;
        }
      }
      if (fixed) break;
      set_lambda(0.0);  // find what the group spoils even at its anchors, add those vertices
      std::vector<uint32_t> more = group;
      for (size_t u : around)
        if (tet_q(m, u) <= kMinQuality)
          for (int k = 0; k < 4; ++k)
            if (cell_size[m.tets[4 * u + k]] > 0) more.push_back(m.tets[4 * u + k]);
      set_lambda(1.0);
      std::sort(more.begin(), more.end());
      more.erase(std::unique(more.begin(), more.end()), more.end());
      if (more.size() == group.size()) break;
      group = std::move(more);
    }
  }
  // Whatever is still bad anywhere (a move above may have spoiled a tet it was not looking at).
  bad.clear();
  for (size_t t = 0; t < nt; ++t)
    if (tet_q(m, t) <= 0) bad.push_back(t);
  st.inverted_after = bad.size();
  for (uint8_t b : moved) st.vertices_moved += b;
  return st;
}

}  // namespace ivmesh
