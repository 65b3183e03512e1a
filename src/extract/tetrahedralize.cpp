#include "extract/tetrahedralize.hpp"

#include <algorithm>

namespace ivmesh {
namespace {

struct Emitter {
  DualContext& ctx;
  Mesh& m;
  TetStats stats;
  const SurfaceRequest* surface = nullptr;  // non-null: surface mode

  void tet(uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
    m.tets.insert(m.tets.end(), {a, b, c, d});
    m.tet_region.push_back(1);
  }
  void tri(uint32_t a, uint32_t b, uint32_t c, int tag) {
    m.tris.insert(m.tris.end(), {a, b, c});
    m.tri_tag.push_back(tag);
  }
  Vec3 P(uint32_t v) const { return ctx.position(v); }

  // The distinct leaves around an edge in ring order, and the quadrant index where each starts.
  static int distinct(const std::array<Leaf, 4>& r, Leaf out[4]) {
    int k = 0;
    for (int i = 0; i < 4; ++i) {
      const Leaf& prev = r[size_t((i + 3) % 4)];
      if (r[size_t(i)] != prev) out[k++] = r[size_t(i)];
    }
    if (k == 0) out[k++] = r[0];
    return k;
  }

  // (a): polygon of minimisers coned to the in end v. `forward`: ring order is counter-clockwise
  // seen from the apex's far side (apex at the edge's low end).
  void sign_change_edge(const std::array<Leaf, 4>& ring, uint32_t v, bool forward, int tag) {
    Leaf d[4];
    const int k = distinct(ring, d);
    if (k < 3) return;  // cannot happen on a balanced leaf set; the checker would report the hole
    uint32_t mz[4];
    for (int i = 0; i < k; ++i) mz[i] = ctx.minimizer(d[forward ? i : k - 1 - i]);
    ++stats.sign_change_edges;
    if (surface) {
      if (!surface->keep_tag[tag]) return;
      if (k == 4 && surface->quads) {
        m.quads.insert(m.quads.end(), {mz[0], mz[1], mz[2], mz[3]});
        m.quad_tag.push_back(tag);
        return;
      }
    }
    if (k == 3) {
      if (!surface) tet(v, mz[0], mz[1], mz[2]);
      tri(mz[0], mz[1], mz[2], tag);
      return;
    }
    const Vec3 pv = P(v), p0 = P(mz[0]), p1 = P(mz[1]), p2 = P(mz[2]), p3 = P(mz[3]);
    const double q0 = std::min(joe_liu_signed(pv, p0, p1, p2), joe_liu_signed(pv, p0, p2, p3));
    const double q1 = std::min(joe_liu_signed(pv, p0, p1, p3), joe_liu_signed(pv, p1, p2, p3));
    if (q1 > q0) {
      if (!surface) tet(v, mz[0], mz[1], mz[3]), tet(v, mz[1], mz[2], mz[3]);
      tri(mz[0], mz[1], mz[3], tag);
      tri(mz[1], mz[2], mz[3], tag);
    } else {
      if (!surface) tet(v, mz[0], mz[1], mz[2]), tet(v, mz[0], mz[2], mz[3]);
      tri(mz[0], mz[1], mz[2], tag);
      tri(mz[0], mz[2], mz[3], tag);
    }
  }

  // The corners of the minimal face between ring quadrants i and i+1 (the face of the smaller leaf).
  bool shared_face_interior(const LPoint& p, int axis, const Leaf& li, const Leaf& lj, int i) {
    const int b = (axis + 1) % 3, c = (axis + 2) % 3;
    // Quadrant boundaries: 0→1 plane ⊥b (c<0), 1→2 ⊥c (b>0), 2→3 ⊥b (c>0), 3→0 ⊥c (b<0).
    const int normal = (i % 2 == 0) ? b : c;
    const Leaf& s = li.level <= lj.level ? li : lj;
    const int32_t size = s.size();
    const int32_t plane = p[normal];
    LPoint f0 = s.corner();
    f0[normal] = plane;
    const int u = (normal + 1) % 3, v = (normal + 2) % 3;
    const FieldSampler& S = ctx.sampler();
    for (int du = 0; du < 2; ++du)
      for (int dv = 0; dv < 2; ++dv) {
        LPoint q = f0;
        q[u] += du * size;
        q[v] += dv * size;
        if (S.state(q) != st_in) return false;
      }
    return true;
  }

