#include "extract/untangle.hpp"

#include <algorithm>
#include <cmath>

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

UntangleStats untangle(Mesh& m, const std::vector<Vec3>& anchor, const std::vector<double>& cell_size) {
  UntangleStats st;
  const size_t nt = m.num_tets(), nv = m.num_vertices();
  std::vector<size_t> bad;
  for (size_t t = 0; t < nt; ++t)
    if (tet_q(m, t) <= kMinQuality) bad.push_back(t);
  st.inverted_before = bad.size();
  if (bad.empty()) return st;
  std::vector<uint32_t> start(nv + 1, 0), list(4 * nt);
  for (uint32_t v : m.tets) ++start[v + 1];
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 4; ++k) list[fill[m.tets[4 * t + k]]++] = uint32_t(t);
  auto star_quality = [&](uint32_t v) {
    double w = 1e300;
    for (uint32_t i = start[v]; i < start[v + 1]; ++i) w = std::min(w, tet_q(m, list[i]));
    return w;
  };
  std::vector<uint8_t> moved(nv, 0);
  for (int round = 0; round < 8 && !bad.empty(); ++round) {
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
      double best_q = star_quality(v);
      auto consider = [&](Vec3 p) {
        m.x[v] = p.x, m.y[v] = p.y, m.z[v] = p.z;
        const double q = star_quality(v);
        if (q > best_q) best_q = q, best = p;
      };
      consider(anchor[v]);
      const double h = cell_size[v];
      for (int a = -2; a <= 2; ++a)
        for (int b = -2; b <= 2; ++b)
          for (int c = -2; c <= 2; ++c)
            if (a || b || c) consider(anchor[v] + Vec3(0.2 * a * h, 0.2 * b * h, 0.2 * c * h));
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
  // Whatever is still bad anywhere (a move above may have spoiled a tet it was not looking at).
  bad.clear();
  for (size_t t = 0; t < nt; ++t)
    if (tet_q(m, t) <= 0) bad.push_back(t);
  st.inverted_after = bad.size();
  for (uint8_t b : moved) st.vertices_moved += b;
  return st;
}

}  // namespace ivmesh
