// Combinatorial checks: index range, unused vertices, duplicate elements, face conformity (every
// interior face shared by exactly two elements lying on opposite sides of it; no hex quad glued
// to tet triangles), and the computed boundary surface (faces used once, outward).
#include <string>

#include "check/check_internal.hpp"

namespace ivmesh::check_detail {
namespace {

void check_indices(const std::vector<uint32_t>& conn, size_t per, size_t nv, const char* what) {
  for (size_t i = 0; i < conn.size(); ++i)
    if (conn[i] >= nv)
      throw input_error(std::string("mesh: ") + what + " " + std::to_string(i / per) + " references vertex " +
                        std::to_string(conn[i]) + " but the mesh has " + std::to_string(nv) + " vertices");
}

// True when b is a cyclic rotation of a (same orientation), both of length n.
bool same_cycle(const uint32_t* a, const uint32_t* b, int n) {
  for (int s = 0; s < n; ++s) {
    if (b[s] != a[0]) continue;
    bool eq = true;
    for (int i = 1; i < n && eq; ++i) eq = b[(s + i) % n] == a[i];
    if (eq) return true;
  }
  return false;
}

template <int W>
size_t count_duplicates(const Grouping<W>& g, std::vector<uint64_t>& ex) {
  size_t d = 0;
  g.for_each_run([&](uint32_t b, uint32_t e) {
    if (e - b < 2) return;
    d += e - b - 1;
    for (uint32_t i = b + 1; i < e && ex.size() < kMaxExamples; ++i) ex.push_back(g.row(i));
  });
  return d;
}

}  // namespace

TopologyResult analyze_topology(const Mesh& m) {
  TopologyResult res;
  const size_t nv = m.num_vertices();
  if (nv >= size_t(kNone)) throw resource_error("check: too many vertices for 32-bit ids");
  const uint32_t nb = uint32_t(nv);
  check_indices(m.tets, 4, nv, "tet");
  check_indices(m.hexes, 8, nv, "hex");
  check_indices(m.tris, 3, nv, "triangle");
  check_indices(m.quads, 4, nv, "quad");
  const bool surface_only = !m.has_volume_elements();

  // Unused vertices.
  {
    std::vector<uint8_t> used(nv, 0);
    if (surface_only) {
      for (uint32_t v : m.tris) used[v] = 1;
      for (uint32_t v : m.quads) used[v] = 1;
    } else {
      for (uint32_t v : m.tets) used[v] = 1;
      for (uint32_t v : m.hexes) used[v] = 1;
    }
    std::vector<uint64_t> ex;
    for (size_t v = 0; v < nv; ++v)
      if (!used[v]) {
        ++res.unused_vertices;
        if (ex.size() < kMaxExamples) ex.push_back(v);
      }
    add_examples(res.examples, "unused_vertices", ex);
  }

  if (surface_only) {
    const auto gt = group_rows<3>(m.num_tris(), nb, [&](uint32_t r, uint32_t* k) {
      for (int i = 0; i < 3; ++i) k[i] = m.tris[3 * size_t(r) + size_t(i)];
      sort3(k);
      return true;
    });
    const auto gq = group_rows<4>(m.num_quads(), nb, [&](uint32_t r, uint32_t* k) {
      for (int i = 0; i < 4; ++i) k[i] = m.quads[4 * size_t(r) + size_t(i)];
      sort_small<4>(k);
      return true;
    });
    std::vector<uint64_t> ex;
    res.duplicate_elements = count_duplicates<3>(gt, ex);
    std::vector<uint64_t> exq;
    res.duplicate_elements += count_duplicates<4>(gq, exq);
    for (auto q : exq) ex.push_back(m.num_tris() + q);  // quads numbered after triangles
    add_examples(res.examples, "duplicate_elements", ex);
    res.boundary.reserve(m.num_tris() + m.num_quads());
    for (size_t f = 0; f < m.num_tris(); ++f) {
      BFace b;
      for (int i = 0; i < 3; ++i) b.v[size_t(i)] = m.tris[3 * f + size_t(i)];
      b.owner_kind = 2;
      b.owner = uint32_t(f);
      res.boundary.push_back(b);
    }
    for (size_t f = 0; f < m.num_quads(); ++f) {
      BFace b;
      for (int i = 0; i < 4; ++i) b.v[size_t(i)] = m.quads[4 * f + size_t(i)];
      b.owner_kind = 3;
      b.owner = uint32_t(f);
      res.boundary.push_back(b);
    }
    return res;
  }

  const size_t nt = m.num_tets(), nh = m.num_hexes();
  std::vector<uint64_t> ex_dup;
  // Duplicate elements (same vertex set).
  {
    // Tets: found through their faces below (two tets sharing a face and its opposite vertex).
    const auto gh = group_rows<8>(nh, nb, [&](uint32_t r, uint32_t* k) {
      for (int i = 0; i < 8; ++i) k[i] = m.hexes[8 * size_t(r) + size_t(i)];
      sort_small<8>(k);
      return true;
    });
    std::vector<uint64_t> exh;
    res.duplicate_elements += count_duplicates<8>(gh, exh);
    for (auto h : exh) ex_dup.push_back(nt + h);  // hexes numbered after tets
  }

  // Faces.
  auto tet_face = [&](uint32_t r, uint32_t* k) {
    const size_t t = r / 4, l = r % 4;
    for (int i = 0; i < 3; ++i) k[i] = m.tets[4 * t + size_t(kTetFaces[l][i])];
  };
  auto hex_face = [&](uint32_t r, uint32_t* k) {
    const size_t h = r / 6, l = r % 6;
    for (int i = 0; i < 4; ++i) k[i] = m.hexes[8 * h + size_t(kHexFaces[l][i])];
  };
  if (4 * nt >= size_t(kNone) || 6 * nh >= size_t(kNone))
    throw resource_error("check: too many faces for 32-bit row ids");
  const auto gq = group_rows<4>(6 * nh, nb, [&](uint32_t r, uint32_t* k) {
    hex_face(r, k);
    sort_small<4>(k);
    return true;
  });
  std::vector<uint64_t> ex_nc;  // element ids (hexes after tets)
  // Once-used triangles, in sorted key order.
  struct Tri {
    std::array<uint32_t, 3> k;
    uint32_t row;
    bool consumed;
  };
  std::vector<Tri> once_tris;
  std::vector<uint32_t> dup_tets;
  {
    // Tet faces are matched per smallest vertex a: the tets around a (vertex → tet incidence, 4
    // bytes a corner: the smallest structure that finds them) give every face whose smallest
    // vertex is a; those few faces are sorted by (b, c, row) and scanned for runs. Vertex ranges
    // run in parallel and their results are concatenated in vertex order.
    std::vector<uint32_t> vstart(nv + 1, 0);
    for (uint32_t v : m.tets) ++vstart[size_t(v) + 1];
    for (size_t v = 0; v < nv; ++v) vstart[v + 1] += vstart[v];
    std::unique_ptr<uint32_t[]> inc(new uint32_t[vstart[nv]]);
    {
      std::vector<uint32_t> fill(vstart.begin(), vstart.end() - 1);
      for (size_t i = 0; i < m.tets.size(); ++i) inc[fill[m.tets[i]]++] = uint32_t(i / 4);
    }
    struct Slab {
      std::vector<Tri> once;
      std::vector<uint32_t> dups;
      std::vector<uint64_t> ex;
      size_t same_side = 0, shared_3plus = 0;
    };
    const int slabs = std::max(1, std::min(thread_count(), int(nv / 4096 + 1)));
    std::vector<Slab> out(static_cast<size_t>(slabs));
    parallel_slabs(nv, slabs, [&](int si, size_t v0, size_t v1) {
      Slab& o = out[size_t(si)];
      struct F {
        uint32_t b, c, row;
      };
      std::vector<F> buf;
      for (size_t a = v0; a < v1; ++a) {
        buf.clear();
        for (uint32_t i = vstart[a]; i < vstart[a + 1]; ++i) {
          const uint32_t t = inc[i];
          const uint32_t* tv = &m.tets[4 * size_t(t)];
          for (int l = 0; l < 4; ++l) {
            if (tv[l] == a) continue;  // face l does not hold vertex l
            uint32_t k[3] = {tv[kTetFaces[l][0]], tv[kTetFaces[l][1]], tv[kTetFaces[l][2]]};
            sort3(k);
            if (k[0] == a) buf.push_back({k[1], k[2], 4 * t + uint32_t(l)});
          }
        }
        std::sort(buf.begin(), buf.end(), [](const F& x, const F& y) {
          return x.b != y.b ? x.b < y.b : x.c != y.c ? x.c < y.c : x.row < y.row;
        });
        for (size_t rb = 0; rb < buf.size();) {
          size_t re = rb + 1;
          while (re < buf.size() && buf[re].b == buf[rb].b && buf[re].c == buf[rb].c) ++re;
          // Duplicate tets: a tet whose face 0 shares its run with a smaller tet's face that has
          // the same opposite vertex (then both have the same vertex set); counted once, there.
          for (size_t i = rb + 1; i < re; ++i) {
            if (buf[i].row % 4 != 0) continue;
            for (size_t j = rb; j < i; ++j)
              if (m.tets[buf[j].row / 4 * 4 + buf[j].row % 4] == m.tets[buf[i].row / 4 * 4]) {
                o.dups.push_back(buf[i].row / 4);
                break;
              }
          }
          if (re - rb == 1) {
            o.once.push_back({{uint32_t(a), buf[rb].b, buf[rb].c}, buf[rb].row, false});
          } else if (re - rb == 2) {
            uint32_t x[3], y[3];
            tet_face(buf[rb].row, x);
            tet_face(buf[rb + 1].row, y);
            if (same_cycle(x, y, 3)) {
              ++o.same_side;
              if (o.ex.size() < kMaxExamples) o.ex.push_back(buf[rb + 1].row / 4);
            }
          } else {
            ++o.shared_3plus;
            if (o.ex.size() < kMaxExamples) o.ex.push_back(buf[rb + 2].row / 4);
          }
          rb = re;
        }
      }
    });
    for (Slab& o : out) {
      once_tris.insert(once_tris.end(), o.once.begin(), o.once.end());
      dup_tets.insert(dup_tets.end(), o.dups.begin(), o.dups.end());
      for (auto x : o.ex)
        if (ex_nc.size() < kMaxExamples) ex_nc.push_back(x);
      res.same_side += o.same_side;
      res.shared_3plus += o.shared_3plus;
    }
  }
  std::vector<uint32_t> once_quads;
  gq.for_each_run([&](uint32_t b, uint32_t e) {
    if (e - b == 1) {
      once_quads.push_back(gq.row(b));
    } else if (e - b == 2) {
      uint32_t a[4], c[4];
      hex_face(gq.row(b), a);
      hex_face(gq.row(b + 1), c);
      if (same_cycle(a, c, 4)) {
        ++res.same_side;
        if (ex_nc.size() < kMaxExamples) ex_nc.push_back(nt + gq.row(b + 1) / 6);
      }
    } else {
      ++res.shared_3plus;
      if (ex_nc.size() < kMaxExamples) ex_nc.push_back(nt + gq.row(b + 2) / 6);
    }
  });
  // A hex quad matched by tet triangles (either diagonal) is a nonconforming interface.
  std::vector<uint8_t> quad_consumed(once_quads.size(), 0);
  if (!once_tris.empty()) {
    auto find_tri = [&](uint32_t a, uint32_t b, uint32_t c) -> Tri* {
      std::array<uint32_t, 3> k{a, b, c};
      sort3(k.data());
      auto it = std::lower_bound(once_tris.begin(), once_tris.end(), k,
                                 [](const Tri& t, const std::array<uint32_t, 3>& x) { return t.k < x; });
      return (it != once_tris.end() && it->k == k) ? &*it : nullptr;
    };
    for (size_t i = 0; i < once_quads.size(); ++i) {
      uint32_t q[4];
      hex_face(once_quads[i], q);
      Tri* hits[4] = {find_tri(q[0], q[1], q[2]), find_tri(q[0], q[2], q[3]), find_tri(q[0], q[1], q[3]),
                      find_tri(q[1], q[2], q[3])};
      bool any = false;
      for (Tri* h : hits)
        if (h) {
          h->consumed = true;
          any = true;
        }
      if (any) {
        quad_consumed[i] = 1;
        ++res.quad_vs_tris;
        if (ex_nc.size() < kMaxExamples) ex_nc.push_back(nt + once_quads[i] / 6);
      }
    }
  }
  std::sort(dup_tets.begin(), dup_tets.end());
  std::vector<uint64_t> ex;
  res.duplicate_elements += dup_tets.size();
  for (size_t i = 0; i < dup_tets.size() && i < kMaxExamples; ++i) ex.push_back(dup_tets[i]);
  for (auto h : ex_dup) ex.push_back(h);
  add_examples(res.examples, "duplicate_elements", ex);
  res.nonconforming_faces = res.shared_3plus + res.same_side + res.quad_vs_tris;
  add_examples(res.examples, "nonconforming_faces", ex_nc);

  // The computed boundary, in a deterministic order: tet faces by row, then hex quads by row.
  std::vector<uint32_t> trows;
  for (const Tri& t : once_tris)
    if (!t.consumed) trows.push_back(t.row);
  std::sort(trows.begin(), trows.end());
  std::vector<uint32_t> qrows;
  for (size_t i = 0; i < once_quads.size(); ++i)
    if (!quad_consumed[i]) qrows.push_back(once_quads[i]);
  std::sort(qrows.begin(), qrows.end());
  res.boundary.reserve(trows.size() + qrows.size());
  for (uint32_t r : trows) {
    BFace b;
    tet_face(r, b.v.data());
    b.owner_kind = 0;
    b.owner = r / 4;
    res.boundary.push_back(b);
  }
  for (uint32_t r : qrows) {
    BFace b;
    hex_face(r, b.v.data());
    b.owner_kind = 1;
    b.owner = r / 6;
    res.boundary.push_back(b);
  }
  return res;
}

}  // namespace ivmesh::check_detail
