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
size_t count_duplicates(const Grouping& g, std::vector<uint64_t>& ex) {
  size_t d = 0;
  for (size_t r = 0; r < g.runs(); ++r) {
    const uint32_t b = g.run_begin[r], e = g.run_begin[r + 1];
    if (e - b < 2) continue;
    d += e - b - 1;
    for (uint32_t i = b + 1; i < e && ex.size() < kMaxExamples; ++i) ex.push_back(g.rows[i]);
  }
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
    const Grouping gt = group_rows<3>(m.num_tris(), nb, [&](uint32_t r, uint32_t* k) {
      for (int i = 0; i < 3; ++i) k[i] = m.tris[3 * size_t(r) + size_t(i)];
      sort3(k);
      return true;
    });
    const Grouping gq = group_rows<4>(m.num_quads(), nb, [&](uint32_t r, uint32_t* k) {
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
  // Duplicate elements (same vertex set).
  {
    const Grouping gt = group_rows<4>(nt, nb, [&](uint32_t r, uint32_t* k) {
      for (int i = 0; i < 4; ++i) k[i] = m.tets[4 * size_t(r) + size_t(i)];
      sort_small<4>(k);
      return true;
    });
    std::vector<uint64_t> ex;
    res.duplicate_elements = count_duplicates<4>(gt, ex);
    const Grouping gh = group_rows<8>(nh, nb, [&](uint32_t r, uint32_t* k) {
      for (int i = 0; i < 8; ++i) k[i] = m.hexes[8 * size_t(r) + size_t(i)];
      sort_small<8>(k);
      return true;
    });
    std::vector<uint64_t> exh;
    res.duplicate_elements += count_duplicates<8>(gh, exh);
    for (auto h : exh) ex.push_back(nt + h);  // hexes numbered after tets
    add_examples(res.examples, "duplicate_elements", ex);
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
  const Grouping gf = group_rows<3>(4 * nt, nb, [&](uint32_t r, uint32_t* k) {
    tet_face(r, k);
    sort3(k);
    return true;
  });
  const Grouping gq = group_rows<4>(6 * nh, nb, [&](uint32_t r, uint32_t* k) {
    hex_face(r, k);
    sort_small<4>(k);
    return true;
  });
  std::vector<uint64_t> ex_nc;  // element ids (hexes after tets)
  // Once-used triangles, in sorted key order (the grouping order is lexicographic by key).
  struct Tri {
    std::array<uint32_t, 3> k;
    uint32_t row;
    bool consumed;
  };
  std::vector<Tri> once_tris;
  for (size_t r = 0; r < gf.runs(); ++r) {
    const uint32_t b = gf.run_begin[r], e = gf.run_begin[r + 1];
    if (e - b == 1) {
      Tri t;
      tet_face(gf.rows[b], t.k.data());
      sort3(t.k.data());
      t.row = gf.rows[b];
      t.consumed = false;
      once_tris.push_back(t);
    } else if (e - b == 2) {
      uint32_t a[3], c[3];
      tet_face(gf.rows[b], a);
      tet_face(gf.rows[b + 1], c);
      if (same_cycle(a, c, 3)) {
        ++res.same_side;
        if (ex_nc.size() < kMaxExamples) ex_nc.push_back(gf.rows[b + 1] / 4);
      }
    } else {
      ++res.shared_3plus;
      if (ex_nc.size() < kMaxExamples) ex_nc.push_back(gf.rows[b + 2] / 4);
    }
  }
  std::vector<uint32_t> once_quads;
  for (size_t r = 0; r < gq.runs(); ++r) {
    const uint32_t b = gq.run_begin[r], e = gq.run_begin[r + 1];
    if (e - b == 1) {
      once_quads.push_back(gq.rows[b]);
    } else if (e - b == 2) {
      uint32_t a[4], c[4];
      hex_face(gq.rows[b], a);
      hex_face(gq.rows[b + 1], c);
      if (same_cycle(a, c, 4)) {
        ++res.same_side;
        if (ex_nc.size() < kMaxExamples) ex_nc.push_back(nt + gq.rows[b + 1] / 6);
      }
    } else {
      ++res.shared_3plus;
      if (ex_nc.size() < kMaxExamples) ex_nc.push_back(nt + gq.rows[b + 2] / 6);
    }
  }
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
