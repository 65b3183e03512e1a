#include "extract/dual_context.hpp"

#include <algorithm>
#include <cmath>

#include "core/qef.hpp"

namespace ivmesh {

double joe_liu_signed(Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  const double v = orient6(a, b, c, d) / 6.0;
  if (v <= 0) return v;
  const double l2 = norm2(b - a) + norm2(c - a) + norm2(d - a) + norm2(c - b) + norm2(d - b) + norm2(d - c);
  return 12.0 * std::cbrt(9.0 * v * v) / l2;
}

DualContext::DualContext(const LeafSet& leaves, Mesh& mesh) : L_(leaves), mesh_(mesh) {}

LeafKind DualContext::kind(const Leaf& l) const {
  const int n = L_.in_corners(l);
  return n == 0 ? LeafKind::empty : (n == 8 ? LeafKind::interior : LeafKind::boundary);
}

uint32_t DualContext::add_vertex(Vec3 p, bool movable, Vec3 anchor, double cell_size) {
  const uint32_t id = mesh_.add_vertex(p.x, p.y, p.z);
  anchor_.push_back(anchor);
  movable_.push_back(movable ? 1 : 0);
  cell_size_.push_back(cell_size);
  return id;
}

uint32_t DualContext::lattice_vertex(const LPoint& p) {
  const uint64_t key = point_key(p);
  const uint32_t found = lattice_ids_.find(key);
  if (found != ~0u) return found;
  const Vec3 x = lattice_to_index(p);
  const uint32_t id = add_vertex(x, false, x);
  lattice_ids_.insert(key, id);
  return id;
}

uint32_t DualContext::minimizer(const Leaf& l) {
  const uint64_t key = leaf_key(l);
  const uint32_t found = leaf_ids_.find(key);
  if (found != ~0u) return found;
  const FieldSampler& S = sampler();
  const Vec3 corner = lattice_to_index(l.corner());
  const double size = double(l.size()) / kVoxel;
  const auto& sp = S.volume().spacing;
  const LeafBoundary B = L_.boundary(l);
  Qef q;
  for (int e = 0; e < B.nedges; ++e) {
    const uint8_t a = B.edge[size_t(e)][0], b = B.edge[size_t(e)][1];
    const bool ia = B.state[a] == st_in, ib = B.state[b] == st_in;
    if (ia == ib) continue;
    const Hermite h = ia ? S.crossing(B.point[a], B.point[b]) : S.crossing(B.point[b], B.point[a]);
    const Vec3 rel = h.pos - corner;
    q.add({rel.x * sp[0], rel.y * sp[1], rel.z * sp[2]}, h.normal);
  }
  Vec3 x = q.solve(0.1);
  x = {x.x / sp[0], x.y / sp[1], x.z / sp[2]};
  bool inside = true;
  for (int a = 0; a < 3; ++a) inside &= x[a] >= 0 && x[a] <= size;
  if (!inside) {  // outside its cell: the mass point (which lies in the cell)
    const Vec3 m = q.mass_point();
    x = {m.x / sp[0], m.y / sp[1], m.z / sp[2]};
  }
  // Keep it strictly inside the cell so no element degenerates onto a cell face.
  const double eps = 1e-4 * size;
  for (int a = 0; a < 3; ++a) x[a] = std::clamp(x[a], eps, size - eps);
  const Vec3 centre = corner + Vec3(0.5 * size, 0.5 * size, 0.5 * size);
  const uint32_t id = add_vertex(corner + x, true, centre, size);
  leaf_ids_.insert(key, id);
  return id;
}

bool DualContext::five_tet(const Leaf& l) {
  const uint64_t key = leaf_key(l);
  const uint32_t found = five_tet_memo_.find(key);
  if (found != ~0u) return found != 0;
  bool ok = true;
  for (int n = 0; n < 3 && ok; ++n)
    for (int side = -1; side <= 1 && ok; side += 2) {
      const Leaf nb = L_.face_neighbour(l, n, side);
      if (nb.valid() && nb.level < l.level) ok = false;
    }
  const int32_t s = l.size();
  for (int a = 0; a < 3 && ok; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int ib = 0; ib < 2 && ok; ++ib)
      for (int ic = 0; ic < 2 && ok; ++ic) {
        LPoint p = l.corner();
        p[b] += ib * s;
        p[c] += ic * s;
        if (L_.edge_split(p, a, s)) ok = false;
      }
  }
  five_tet_memo_.insert(key, ok ? 1u : 0u);
  return ok;
}

