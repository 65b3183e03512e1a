#include "quality/pillow.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "quality/metrics.hpp"
#include "quality/objective.hpp"
#include "quality/star.hpp"

namespace ivmesh {
namespace {

const uint32_t* quad_at(const Mesh& m, uint32_t q) { return &m.quads[4 * size_t(q)]; }

// Whether the boundary quads form a 2-manifold: every edge in exactly two quads, and around every
// vertex its quads form one fan (connected through the edges at the vertex).
bool manifold(const Mesh& m, const Stars& qs) {
  std::vector<uint64_t> edges;
  for (size_t q = 0; q < m.num_quads(); ++q)
    for (int k = 0; k < 4; ++k) {
      const uint64_t a = m.quads[4 * q + size_t(k)], b = m.quads[4 * q + size_t(k + 1) % 4];
      edges.push_back(std::min(a, b) << 32 | std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size(); i += 2)
    if (i + 1 >= edges.size() || edges[i] != edges[i + 1] || (i + 2 < edges.size() && edges[i + 2] == edges[i])) return false;
  for (uint32_t v = 0; v < m.num_vertices(); ++v) {
    const size_t n = qs.size(v);
    if (n == 0) continue;
    std::vector<size_t> root(n);
    std::iota(root.begin(), root.end(), size_t(0));
    auto find = [&](size_t a) {
      while (root[a] != a) a = root[a];
      return a;
    };
    // The two neighbours of v in quad q.
    auto sides = [&](uint32_t q) {
      const uint32_t* c = quad_at(m, q);
      const int k = int(std::find(c, c + 4, v) - c);
      return std::array<uint32_t, 2>{c[(k + 1) % 4], c[(k + 3) % 4]};
    };
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 1; j < n; ++j) {
        const auto a = sides(qs.begin(v)[i]), b = sides(qs.begin(v)[j]);
        if (a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1]) root[find(j)] = find(i);
      }
    for (size_t i = 1; i < n; ++i)
      if (find(i) != find(0)) return false;
  }
  return true;
}

// The unit outward normals of v's quads at v (each quad's corner at v).
std::vector<Vec3> corner_normals(const Mesh& m, const Stars& qs, uint32_t v) {
  std::vector<Vec3> n;
  for (const uint32_t* q = qs.begin(v); q != qs.end(v); ++q) {
    const uint32_t* c = quad_at(m, *q);
    const int k = int(std::find(c, c + 4, v) - c);
    const Vec3 u = cross(vpos(m, c[(k + 1) % 4]) - vpos(m, v), vpos(m, c[(k + 3) % 4]) - vpos(m, v));
    const double l = norm(u);
    if (l > 0) n.push_back((1.0 / l) * u);
  }
  return n;
}

double worst_cos(const std::vector<Vec3>& normals, Vec3 d) {
  double w = 1;
  for (const Vec3& u : normals) w = std::min(w, dot(u, d));
  return w;
}

// The outward direction at v that is the most on the outer side of all of v's quad corners (the
// layer hexes' corners at v are valid only where d has a positive part along each): from the
// better of two starts, the mean corner normal and the mean of v's hexes' edge sums at v (which
// every hex corner has on its inner side), steps toward the worst corner normal while they help.
Vec3 outward_direction(const Mesh& m, const Stars& hs, const std::vector<Vec3>& normals, uint32_t v) {
  Vec3 mean, edges;
  for (const Vec3& u : normals) mean = mean + u;
  for (const uint32_t* h = hs.begin(v); h != hs.end(v); ++h) {
    const uint32_t* e = &m.hexes[8 * size_t(*h)];
    const int k = int(std::find(e, e + 8, v) - e);
    Vec3 sum;
    for (int j = 0; j < 3; ++j) sum = sum + (vpos(m, e[kHexCornerNeighbors[k][j]]) - vpos(m, v));
    if (norm(sum) > 0) edges = edges - (1.0 / norm(sum)) * sum;
  }
  Vec3 d;
  for (const Vec3 c : {mean, edges})
    if (norm(c) > 0 && (norm(d) == 0 || worst_cos(normals, (1.0 / norm(c)) * c) > worst_cos(normals, d))) d = (1.0 / norm(c)) * c;
  if (norm(d) == 0) return d;
  for (double eta = 1; eta > 1e-3;) {
    Vec3 w = normals[0];
    for (const Vec3& u : normals)
      if (dot(u, d) < dot(w, d)) w = u;
    const Vec3 c = d + eta * w;
    if (norm(c) > 0 && worst_cos(normals, (1.0 / norm(c)) * c) > worst_cos(normals, d)) d = (1.0 / norm(c)) * c;
    else eta *= 0.5;
  }
  return d;
}

// The step from v to its copy: inward, kPillowDepth of the mean length of its quads' edges at v.
Vec3 inward_step(const Mesh& m, const Stars& qs, const Stars& hs, uint32_t v) {
  double len = 0;
  for (const uint32_t* q = qs.begin(v); q != qs.end(v); ++q) {
    const uint32_t* c = quad_at(m, *q);
    const int k = int(std::find(c, c + 4, v) - c);
    len += norm(vpos(m, c[(k + 1) % 4]) - vpos(m, v)) + norm(vpos(m, c[(k + 3) % 4]) - vpos(m, v));
  }
  const std::vector<Vec3> normals = corner_normals(m, qs, v);
  if (normals.empty()) return {};
  return (-kPillowDepth * len / (2.0 * double(qs.size(v)))) * outward_direction(m, hs, normals, v);
}

// The scaled Jacobian in index space (the checker's validity; its sign is what matters here).
double hex_sj(const Mesh& m, size_t h) {
  std::array<Vec3, 8> p;
  for (int i = 0; i < 8; ++i) p[size_t(i)] = vpos(m, m.hexes[8 * h + size_t(i)]);
  return hex_corner_quality(p);
}

// The hex (among v's) whose vertices include all of quad q's: the one the quad bounds.
int32_t region_of_quad(const Mesh& m, const Stars& hs, uint32_t q) {
  const uint32_t* c = quad_at(m, q);
  for (const uint32_t* h = hs.begin(c[0]); h != hs.end(c[0]); ++h) {
    const uint32_t* e = &m.hexes[8 * size_t(*h)];
    if (std::find(e, e + 8, c[1]) != e + 8 && std::find(e, e + 8, c[2]) != e + 8 && std::find(e, e + 8, c[3]) != e + 8)
      return m.hex_region[*h];
  }
  return 1;
}

}  // namespace

