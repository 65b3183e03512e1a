#include "quality/hex_improve.hpp"

#include <algorithm>
#include <array>
#include <chrono>

#include "quality/improve_context.hpp"
#include "quality/objective.hpp"

namespace ivmesh {

using namespace improve_detail;

namespace {

// The vertices of the hexes below the target, the one with the worst hex first (ties by index).
std::vector<uint32_t> bad_vertices_worst_first(const Context& c, const std::vector<double>& q) {
  std::vector<std::pair<double, uint32_t>> key;
  for (uint32_t v = 0; v < c.m.num_vertices(); ++v) {
    double w = 2;
    for (const uint32_t* h = c.hexes.begin(v); h != c.hexes.end(v); ++h) w = std::min(w, q[*h]);
    if (w < kHexImproveTarget) key.push_back({w, v});
  }
  std::sort(key.begin(), key.end());
  std::vector<uint32_t> order;
  for (const auto& k : key) order.push_back(k.second);
  return order;
}

// The lowest scaled Jacobian over all hex corners in physical space (the checker's minimum).
double worst_corner(const Mesh& m, const Frame& f) {
  double w = 1e300;
  for (size_t h = 0; h < m.num_hexes(); ++h) {
    std::array<Vec3, 8> p;
    for (int i = 0; i < 8; ++i) p[size_t(i)] = f.apply(vpos(m, m.hexes[8 * h + size_t(i)]));
    w = std::min(w, hex_corner_quality(p, f.sign));
  }
  return w;
}

void refresh(const Context& c, std::vector<double>& q, const std::vector<uint32_t>& verts) {
  for (size_t h : items_around(c.hexes, verts)) q[h] = c.hex_q(h);
}

}  // namespace

HexImproveStats improve_hexes(Mesh& m, const Volume& vol, const ImproveOptions& o) {
  HexImproveStats st;
  if (m.num_hexes() == 0) return st;
  Context c(m, vol, o.iso1, o.iso2, true);
  st.fixed_features = c.roles.features;
  std::vector<double> q(m.num_hexes());
  for (size_t h = 0; h < q.size(); ++h) q[h] = c.hex_q(h);
  st.worst_before = *std::min_element(q.begin(), q.end());
  st.bad_before = size_t(std::count_if(q.begin(), q.end(), [](double x) { return x < kHexImproveTarget; }));
  const std::vector<uint32_t> projected = project_boundary(c, kHexImproveTarget);
  st.projected = projected.size();
  refresh(c, q, projected);
  c.take_levels();
  const int passes = kHexPasses * (o.effort == ImproveEffort::high ? kHighEffort : 1);
  for (int pass = 0; pass < passes; ++pass) {
    const std::vector<uint32_t> order = bad_vertices_worst_first(c, q);
    if (order.empty()) break;
    ++st.passes;
    size_t moved = 0;
    for (uint32_t v : order)
      if (smooth_hex_vertex(c, v)) ++moved, refresh(c, q, {v});
    st.smoothed += moved;
    if (moved == 0) break;
  }
  const std::vector<uint32_t> again = project_boundary(c, kHexImproveTarget);
  st.projected += again.size();
  refresh(c, q, again);
  st.worst_after = *std::min_element(q.begin(), q.end());
  st.bad_after = size_t(std::count_if(q.begin(), q.end(), [](double x) { return x < kHexImproveTarget; }));
  st.inverted_after = size_t(std::count_if(q.begin(), q.end(), [](double x) { return !(x > 0); }));
  return st;
}

HexQualityStats pillow_and_improve_hexes(Mesh& m, const Volume& vol, const ImproveOptions& o, bool pillow) {
  using clock = std::chrono::steady_clock;
  const auto ms = [](clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); };
  HexQualityStats st;
  const auto t0 = clock::now();
  Mesh before;
  const Frame frame(vol);
  double raw_worst = 0;  // the mesh's lowest scaled Jacobian before the layer
  if (pillow) {
    before = m;
    raw_worst = worst_corner(m, frame);
    Context c(m, vol, o.iso1, o.iso2, true);
    c.take_levels();
    st.quads_smoothed = smooth_boundary_quads(c, kQuadSweeps);
    st.pillow = pillow_boundary(m);
    if (!st.pillow.done) m = before;  // the quad smoothing served the layer only
  }
  const auto t1 = clock::now();
  st.improve = improve_hexes(m, vol, o);
  // The layer stays only where no hex is at or below 0 by the smoothing's measure and the lowest
  // scaled Jacobian is above the mesh's before the layer.
  if (st.pillow.done && !(st.improve.worst_after > 0 && worst_corner(m, frame) > raw_worst)) {
    m = std::move(before);
    st.pillow_undone = true;
    st.undone_inverted = st.improve.inverted_after;
    st.undone_worst = st.improve.worst_after;
    st.improve = improve_hexes(m, vol, o);
  }
  st.pillow_ms = ms(t1 - t0);
  st.improve_ms = ms(clock::now() - t1);
  return st;
}

}  // namespace ivmesh
