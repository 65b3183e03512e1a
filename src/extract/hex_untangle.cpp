#include "extract/hex_untangle.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>

#include "core/field.hpp"
#include "quality/metrics.hpp"
#include "quality/project.hpp"
#include "quality/star.hpp"
#include "quality/star_search.hpp"

namespace ivmesh {
namespace {

// A star (the hexes around one vertex) judged by how many of its hexes are bad, then by its worst
// hex up to the target, then by how far the vertex is from its surface (or raw place).
struct Score {
  size_t bad = 0;
  double worst = 1e300;
  double dist = 0;
  bool better_than(const Score& o) const {
    if (bad != o.bad) return bad < o.bad;
    const double a = std::min(worst, kHexTargetQuality), b = std::min(o.worst, kHexTargetQuality);
    if (a != b) return a > b;
    return dist < o.dist;
  }
};

}  // namespace

double hex_min_scaled_jacobian(const Mesh& m, size_t h) {
  Vec3 p[8];
  for (int i = 0; i < 8; ++i) p[i] = vpos(m, m.hexes[8 * h + size_t(i)]);
  double q = 1e300;
  for (int i = 0; i < 8; ++i) {
    const Vec3 e1 = p[kHexCornerNeighbors[i][0]] - p[i], e2 = p[kHexCornerNeighbors[i][1]] - p[i],
               e3 = p[kHexCornerNeighbors[i][2]] - p[i];
    const double l = std::sqrt(norm2(e1) * norm2(e2) * norm2(e3));
    q = std::min(q, l > 0 ? dot(cross(e1, e2), e3) / l : 0.0);
  }
  return q;
}

HexSurface hex_vertex_surfaces(const Mesh& m, const Volume& volume, double iso1, double iso2) {
  HexSurface s;
  s.volume = &volume;
  std::vector<uint8_t> tags(m.num_vertices(), 0);  // bit t for tag t
  for (size_t q = 0; q < m.num_quads(); ++q)
    for (int k = 0; k < 4; ++k) tags[m.quads[4 * q + size_t(k)]] |= uint8_t(1u << (m.quad_tag[q] & 7));
  s.iso.assign(m.num_vertices(), std::numeric_limits<double>::quiet_NaN());
  for (size_t v = 0; v < tags.size(); ++v) {
    if (tags[v] == 1u << 1) s.iso[v] = iso1;
    else if (tags[v] == 1u << 2) s.iso[v] = iso2;
  }
  return s;
}

HexUntangleStats untangle_hexes(Mesh& m, const std::vector<Vec3>& anchor, const std::vector<double>& cell_size,
                                const HexSurface* surface) {
  HexUntangleStats st;
  const size_t nh = m.num_hexes(), nv = m.num_vertices();
  auto q_of = [&](size_t h) { return hex_min_scaled_jacobian(m, h); };
  std::vector<size_t> bad;
  for (size_t h = 0; h < nh; ++h) {
    const double q = q_of(h);
    st.min_quality_before = std::min(st.min_quality_before, q);
    st.inverted_before += q <= 0;
    if (q <= kHexMinQuality) bad.push_back(h);
  }
  st.bad_before = bad.size();
  st.min_quality_after = st.min_quality_before;
  if (bad.empty()) return st;
  const Stars stars = build_stars(nv, m.hexes, 8);
  std::vector<Vec3> raw(nv);
  for (size_t v = 0; v < nv; ++v) raw[v] = vpos(m, uint32_t(v));
  auto has_surface = [&](uint32_t v) { return surface && surface->volume && v < surface->iso.size() && !std::isnan(surface->iso[v]); };
  // Distance of p to v's surface (checker's measure), plus a little of the distance to the raw
  // place so that among points on the surface the nearest wins; without a surface, the latter.
  auto distance = [&](uint32_t v, Vec3 p) {
    const double to_raw = norm(p - raw[v]);
    if (!has_surface(v)) return to_raw;
    const double f = trilinear_value(*surface->volume, p) - surface->iso[v];
    const double g = norm(interpolant_gradient_index(*surface->volume, p));
    return (g > 1e-30 ? std::abs(f) / g : to_raw) + 1e-2 * to_raw;
  };
  // Newton steps toward F = α along the gradient; false when it leaves the cell's inner part.
  auto inside_cell = [&](uint32_t v, Vec3 p) {
    const double h = 0.45 * cell_size[v];
    return std::abs(p.x - anchor[v].x) <= h && std::abs(p.y - anchor[v].y) <= h && std::abs(p.z - anchor[v].z) <= h;
  };
  auto project = [&](uint32_t v, Vec3& p) {
    return newton_to_iso(*surface->volume, surface->iso[v], p) && inside_cell(v, p);
  };
  auto star = [&](uint32_t v) {
    Score s;
    for (const uint32_t* i = stars.begin(v); i != stars.end(v); ++i) {
      const double q = q_of(*i);
      s.bad += q <= kHexMinQuality;
      s.worst = std::min(s.worst, q);
    }
    s.dist = distance(v, vpos(m, v));
    return s;
  };
  auto vert = [&](size_t h, int k) { return m.hexes[8 * h + size_t(k)]; };
  auto movable = [&](uint32_t v) { return cell_size[v] > 0; };
  auto is_bad = [&](size_t h) { return q_of(h) <= kHexMinQuality; };
  auto movable_of = [&](const std::vector<size_t>& hexes) {
    std::vector<uint32_t> verts;
    for (uint32_t v : vertices_of(hexes, 8, vert))
      if (movable(v)) verts.push_back(v);
    return verts;
  };
  auto bad_around = [&](const std::vector<uint32_t>& verts) {
    std::vector<size_t> out;
    for (size_t h : items_around(stars, verts))
      if (is_bad(h)) out.push_back(h);
    return out;
  };

  // 1. Single-vertex moves.
  for (int round = 0; round < 16 && !bad.empty(); ++round) {
    const std::vector<uint32_t> verts = movable_of(bad);
    if (verts.empty()) break;
    for (uint32_t v : verts) {
      BestPosition bp(m, v, star);
      const bool surf = has_surface(v);
      auto consider = [&](Vec3 p) {
        bp.consider(p);
        if (surf && project(v, p)) bp.consider(p);
      };
      // Good enough: no bad hex, the target reached, on the surface (or at the raw place).
      auto done = [&] { return bp.score.bad == 0 && bp.score.worst >= kHexTargetQuality && bp.score.dist <= 1e-3; };
      const Vec3 a = anchor[v];
      consider(raw[v]);
      for (int t = 7; t >= 0 && !done(); --t) consider(a + (double(t) / 8.0) * (raw[v] - a));
      // A coarse 3×3×3 search over the cell around its centre, then finer ones around the best.
      const double h = cell_size[v];
      for (const double step : {0.3 * h, 0.1 * h, 0.03 * h})
        grid_candidates(step > 0.2 * h ? a : bp.best, step, 1, a, 0.45 * h, consider, done);
      set_pos(m, v, bp.best);
    }
    bad = bad_around(verts);
  }

  // 2. Joint pulls toward the cell centres.
  for (size_t b : std::vector<size_t>(bad))
    if (is_bad(b) && !pull_toward_anchors(m, stars, anchor, movable_of({b}), 8, vert, movable, is_bad, INT_MAX).empty())
      ++st.group_pulls;

  // 3. Polish: moved vertices step back toward their raw place, or onto their surface, as far as
  // their hexes stay good.
  for (int sweep = 0; sweep < 2; ++sweep)
    for (uint32_t v = 0; v < nv; ++v) {
      const Vec3 cur = vpos(m, v);
      if (cur == raw[v]) continue;
      const Score now = star(v);
      if (now.bad) continue;
      const double floor_q = std::min(now.worst, kHexTargetQuality);
      Vec3 best = cur;
      double best_d = now.dist;
      auto consider = [&](Vec3 p) {
        set_pos(m, v, p);
        const Score s = star(v);
        if (s.bad == 0 && s.worst >= floor_q && s.dist < best_d) best = p, best_d = s.dist;
      };
      for (int t = 0; t < 4; ++t) consider(raw[v] + (double(t) / 4.0) * (cur - raw[v]));
      Vec3 p = cur;
      if (has_surface(v) && project(v, p)) consider(p);
      set_pos(m, v, best);
    }

  st.min_quality_after = 1;
  for (size_t h = 0; h < nh; ++h) {
    const double q = q_of(h);
    st.min_quality_after = std::min(st.min_quality_after, q);
    st.inverted_after += q <= 0;
    st.bad_after += q <= kHexMinQuality;
  }
  for (size_t v = 0; v < nv; ++v) st.vertices_moved += !(vpos(m, uint32_t(v)) == raw[v]);
  return st;
}

}  // namespace ivmesh
