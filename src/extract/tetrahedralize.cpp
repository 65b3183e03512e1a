#include "extract/tetrahedralize.hpp"

#include <algorithm>
#include <cstdlib>
#include <iterator>
#include <memory>
#include <mutex>

#include "core/error.hpp"
#include "core/memory.hpp"
#include "core/parallel.hpp"

namespace ivmesh {
namespace {

// Five tets of a cube (corner c = dx | dy<<1 | dz<<2) by the parity of its lowest corner,
// positively oriented on the ideal cube (checked by the tests).
constexpr int kEvenTets[5][4] = {{0, 3, 6, 5}, {1, 0, 5, 3}, {2, 0, 3, 6}, {4, 0, 6, 5}, {7, 3, 5, 6}};
constexpr int kOddTets[5][4] = {{1, 2, 4, 7}, {0, 1, 2, 4}, {3, 1, 7, 2}, {5, 1, 4, 7}, {6, 2, 7, 4}};

struct Emitter {
  DualContext& ctx;
  Mesh& m;
  TetStats stats;
  const SurfaceRequest* surface = nullptr;  // non-null: surface mode

  // Elements go to the slab's mesh; regions are set when the slab is committed.
  void tet(uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
    const uint32_t q[4] = {a, b, c, d};
    m.tets.insert(m.tets.end(), q, q + 4);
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

  // (a): polygon of minimisers coned to the edge's in end `in`. `forward`: ring order is
  // counter-clockwise seen from the apex's far side (apex at the edge's low end). The minimisers
  // are numbered before the in end (first-use order, which fixes the vertex numbering).
  void sign_change_edge(const std::array<Leaf, 4>& ring, const LPoint& in, bool forward, int tag) {
    Leaf d[4];
    const int k = distinct(ring, d);
    if (k < 3) return;  // cannot happen on a balanced leaf set; the checker would report the hole
    uint32_t mz[4];
    for (int i = 0; i < k; ++i) mz[i] = ctx.minimizer(d[forward ? i : k - 1 - i]);
    polygon(mz, k, surface ? 0 : ctx.lattice_vertex(in), tag);
  }

  // The polygon of minimisers (counter-clockwise seen from outside) coned to the in end v; a quad
  // is split along the diagonal with the better worst Joe-Liu.
  void polygon(const uint32_t* mz, int k, uint32_t v, int tag) {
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
    const Vec3 p0 = P(mz[0]), p1 = P(mz[1]), p2 = P(mz[2]), p3 = P(mz[3]);
    bool use1;
    if (surface) {  // no apex: compare the two triangulations' worst triangle by its normal agreement
      const Vec3 n0 = cross(p1 - p0, p2 - p0), n1 = cross(p2 - p0, p3 - p0);
      const Vec3 n2 = cross(p1 - p0, p3 - p0), n3 = cross(p2 - p1, p3 - p1);
      auto cosang = [](Vec3 a, Vec3 b) {
        const double l = norm(a) * norm(b);
        return l > 0 ? dot(a, b) / l : -1.0;
      };
      use1 = cosang(n2, n3) > cosang(n0, n1);
    } else {
      const Vec3 pv = P(v);
      // Diagonal 1 wins when both its tets beat diagonal 0's worst (the second is not needed when
      // the first does not).
      const double q0 = std::min(joe_liu_cubed(pv, p0, p1, p2), joe_liu_cubed(pv, p0, p2, p3));
      use1 = joe_liu_cubed(pv, p0, p1, p3) > q0 && joe_liu_cubed(pv, p1, p2, p3) > q0;
    }
    if (use1) {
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
    for (int du = 0; du < 2; ++du)
      for (int dv = 0; dv < 2; ++dv) {
        LPoint q = f0;
        q[u] += du * size;
        q[v] += dv * size;
        if (ctx.states().state(q) != st_in) return false;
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
      // lj's minimiser is numbered before li's (a numbering convention, kept from the first
      // version so meshes keep their vertex numbers).
      const uint32_t mj = ctx.minimizer(lj);
      const uint32_t mi = ctx.minimizer(li);
      tet(a, b, mi, mj);
      ++stats.interior_edges;
    }
  }

  // LeafSet::ring of a plain cell's edge at its (+b, +c) corner: the voxel cells l, l + b,
  // l + b + c, l + c (invalid beyond the grid).
  std::array<Leaf, 4> plain_ring(const Leaf& l, int b, int c) const {
    std::array<Leaf, 4> r;
    static constexpr int db[4] = {0, 1, 1, 0}, dc[4] = {0, 0, 1, 1};
    for (int q = 0; q < 4; ++q) {
      LPoint p = l.corner();
      p[b] += db[q] * kVoxel;
      p[c] += dc[q] * kVoxel;
      const bool inside = (p[b] >> kDepth) < ctx.cells(b) && (p[c] >> kDepth) < ctx.cells(c);
      r[size_t(q)] = inside ? Leaf{p.x, p.y, p.z, kDepth} : Leaf{};
    }
    return r;
  }

  void edges_of(const Leaf& l) {
    const LeafSet& L = ctx.leaves();
    const int32_t s = l.size();
    const bool plain = ctx.plain(l);
    const unsigned m = plain ? ctx.mask(ctx.cell_index(l.x >> kDepth, l.y >> kDepth, l.z >> kDepth)) : 0;
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      for (int ib = 0; ib < 2; ++ib)
        for (int ic = 0; ic < 2; ++ic) {
          // A plain cell's rings are four voxel cells, the first of which owns the edge: this cell
          // owns the edges at its (+b, +c) corner and no other.
          if (plain && (ib & ic) == 0) continue;
          LPoint p0 = l.corner();
          p0[b] += ib * s;
          p0[c] += ic * s;
          LPoint p1 = p0;
          p1[a] += s;
          bool in0, in1;
          if (plain) {  // the mask holds its corners' states; p0 is its corner (+b, +c)
            const int c0 = (1 << b) | (1 << c);
            in0 = ((m >> c0) & 1) != 0, in1 = ((m >> (c0 | (1 << a))) & 1) != 0;
          } else {
            in0 = ctx.states().state(p0) == st_in, in1 = ctx.states().state(p1) == st_in;
          }
          if (!in0 && !in1) continue;
          if (surface && in0 == in1) continue;
          const std::array<Leaf, 4> ring = plain ? plain_ring(l, b, c) : L.ring(p0, a, s);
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
            sign_change_edge(ring, in0 ? p0 : p1, in0, ctx.states().state(in0 ? p1 : p0));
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

  // Whether the face (normal n, lowest corner f0, size s) has four in corners; for a plain cell's
  // high face, from its in-corner mask m (the corners with bit n set).
  bool face_in(const LPoint& f0, int n, int32_t s) const {
    const int u = (n + 1) % 3, v = (n + 2) % 3;
    for (int c = 0; c < 4; ++c) {
      LPoint q = f0;
      q[u] += (c & 1) * s;
      q[v] += (c >> 1) * s;
      if (ctx.states().state(q) != st_in) return false;
    }
    return true;
  }
  static bool high_face_in(unsigned m, int n) {
    const unsigned f = 1u << n, u = 1u << (n + 1) % 3, v = 1u << (n + 2) % 3;
    return (m >> f & m >> (f | u) & m >> (f | v) & m >> (f | u | v) & 1u) != 0;
  }

  // (c): faces of l that l owns (its high faces against an equal leaf, any face against a bigger
  // leaf or the grid's edge) with four in corners, coned from each boundary leaf beside them.
  void faces_of(const Leaf& l) {
    const LeafSet& L = ctx.leaves();
    const int32_t s = l.size();
    const bool plain = ctx.plain(l);
    const unsigned m = plain ? ctx.mask(ctx.cell_index(l.x >> kDepth, l.y >> kDepth, l.z >> kDepth)) : 0;
    for (int n = 0; n < 3; ++n)
      for (int side = -1; side <= 1; side += 2) {
        // Below a plain cell: an equal cell, which owns the face, or the pad, whose samples are out.
        if (plain && side < 0) continue;
        LPoint f0 = l.corner();
        if (side > 0) f0[n] += s;
        if (!(plain ? high_face_in(m, n) : face_in(f0, n, s))) continue;
        const Leaf nb = L.face_neighbour(l, n, side);
        if (nb.valid() && nb.level < l.level) continue;
        if (nb.valid() && nb.level == l.level && side < 0) continue;
        ++stats.interior_faces;
        // Low leaf sees the +n oriented triangles as outward; the high leaf flips them.
        const Leaf both[2] = {side > 0 ? l : nb, side > 0 ? nb : l};
        bool cone_from[2];
        for (int k = 0; k < 2; ++k) cone_from[k] = both[k].valid() && ctx.kind(both[k]) == LeafKind::boundary;
        // Between two interior leaves it makes nothing (each interior leaf makes its own tets).
        if (!cone_from[0] && !cone_from[1]) continue;
        Tri3 tris[8];
        const int nt = ctx.face_triangles(n, f0, s, tris);
        for (int k = 0; k < 2; ++k) {
          if (!cone_from[k]) continue;
          const uint32_t apex = ctx.minimizer(both[k]);
          for (int t = 0; t < nt; ++t) cone(apex, tris[t], k == 1);
        }
      }
  }

  // Five tets with alternating parity: the central tet on the corners of even global parity, one
  // corner tet at each other corner (so every face's diagonal joins its even corners).
  void five_tets(const Leaf& l) {
    const int32_t s = l.size();
    ++stats.five_tet_leaves;
    uint32_t v[8];
    for (int c = 0; c < 8; ++c)
      v[c] = ctx.lattice_vertex({l.x + ((c & 1) ? s : 0), l.y + ((c & 2) ? s : 0), l.z + ((c & 4) ? s : 0)});
    const bool even = ((l.x / s + l.y / s + l.z / s) & 1) == 0;
    const int(*t)[4] = even ? kEvenTets : kOddTets;
    for (int i = 0; i < 5; ++i) tet(v[t[i][0]], v[t[i][1]], v[t[i][2]], v[t[i][3]]);
  }

  // (d): an interior leaf.
  void interior_leaf(const Leaf& l) {
    const int32_t s = l.size();
    if (ctx.five_tet(l)) {
      five_tets(l);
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

// Voxel cells of layers k0 ≤ k < k1 in z, y, x order: split voxels leaf by leaf (depth-first),
// coarse leaves at their lowest voxel cell, every leaf through the one case table above.
template <class E>
static void walk(DualContext& ctx, E& e, bool surface, int64_t k0, int64_t k1) {
  const LeafSet& L = ctx.leaves();
  for (int64_t k = k0; k < k1; ++k)
    for (int64_t j = 0; j < ctx.cells(1); ++j)
      for (int64_t i = 0; i < ctx.cells(0); ++i)
        L.for_each_leaf_at_voxel(i, j, k, [&](const Leaf& l) {
          const LeafKind kd = ctx.kind(l);
          if (kd == LeafKind::empty || (surface && kd != LeafKind::boundary)) return;
          e.edges_of(l);
          if (surface) return;
          e.faces_of(l);
          if (kd == LeafKind::interior) e.interior_leaf(l);
        });
}

namespace {

// Reads src[i] through the map g: appends a remapped array in one pass (no zero fill first).
struct RemapIterator {
  using iterator_category = std::random_access_iterator_tag;
  using value_type = uint32_t;
  using difference_type = std::ptrdiff_t;
  using pointer = const uint32_t*;
  using reference = uint32_t;
  const uint32_t* p;
  const uint32_t* g;
  uint32_t operator*() const { return g[*p]; }
  RemapIterator& operator++() { return ++p, *this; }
  RemapIterator operator++(int) { RemapIterator r = *this; ++p; return r; }
  RemapIterator& operator--() { return --p, *this; }
  RemapIterator& operator+=(difference_type n) { return p += n, *this; }
  difference_type operator-(const RemapIterator& o) const { return p - o.p; }
  bool operator==(const RemapIterator& o) const { return p == o.p; }
  bool operator!=(const RemapIterator& o) const { return p != o.p; }
};

// Appends src with each vertex id mapped through `global`.
void append_remapped(std::vector<uint32_t>& dst, const std::vector<uint32_t>& src, const std::vector<uint32_t>& global) {
  grow_huge(dst, src.size());
  const uint32_t *b = src.data(), *g = global.data();
  dst.insert(dst.end(), RemapIterator{b, g}, RemapIterator{b + src.size(), g});
}

template <class T>
void append(std::vector<T>& dst, const std::vector<T>& src) {
  grow_huge(dst, src.size());
  dst.insert(dst.end(), src.begin(), src.end());
}

// Extraction over fixed z-slabs of `slab_layers` cell layers (the partition does not depend on
// the thread count). Threads take slabs in order and walk each on its own into slab-local
// vertices and elements; a walked slab is committed as soon as the slab before it is: its vertices
// are numbered as one sequential walk would number them (DualContext::commit_slab) and its
// elements remapped and appended. Commits run one at a time, in slab order, on whichever thread
// finds the next slab ready; slab buffers go back to a pool, so after the first few slabs no
// fresh memory is touched except the output's. Output is byte-identical to the sequential walk.
TetStats run_slabs(DualContext& whole, const SurfaceRequest* surface, const ExtractOptions& opt) {
  const int64_t nz = whole.cells(2);
  int64_t t = opt.slab_layers > 0 ? opt.slab_layers : kDefaultSlabLayers;
  // IVMESH_SLAB_LAYERS=N overrides the default (for checking that the partition changes nothing).
  if (opt.slab_layers <= 0)
    if (const char* env = std::getenv("IVMESH_SLAB_LAYERS")) t = std::max(std::atoi(env), 1);
  t = std::max<int64_t>(t, 3);
  const size_t S = size_t((nz + t - 1) / t);
  const int threads = std::max(1, std::min(opt.threads > 0 ? opt.threads : thread_count(), int(S)));
  const size_t per_layer = size_t(whole.cells(0) * whole.cells(1));
  // Interior and boundary cell counts per slab, for reservations.
  std::vector<size_t> inner(S), bnd(S);
  parallel_tasks(S, threads, [&](int, size_t s) {
    const size_t c0 = per_layer * size_t(int64_t(s) * t), c1 = per_layer * size_t(std::min(nz, int64_t(s + 1) * t));
    size_t a = 0, b = 0;
    const LeafSet& L = whole.leaves();
    const bool coarse = L.has_coarse();
    for (size_t c = c0; c < c1; ++c) {
      // Cells inside coarse leaves make few elements (an underestimate only costs a regrowth).
      if (coarse && L.voxel_level_at(c) > kDepth) continue;
      const uint8_t m = whole.mask(c);
      a += m == 255;
      b += m != 0 && m != 255;
    }
    inner[s] = a, bnd[s] = b;
  });
  // Likely sizes (an underestimate only costs a regrowth).
  auto verts = [](size_t a, size_t b) { return a + 3 * b + 64; };
  auto tets = [](size_t a, size_t b) { return 5 * a + 12 * b + 64; };
  auto tris = [](size_t, size_t b) { return 2 * b + b / 4 + 64; };
  {
    size_t a = 0, b = 0;
    for (size_t s = 0; s < S; ++s) a += inner[s], b += bnd[s];
    Mesh& m = whole.mesh();
    whole.reserve_vertices(verts(a, b));
    if (!surface) {
      reserve_huge(m.tets, m.tets.size() + 4 * tets(a, b));
      reserve_huge(m.tet_region, m.tet_region.size() + tets(a, b));
    }
    reserve_huge(m.tris, m.tris.size() + 3 * tris(a, b));
    reserve_huge(m.tri_tag, m.tri_tag.size() + tris(a, b));
  }

  std::vector<TetStats> stats(S);
  std::vector<std::unique_ptr<DualContext>> workers(static_cast<size_t>(threads));
  std::mutex mu;
  std::vector<std::unique_ptr<SlabVertices>> pool, slab(S);
  std::vector<uint8_t> walked(S, 0);
  size_t next_commit = 0;
  bool committing = false;
  auto commit = [&](size_t s) {
    SlabVertices& cur = *slab[s];
    whole.commit_slab(cur, s > 0 ? slab[s - 1].get() : nullptr);
    Mesh& m = whole.mesh();
    const std::vector<uint32_t>& g = cur.global;
    const size_t nt = cur.mesh.num_tets();
    append_remapped(m.tets, cur.mesh.tets, g);
    grow_huge(m.tet_region, nt);
    m.tet_region.insert(m.tet_region.end(), nt, 1);
    append_remapped(m.tris, cur.mesh.tris, g);
    append(m.tri_tag, cur.mesh.tri_tag);
    append_remapped(m.quads, cur.mesh.quads, g);
    append(m.quad_tag, cur.mesh.quad_tag);
  };
  parallel_tasks(S, threads, [&](int th, size_t s) {
    auto& w = workers[size_t(th)];
    if (!w) w = std::make_unique<DualContext>(whole, DualContext::SlabWorker{});
    std::unique_ptr<SlabVertices> out;
    {
      std::lock_guard<std::mutex> lock(mu);
      if (!pool.empty()) out = std::move(pool.back()), pool.pop_back();
    }
    if (!out) out = std::make_unique<SlabVertices>();
    const int64_t k0 = int64_t(s) * t, k1 = std::min(nz, k0 + t);
    const size_t nv = verts(inner[s], bnd[s]);
    reserve_huge(out->mesh.x, nv), reserve_huge(out->mesh.y, nv), reserve_huge(out->mesh.z, nv);
    reserve_huge(out->cell_size, nv);
    if (!surface) reserve_huge(out->mesh.tets, 4 * tets(inner[s], bnd[s]));
    reserve_huge(out->mesh.tris, 3 * tris(inner[s], bnd[s])), reserve_huge(out->mesh.tri_tag, tris(inner[s], bnd[s]));
    w->begin_slab(*out, k0, k1);
    Emitter e{*w, w->mesh(), {}, surface};
    walk(*w, e, surface != nullptr, k0, k1);
    w->end_slab();
    stats[s] = e.stats;
    std::unique_lock<std::mutex> lock(mu);
    slab[s] = std::move(out);
    walked[s] = 1;
    while (!committing && next_commit < S && walked[next_commit]) {
      committing = true;
      const size_t c = next_commit;
      lock.unlock();
      commit(c);
      lock.lock();
      if (c > 0) {  // the slab below is no longer needed
        slab[c - 1]->clear();
        pool.push_back(std::move(slab[c - 1]));
      }
      committing = false;
      ++next_commit;
    }
  });
  if (next_commit != S) throw internal_error("slab extraction: not every slab was committed");
  TetStats total;
  for (const TetStats& st : stats) {
    total.sign_change_edges += st.sign_change_edges;
    total.interior_edges += st.interior_edges;
    total.interior_faces += st.interior_faces;
    total.five_tet_leaves += st.five_tet_leaves;
    total.steiner_leaves += st.steiner_leaves;
  }
  return total;
}

}  // namespace

TetStats tetrahedralize(DualContext& ctx, const ExtractOptions& options) { return run_slabs(ctx, nullptr, options); }

void extract_surface(DualContext& ctx, const SurfaceRequest& request, const ExtractOptions& options) {
  run_slabs(ctx, &request, options);
}

}  // namespace ivmesh