bool DualContext::apex(const Leaf& l, uint32_t& vertex) {
  switch (kind(l)) {
    case LeafKind::boundary: vertex = minimizer(l); return true;
    case LeafKind::interior:
      if (five_tet(l)) return false;
      {
        const int32_t h = l.size() / 2;
        vertex = lattice_vertex({l.x + h, l.y + h, l.z + h});
      }
      return true;
    case LeafKind::empty: return false;
  }
  return false;
}

int DualContext::face_triangles(int n, const LPoint& f0, int32_t s, Tri3 out[8]) {
  const int u = (n + 1) % 3, v = (n + 2) % 3;
  auto at = [&](int32_t du, int32_t dv) {
    LPoint p = f0;
    p[u] += du;
    p[v] += dv;
    return p;
  };
  // Boundary cycle, counter-clockwise about +n, with midpoints of split edges.
  const int32_t cu[4] = {0, s, s, 0}, cv[4] = {0, 0, s, s};
  LPoint cyc[8];
  int len = 0;
  bool any_mid = false;
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) % 4;
    cyc[len++] = at(cu[i], cv[i]);
    const int axis = cu[i] != cu[j] ? u : v;
    LPoint lo = at(std::min(cu[i], cu[j]), std::min(cv[i], cv[j]));
    if (L_.edge_split(lo, axis, s)) {
      cyc[len++] = at((cu[i] + cu[j]) / 2, (cv[i] + cv[j]) / 2);
      any_mid = true;
    }
  }
  if (any_mid) {
    const LPoint c = at(s / 2, s / 2);
    for (int i = 0; i < len; ++i) out[i] = Tri3{{c, cyc[i], cyc[(i + 1) % len]}};
    return len;
  }
  // Unsplit: choose the diagonal.
  int64_t q[3] = {2 * int64_t(f0.x) + s, 2 * int64_t(f0.y) + s, 2 * int64_t(f0.z) + s};
  q[n] = 2 * int64_t(f0[n]);
  int64_t qlo[3] = {q[0], q[1], q[2]}, qhi[3] = {q[0], q[1], q[2]};
  qlo[n] -= 1;
  qhi[n] += 1;
  const Leaf sides[2] = {L_.locate(qlo[0], qlo[1], qlo[2]), L_.locate(qhi[0], qhi[1], qhi[2])};
  bool parity = false;
  uint32_t apexes[2];
  bool has_apex[2] = {false, false};
  for (int k = 0; k < 2; ++k) {
    if (!sides[k].valid()) continue;
    if (kind(sides[k]) == LeafKind::interior && five_tet(sides[k])) parity = true;
    else has_apex[k] = apex(sides[k], apexes[k]);
  }
  // Diagonal 0: cyc[0]–cyc[2]; diagonal 1: cyc[1]–cyc[3].
  const Tri3 d0[2] = {{{cyc[0], cyc[1], cyc[2]}}, {{cyc[0], cyc[2], cyc[3]}}};
  const Tri3 d1[2] = {{{cyc[0], cyc[1], cyc[3]}}, {{cyc[1], cyc[2], cyc[3]}}};
  bool use1;
  if (parity || (!has_apex[0] && !has_apex[1])) {
    // The diagonal through the corners of even global parity at this face's scale.
    const int64_t par = (int64_t(cyc[0].x) / s + int64_t(cyc[0].y) / s + int64_t(cyc[0].z) / s) & 1;
    use1 = par != 0;
  } else {
    auto worst = [&](const Tri3* t) {
      double w = 1e300;
      for (int k = 0; k < 2; ++k) {
        if (!has_apex[k]) continue;
        const Vec3 a = position(apexes[k]);
        for (int i = 0; i < 2; ++i) {
          const Vec3 p0 = lattice_to_index(t[i].p[0]), p1 = lattice_to_index(t[i].p[1]), p2 = lattice_to_index(t[i].p[2]);
          // Low side cones see the face from below (+n outward): (a, p0, p1, p2); high side reversed.
          w = std::min(w, k == 0 ? joe_liu_signed(a, p0, p1, p2) : joe_liu_signed(a, p0, p2, p1));
        }
      }
      return w;
    };
    use1 = worst(d1) > worst(d0);
  }
  out[0] = use1 ? d1[0] : d0[0];
  out[1] = use1 ? d1[1] : d0[1];
  return 2;
}

}  // namespace ivmesh