  void interior_edge(const LPoint& p0, const LPoint& p1, int axis, const std::array<Leaf, 4>& ring) {
    uint32_t a = ~0u, b = ~0u;
    for (int i = 0; i < 4; ++i) {
      const Leaf& li = ring[size_t(i)];
      const Leaf& lj = ring[size_t((i + 1) % 4)];
      if (li == lj || !li.valid() || !lj.valid()) continue;
      if (ctx.kind(li) != LeafKind::boundary || ctx.kind(lj) != LeafKind::boundary) continue;
      if (shared_face_interior(p0, axis, li, lj, i)) continue;
      if (a == ~0u) a = ctx.lattice_vertex(p0), b = ctx.lattice_vertex(p1);
      tet(a, b, ctx.minimizer(li), ctx.minimizer(lj));
      ++stats.interior_edges;
    }
  }

  void edges_of(const Leaf& l) {
    const FieldSampler& S = ctx.sampler();
    const LeafSet& L = ctx.leaves();
    const int32_t s = l.size();
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      for (int ib = 0; ib < 2; ++ib)
        for (int ic = 0; ic < 2; ++ic) {
          LPoint p0 = l.corner();
          p0[b] += ib * s;
          p0[c] += ic * s;
          LPoint p1 = p0;
          p1[a] += s;
          const uint8_t s0 = S.state(p0), s1 = S.state(p1);
          const bool in0 = s0 == st_in, in1 = s1 == st_in;
          if (!in0 && !in1) continue;
          if (surface && in0 == in1) continue;
          const std::array<Leaf, 4> ring = L.ring(p0, a, s);
          // Minimal: no smaller leaf around it; owned by the first ring leaf of this size.
          int owner = -1;
          bool split = false;
          for (int q = 0; q < 4; ++q) {
            if (!ring[size_t(q)].valid()) continue;
            if (ring[size_t(q)].level < l.level) split = true;
            if (owner < 0 && ring[size_t(q)].level == l.level) owner = q;
          }
          if (split || owner < 0 || ring[size_t(owner)] != l) continue;
          if (in0 != in1) {
            const uint32_t v = in0 ? ctx.lattice_vertex(p0) : ctx.lattice_vertex(p1);
            sign_change_edge(ring, surface ? 0 : v, in0, in0 ? s1 : s0);
          } else {
            interior_edge(p0, p1, a, ring);
          }
        }
    }
  }

  void cone(uint32_t apex, const Tri3& t, bool flip) {
    const uint32_t a = ctx.lattice_vertex(t.p[0]), b = ctx.lattice_vertex(t.p[1]), c = ctx.lattice_vertex(t.p[2]);
    if (flip) tet(apex, a, c, b);
    else tet(apex, a, b, c);
  }

  // (c): faces of l that l owns (its high faces against an equal leaf, any face against a bigger
  // leaf or the grid's edge) with four in corners.
  void faces_of(const Leaf& l) {
    const LeafSet& L = ctx.leaves();
    const FieldSampler& S = ctx.sampler();
    const int32_t s = l.size();
    for (int n = 0; n < 3; ++n)
      for (int side = -1; side <= 1; side += 2) {
        const Leaf nb = L.face_neighbour(l, n, side);
        if (nb.valid() && nb.level < l.level) continue;
        if (nb.valid() && nb.level == l.level && side < 0) continue;
        LPoint f0 = l.corner();
        if (side > 0) f0[n] += s;
        const int u = (n + 1) % 3, v = (n + 2) % 3;
        bool all_in = true;
        for (int c = 0; c < 4 && all_in; ++c) {
          LPoint q = f0;
          q[u] += (c & 1) * s;
          q[v] += (c >> 1) * s;
          all_in = S.state(q) == st_in;
        }
        if (!all_in) continue;
        ++stats.interior_faces;
        Tri3 tris[8];
        const int nt = ctx.face_triangles(n, f0, s, tris);
        // Low leaf sees the +n oriented triangles as outward; the high leaf flips them.
        const Leaf lo = side > 0 ? l : nb, hi = side > 0 ? nb : l;
        const Leaf both[2] = {lo, hi};
        for (int k = 0; k < 2; ++k) {
          if (!both[k].valid() || ctx.kind(both[k]) != LeafKind::boundary) continue;
          const uint32_t m = ctx.minimizer(both[k]);
          for (int t = 0; t < nt; ++t) cone(m, tris[t], k == 1);
        }
      }
  }

