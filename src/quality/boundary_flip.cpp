// Boundary edge removal (quality/flips.hpp): the open fan of tets around a boundary edge (a, b) is
// replaced by the best triangulation of its chain p0..pn closed by the new boundary edge (p0, pn),
// each triangle joined to a and to b; the boundary faces (a, b, p0) and (a, b, pn) become
// (a, p0, pn) and (b, p0, pn). On the surface this is the 2-2 flip that turns a sliver triangle's
// long edge; with one tet in the fan, that tet goes. Only where the surface hardly moves: one
// surface (tag, region) on both sides, no sharp edge (faces within kFlatFlipDeg, sliver faces
// excepted: their normal is noise), the new faces as flat and within 45° of the old ones.
#include <algorithm>
#include <cmath>

#include "quality/flips.hpp"

namespace ivmesh::improve_detail {
namespace {

constexpr double kFlatFlipDeg = 30;

bool holds(const uint32_t* v, int n, uint32_t x) { return std::find(v, v + n, x) != v + n; }

// The boundary face holding a, b and x (its index), or ~0.
uint32_t boundary_face(const Context& c, uint32_t a, uint32_t b, uint32_t x) {
  for (const uint32_t* f = c.tris.begin(a); f != c.tris.end(a); ++f)
    if (holds(&c.m.tris[3 * size_t(*f)], 3, b) && holds(&c.m.tris[3 * size_t(*f)], 3, x)) return *f;
  return ~0u;
}

bool boundary_edge(const Context& c, uint32_t p, uint32_t q) {
  for (const uint32_t* f = c.tris.begin(p); f != c.tris.end(p); ++f)
    if (holds(&c.m.tris[3 * size_t(*f)], 3, q)) return true;
  return false;
}

bool sliver(Vec3 n, Vec3 p, Vec3 q, Vec3 r) {
  const double l2 = std::max({norm2(q - p), norm2(r - q), norm2(p - r)});
  return !(norm(n) >= 0.15 * l2);  // vertex_roles.cpp's kThin
}

double cosine(Vec3 a, Vec3 b) {
  const double l = norm(a) * norm(b);
  return l > 0 ? dot(a, b) / l : -1.0;
}

// (x, y, z) or (x, z, y), whichever faces away from `inside` as `old` faces away from `old_inside`.
std::array<uint32_t, 3> oriented(const Mesh& m, uint32_t x, uint32_t y, uint32_t z, uint32_t inside,
                                 const uint32_t* old, uint32_t old_inside) {
  const Vec3 o = vpos(m, old[0]);
  const double s = dot(cross(vpos(m, old[1]) - o, vpos(m, old[2]) - o), vpos(m, old_inside) - o);
  const Vec3 px = vpos(m, x);
  const double t = dot(cross(vpos(m, y) - px, vpos(m, z) - px), vpos(m, inside) - px);
  return (s < 0) == (t < 0) ? std::array<uint32_t, 3>{x, y, z} : std::array<uint32_t, 3>{x, z, y};
}

}  // namespace

Flip remove_boundary_edge(const Context& c, uint32_t a, uint32_t b) {
  if (c.m.has_label_pairs() || c.tris.size(a) == 0 || c.tris.size(b) == 0) return {};
  Flip f;
  std::vector<std::pair<uint32_t, uint32_t>> arcs;
  for (const uint32_t* t = c.tets.begin(a); t != c.tets.end(a); ++t)
    if (holds(&c.m.tets[4 * size_t(*t)], 4, b)) {
      if (arcs.size() + 1 >= kMaxRing) return {};
      f.gone.push_back(*t);
      arcs.push_back(opposite_pair(c.m, *t, a, b));
    }
  if (arcs.empty()) return {};
  for (uint32_t t : f.gone)
    if (!c.m.tet_region.empty() && c.m.tet_region[t] != c.m.tet_region[f.gone[0]]) return {};
  // The chain p0 .. pn: p0 starts an arc and ends none.
  std::vector<uint32_t> chain;
  for (const auto& arc : arcs)
    if (std::none_of(arcs.begin(), arcs.end(), [&](const auto& e) { return e.second == arc.first; })) chain.push_back(arc.first);
  if (chain.size() != 1) return {};
  while (chain.size() <= arcs.size()) {
    const auto it = std::find_if(arcs.begin(), arcs.end(), [&](const auto& e) { return e.first == chain.back(); });
    if (it == arcs.end()) return {};
    chain.push_back(it->second);
  }
  const size_t n = chain.size();  // n − 1 tets
  const uint32_t p0 = chain[0], pn = chain[n - 1];
  const uint32_t f0 = boundary_face(c, a, b, p0), fn = boundary_face(c, a, b, pn);
  if (f0 == ~0u || fn == ~0u || f0 == fn || c.m.tri_tag[f0] != c.m.tri_tag[fn]) return {};
  if (n == 2 ? boundary_edge(c, p0, pn) : has_edge(c, p0, pn)) return {};  // the new boundary edge must be new
  if (n == 2 && (c.tets.size(a) < 2 || c.tets.size(b) < 2)) return {};
  // The surface: no sharp edge between the old faces, the new ones as flat and turned < 45°.
  const Vec3 A = vpos(c.m, a), B = vpos(c.m, b), P = vpos(c.m, p0), Q = vpos(c.m, pn);
  const Vec3 n0 = tri_normal(c.m, f0), nn = tri_normal(c.m, fn);
  const double cos_flat = std::cos(kFlatFlipDeg * M_PI / 180);
  if (!sliver(n0, A, B, P) && !sliver(nn, A, B, Q) && cosine(n0, nn) < cos_flat) return {};
  // The chain's polygon, closed by the chord (0, n − 1): the new boundary edge.
  const Triangulation tri = best_triangulation(c, chain, a, b, f.made);
  if (n > 2 && !(tri.worst > 0)) return {};
  // Each new face's inside corner: the apex of the chord's triangle, or (one tet going) the
  // corner across that face in the neighbouring tet.
  uint32_t in_a = n > 2 ? chain[tri.top] : ~0u, in_b = in_a;
  if (n == 2)
    for (uint32_t x : {a, b})
      for (const uint32_t* t = c.tets.begin(x); t != c.tets.end(x); ++t) {
        const uint32_t* v = &c.m.tets[4 * size_t(*t)];
        if (*t != f.gone[0] && holds(v, 4, p0) && holds(v, 4, pn)) (x == a ? in_a : in_b) = v[0] + v[1] + v[2] + v[3] - x - p0 - pn;
      }
  if (in_a == ~0u || in_b == ~0u) return {};
  const uint32_t* old0 = &c.m.tris[3 * size_t(f0)];
  const uint32_t* oldn = &c.m.tris[3 * size_t(fn)];
  const uint32_t inside0 = chain[1], insiden = chain[n - 2];
  f.faces = {{f0, oriented(c.m, a, p0, pn, in_a, old0, inside0)}, {fn, oriented(c.m, b, p0, pn, in_b, oldn, insiden)}};
  auto normal = [&](const std::array<uint32_t, 3>& t) {
    return cross(vpos(c.m, t[1]) - vpos(c.m, t[0]), vpos(c.m, t[2]) - vpos(c.m, t[0]));
  };
  const Vec3 ga = normal(f.faces[0].second), gb = normal(f.faces[1].second), old = n0 + nn;
  if (cosine(ga, gb) < cos_flat || cosine(ga, old) < std::cos(M_PI / 4) || cosine(gb, old) < std::cos(M_PI / 4))
    return {};
  if (!improves(c, f)) return {};
  return f;
}

}  // namespace ivmesh::improve_detail
