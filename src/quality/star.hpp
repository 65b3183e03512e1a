// The star component (DESIGN §1 quality/): which items (tets, hexes, boundary triangles or pairs of
// them) each vertex belongs to, as one CSR table, and the small helpers around it. Untangle, hex
// untangle and the improvement stage all judge a vertex move by its star, built here once.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/mesh.hpp"
#include "core/vec3.hpp"

namespace ivmesh {

inline Vec3 vpos(const Mesh& m, uint32_t v) { return {m.x[v], m.y[v], m.z[v]}; }
inline void set_pos(Mesh& m, uint32_t v, Vec3 p) { m.x[v] = p.x, m.y[v] = p.y, m.z[v] = p.z; }
// Boundary triangle t's normal, twice its area long (corners in their stored turn).
inline Vec3 tri_normal(const Mesh& m, size_t t) {
  const uint32_t* c = &m.tris[3 * t];
  return cross(vpos(m, c[1]) - vpos(m, c[0]), vpos(m, c[2]) - vpos(m, c[0]));
}
inline Vec3 tri_centroid(const Mesh& m, size_t t) {
  const uint32_t* c = &m.tris[3 * t];
  return (1.0 / 3.0) * (vpos(m, c[0]) + vpos(m, c[1]) + vpos(m, c[2]));
}

template <class T>
void sort_unique(std::vector<T>& a) {
  std::sort(a.begin(), a.end());
  a.erase(std::unique(a.begin(), a.end()), a.end());
}

// Vertex → items, CSR: the items of v are list[start[v] .. start[v+1]), in increasing item order.
struct Stars {
  std::vector<uint32_t> start, list;
  const uint32_t* begin(uint32_t v) const { return list.data() + start[v]; }
  const uint32_t* end(uint32_t v) const { return list.data() + start[v + 1]; }
  size_t size(uint32_t v) const { return start[v + 1] - start[v]; }
};

// The stars of n items of `arity` vertices each; vert(i, k) is item i's k-th vertex (< nv).
template <class VertOf>
Stars build_stars(size_t nv, size_t n, int arity, VertOf vert) {
  Stars s;
  s.start.assign(nv + 1, 0);
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < arity; ++k) ++s.start[vert(i, k) + 1];
  for (size_t v = 0; v < nv; ++v) s.start[v + 1] += s.start[v];
  s.list.resize(s.start[nv]);
  std::vector<uint32_t> fill(s.start.begin(), s.start.end() - 1);
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < arity; ++k) s.list[fill[vert(i, k)]++] = uint32_t(i);
  return s;
}

// The stars of a flat connectivity array (tets, hexes, tris: `arity` entries per element).
inline Stars build_stars(size_t nv, const std::vector<uint32_t>& conn, int arity) {
  return build_stars(nv, conn.size() / size_t(arity), arity,
                     [&](size_t i, int k) { return conn[i * size_t(arity) + size_t(k)]; });
}

// The items in the stars of `verts`, sorted, each once.
std::vector<size_t> items_around(const Stars& stars, const std::vector<uint32_t>& verts);

// The vertices of `items` (arity each, vert(i, k)), sorted, each once.
template <class VertOf>
std::vector<uint32_t> vertices_of(const std::vector<size_t>& items, int arity, VertOf vert) {
  std::vector<uint32_t> verts;
  for (size_t i : items)
    for (int k = 0; k < arity; ++k) verts.push_back(vert(i, k));
  sort_unique(verts);
  return verts;
}

}  // namespace ivmesh
