// Smoothing of a hex mesh's boundary quads before pillowing (hex_improve.hpp). A layer hex's
// corners at the boundary are no better than its quad's corners, and a copy's inward direction
// exists only where the quads around its vertex are convex and unfolded; the raw quads on the
// staircase of a curved surface have darts (corners near 180°) and folds that the hex smoothing
// cannot open afterwards (judged by whole hexes, its moves stall). Each boundary vertex that may
// move (quality/vertex_roles.hpp: on its surface, plane or feature curve) goes to the centroid of
// its quad neighbours, or halfway, where its quads' worst corner rises, its hexes' worst stays
// above kQuadSmoothHexFloor or what it was, whichever is lower (moves that trade the hexes for the
// quads leave the copies no room, and the layer fails), and its distance from the isosurface does
// not grow past kProjectFrom or what it was (the boundary stays as near). Sequential in vertex
// order: deterministic.
#include <algorithm>

#include "core/field.hpp"
#include "quality/improve_context.hpp"
#include "quality/objective.hpp"

namespace ivmesh::improve_detail {
namespace {

Vec3 quad_corner(const Mesh& m, const uint32_t* c, int k) {
  return cross(vpos(m, c[(k + 1) % 4]) - vpos(m, c[k]), vpos(m, c[(k + 3) % 4]) - vpos(m, c[k]));
}

// The worst corner of quad q: the sine of its angle, signed by the quad's mean normal (a reflex or
// folded corner is negative).
double quad_quality(const Mesh& m, uint32_t q) {
  const uint32_t* c = &m.quads[4 * size_t(q)];
  Vec3 n;
  for (int k = 0; k < 4; ++k) n = n + quad_corner(m, c, k);
  const double ln = norm(n);
  if (!(ln > 0)) return -1;
  double w = 1;
  for (int k = 0; k < 4; ++k) {
    const double l = norm(vpos(m, c[(k + 1) % 4]) - vpos(m, c[k])) * norm(vpos(m, c[(k + 3) % 4]) - vpos(m, c[k]));
    w = std::min(w, l > 0 ? dot(quad_corner(m, c, k), n) / (l * ln) : -1.0);
  }
  return w;
}

// v's first-order distance from its isosurface (the checker's iso distance), voxels.
double iso_distance(const Context& c, Vec3 p) {
  const double f = trilinear_value(c.vol, p), g = norm(interpolant_gradient_index(c.vol, p));
  const double d = std::min(std::abs(f - c.iso[0]), std::abs(f - c.iso[1]));
  return g > 0 ? d / g : 1e300;
}

double hex_corners_min(const Mesh& m, const Stars& hexes, uint32_t v) {
  double q = 1;
  for (const uint32_t* h = hexes.begin(v); h != hexes.end(v); ++h) {
    std::array<Vec3, 8> p;
    for (int i = 0; i < 8; ++i) p[size_t(i)] = vpos(m, m.hexes[8 * size_t(*h) + size_t(i)]);
    q = std::min(q, hex_corner_quality(p));
  }
  return q;
}

}  // namespace

size_t smooth_boundary_quads(Context& c, int sweeps) {
  const Stars quads = build_stars(c.m.num_vertices(), c.m.quads, 4);
  auto quads_min = [&](uint32_t v) {
    double q = 1;
    for (const uint32_t* f = quads.begin(v); f != quads.end(v); ++f) q = std::min(q, quad_quality(c.m, *f));
    return q;
  };
  size_t moved = 0;
  for (int s = 0; s < sweeps; ++s) {
    size_t now = 0;
    for (uint32_t v = 0; v < c.m.num_vertices(); ++v) {
      if (quads.size(v) == 0 || c.roles.role[v] == Role::fixed) continue;
      const double before = quads_min(v);
      if (before >= kQuadSmoothTarget) continue;
      const double hex_floor = std::min(hex_corners_min(c.m, c.hexes, v), kQuadSmoothHexFloor);
      std::vector<uint32_t> nb;
      for (const uint32_t* f = quads.begin(v); f != quads.end(v); ++f) {
        const uint32_t* q = &c.m.quads[4 * size_t(*f)];
        const int k = int(std::find(q, q + 4, v) - q);
        nb.push_back(q[(k + 1) % 4]), nb.push_back(q[(k + 3) % 4]);
      }
      sort_unique(nb);
      Vec3 centroid;
      for (uint32_t u : nb) centroid = centroid + (1.0 / double(nb.size())) * vpos(c.m, u);
      const Vec3 start = vpos(c.m, v);
      const double off = std::max(iso_distance(c, start), kProjectFrom);
      Vec3 best = start;
      double best_q = before;
      for (const Vec3 target : {centroid, 0.5 * (start + centroid)}) {
        Vec3 p = target;
        if (!c.constrain(v, p)) continue;
        set_pos(c.m, v, p);
        const double q = quads_min(v);
        if (q > best_q && hex_corners_min(c.m, c.hexes, v) > hex_floor && iso_distance(c, p) <= off) best = p, best_q = q;
      }
      set_pos(c.m, v, best);
      if (!(best == start)) ++now;
    }
    moved += now;
    if (now == 0) break;
  }
  return moved;
}

}  // namespace ivmesh::improve_detail