PillowStats pillow_boundary(Mesh& m) {
  PillowStats st;
  const size_t nv = m.num_vertices(), nh = m.num_hexes(), nq = m.num_quads();
  if (nh == 0 || nq == 0) return st;
  const Stars qs = build_stars(nv, m.quads, 4);
  if (!manifold(m, qs)) return st;
  const Stars hs = build_stars(nv, m.hexes, 8);
  std::vector<uint32_t> copy(nv, UINT32_MAX), of;  // of: the vertex of each copy
  std::vector<Vec3> step;
  for (uint32_t v = 0; v < nv; ++v)
    if (qs.size(v)) copy[v] = uint32_t(nv + of.size()), of.push_back(v), step.push_back(inward_step(m, qs, hs, v));
  std::vector<int32_t> region(nq);
  for (uint32_t q = 0; q < nq; ++q) region[q] = region_of_quad(m, hs, q);
  // The hexes at a copy: the old ones that had a boundary vertex, and the layer.
  std::vector<size_t> at_copy;
  const std::vector<uint32_t> old_hexes = m.hexes;
  for (size_t h = 0; h < nh; ++h) {
    bool any = false;
    for (int k = 0; k < 8; ++k) {
      uint32_t& v = m.hexes[8 * h + size_t(k)];
      if (copy[v] != UINT32_MAX) v = copy[v], any = true;
    }
    if (any) at_copy.push_back(h);
  }
  for (uint32_t q = 0; q < nq; ++q) {
    const uint32_t* c = quad_at(m, q);
    m.hexes.insert(m.hexes.end(), {copy[c[0]], copy[c[1]], copy[c[2]], copy[c[3]], c[0], c[1], c[2], c[3]});
    m.hex_region.push_back(region[q]);
    at_copy.push_back(nh + q);
  }
  // Every copy starts a tiny step inside (the old hexes nearly as they were, the layer thin but
  // valid), then goes twice as deep, sweep by sweep, while none of its hexes falls to the floor.
  std::vector<double> depth(of.size(), std::ldexp(1.0, -kPillowHalvings));
  for (size_t i = 0; i < of.size(); ++i) {
    const Vec3 p = vpos(m, of[i]) + depth[i] * step[i];
    m.add_vertex(p.x, p.y, p.z);
  }
  double worst = 1;
  for (size_t h : at_copy) worst = std::min(worst, hex_sj(m, h));
  const Stars around = build_stars(m.num_vertices(), m.hexes, 8);
  auto star_min = [&](uint32_t v) {
    double q = 1;
    for (const uint32_t* h = around.begin(v); h != around.end(v); ++h) q = std::min(q, hex_sj(m, *h));
    return q;
  };
  for (int sweep = 0; sweep < kPillowHalvings && worst > 0; ++sweep)
    for (size_t i = 0; i < of.size(); ++i) {
      const uint32_t c = uint32_t(nv + i);
      if (depth[i] >= 1) continue;
      const double before = star_min(c);
      set_pos(m, c, vpos(m, of[i]) + 2 * depth[i] * step[i]);
      if (star_min(c) > std::min(before, kPillowFloor)) depth[i] *= 2;
      else set_pos(m, c, vpos(m, of[i]) + depth[i] * step[i]);
    }
  if (worst > 0) {
    worst = 1;
    for (size_t h : at_copy) worst = std::min(worst, hex_sj(m, h));
  }
  if (!(worst > 0)) {  // undo: the mesh as it was
    m.hexes = old_hexes;
    m.hex_region.resize(nh);
    m.x.resize(nv), m.y.resize(nv), m.z.resize(nv);
    return st;
  }
  st.done = true;
  st.layer_hexes = nq;
  st.copies = of.size();
  st.shallower = size_t(std::count_if(depth.begin(), depth.end(), [](double d) { return d < 1; }));
  st.min_quality = worst;
  return st;
}

}  // namespace ivmesh
