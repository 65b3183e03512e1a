#include "extract/untangle.hpp"

#include <algorithm>

namespace ivmesh {
namespace {

// Tets thinner than this (6·volume, voxel units) count as degenerate.
constexpr double kMinOrient6 = 1e-10;

Vec3 vpos(const Mesh& m, uint32_t v) { return {m.x[v], m.y[v], m.z[v]}; }

bool bad_tet(const Mesh& m, size_t t) {
  const uint32_t* q = &m.tets[4 * t];
  return orient6(vpos(m, q[0]), vpos(m, q[1]), vpos(m, q[2]), vpos(m, q[3])) <= kMinOrient6;
}

}  // namespace

UntangleStats untangle(Mesh& m, const std::vector<Vec3>& anchor, const std::vector<uint8_t>& movable) {
  UntangleStats st;
  const size_t nt = m.num_tets(), nv = m.num_vertices();
  std::vector<size_t> bad;
  for (size_t t = 0; t < nt; ++t)
    if (bad_tet(m, t)) bad.push_back(t);
  st.inverted_before = bad.size();
  if (bad.empty()) return st;
  // Vertex → tets (CSR).
  std::vector<uint32_t> start(nv + 1, 0), list(4 * nt);
  for (uint32_t v : m.tets) ++start[v + 1];
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 4; ++k) list[fill[m.tets[4 * t + k]]++] = uint32_t(t);
  std::vector<uint8_t> moved_ever(nv, 0);
  for (int round = 0; round <= 16 && !bad.empty(); ++round) {
    std::vector<uint32_t> verts;
    for (size_t t : bad)
      for (int k = 0; k < 4; ++k) {
        const uint32_t v = m.tets[4 * t + k];
        if (movable[v]) verts.push_back(v);
      }
    std::sort(verts.begin(), verts.end());
    verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
    if (verts.empty()) break;
    const double f = round == 16 ? 0.0 : 0.5;
    for (uint32_t v : verts) {
      const Vec3 p = anchor[v] + f * (vpos(m, v) - anchor[v]);
      m.x[v] = p.x, m.y[v] = p.y, m.z[v] = p.z;
      moved_ever[v] = 1;
    }
    std::vector<size_t> next;
    for (uint32_t v : verts)
      for (uint32_t i = start[v]; i < start[v + 1]; ++i) next.push_back(list[i]);
    for (size_t t : bad) next.push_back(t);
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    bad.clear();
    for (size_t t : next)
      if (bad_tet(m, t)) bad.push_back(t);
  }
  st.inverted_after = bad.size();
  for (uint8_t b : moved_ever) st.vertices_moved += b;
  return st;
}

}  // namespace ivmesh