  // (d): an interior leaf.
  void interior_leaf(const Leaf& l) {
    const int32_t s = l.size();
    auto corner = [&](int c) {
      return ctx.lattice_vertex({l.x + ((c & 1) ? s : 0), l.y + ((c & 2) ? s : 0), l.z + ((c & 4) ? s : 0)});
    };
    if (ctx.five_tet(l)) {
      ++stats.five_tet_leaves;
      const bool even = ((l.x / s + l.y / s + l.z / s) & 1) == 0;
      // Central tet on the corners of even global parity, one corner tet at each other corner.
      static const int ce[4] = {0, 3, 5, 6}, co[4] = {1, 2, 4, 7};
      const int* central = even ? ce : co;
      const int* others = even ? co : ce;
      auto emit = [&](int a, int b, int c, int d) {
        // Orientation from the ideal cube positions (combinatorial, not the vertex coordinates).
        auto cp = [](int k) { return Vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1); };
        if (orient6(cp(a), cp(b), cp(c), cp(d)) > 0) tet(corner(a), corner(b), corner(c), corner(d));
        else tet(corner(a), corner(c), corner(b), corner(d));
      };
      emit(central[0], central[1], central[2], central[3]);
      for (int i = 0; i < 4; ++i) {
        const int o = others[i];
        int nbr[3], k = 0;
        for (int bit = 0; bit < 3; ++bit) nbr[k++] = o ^ (1 << bit);
        emit(o, nbr[0], nbr[1], nbr[2]);
      }
      return;
    }
    ++stats.steiner_leaves;
    const int32_t h = s / 2;
    const uint32_t centre = ctx.lattice_vertex({l.x + h, l.y + h, l.z + h});
    const LeafSet& L = ctx.leaves();
    for (int n = 0; n < 3; ++n)
      for (int side = -1; side <= 1; side += 2) {
        LPoint f0 = l.corner();
        if (side > 0) f0[n] += s;
        const Leaf nb = L.face_neighbour(l, n, side);
        const bool split = nb.valid() && nb.level < l.level;
        const int u = (n + 1) % 3, v = (n + 2) % 3;
        const int parts = split ? 4 : 1;
        const int32_t ps = split ? h : s;
        for (int part = 0; part < parts; ++part) {
          LPoint g0 = f0;
          g0[u] += (part & 1) * ps;
          g0[v] += (part >> 1) * ps;
          Tri3 tris[8];
          const int nt = ctx.face_triangles(n, g0, ps, tris);
          for (int t = 0; t < nt; ++t) cone(centre, tris[t], side < 0);
        }
      }
  }
};

}  // namespace

TetStats tetrahedralize(DualContext& ctx) {
  Emitter e{ctx, ctx.mesh(), {}, nullptr};
  ctx.leaves().for_each_leaf([&](const Leaf& l) {
    const LeafKind k = ctx.kind(l);
    if (k == LeafKind::empty) return;
    e.edges_of(l);
    e.faces_of(l);
    if (k == LeafKind::interior) e.interior_leaf(l);
  });
  return e.stats;
}

void extract_surface(DualContext& ctx, const SurfaceRequest& request) {
  Emitter e{ctx, ctx.mesh(), {}, &request};
  ctx.leaves().for_each_leaf([&](const Leaf& l) {
    if (ctx.kind(l) == LeafKind::boundary) e.edges_of(l);
  });
}

}  // namespace ivmesh
