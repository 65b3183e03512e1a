// The boundary surface: closed (every edge in exactly two faces), manifold (no edge in three or
// more faces, and the faces around each vertex form one fan or cycle), oriented (the two faces at
// each edge traverse it in opposite directions), folds (two faces at an edge lying on top of each
// other with opposite normals), connected components joined by shared edges with V − E + F and
// genus, component tags from the stored boundary faces, and whether the stored faces match.
#include <cmath>
#include <map>

#include "check/check_internal.hpp"

namespace ivmesh::check_detail {
namespace {

struct UnionFind {
  std::vector<uint32_t> p;
  explicit UnionFind(size_t n) : p(n) {
    for (size_t i = 0; i < n; ++i) p[i] = uint32_t(i);
  }
  uint32_t find(uint32_t x) {
    while (p[x] != x) x = p[x] = p[p[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    p[a] = b;  // the smaller id is the root: deterministic
  }
};

Vec3 face_normal(const Mesh& m, const BFace& f) {  // Newell's normal (area-weighted)
  Vec3 n;
  const int k = f.nv();
  for (int i = 0; i < k; ++i) {
    const Vec3 a = vertex(m, f.v[size_t(i)]), b = vertex(m, f.v[size_t((i + 1) % k)]);
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

nlohmann::json genus_value(long long euler) {
  if ((2 - euler) % 2 == 0) return (2 - euler) / 2;
  return double(2 - euler) / 2.0;
}

}  // namespace

BoundaryResult analyze_boundary(const Mesh& m, const std::vector<BFace>& faces, bool surface_only, bool use_stored) {
  BoundaryResult res;
  const size_t nf = faces.size(), nv = m.num_vertices();
  if (4 * nf >= size_t(kNone)) throw resource_error("check: too many boundary faces");
  const uint32_t nb = uint32_t(nv);

  // Edges: row = face * 4 + k, the edge from v[k] to v[k+1].
  auto edge_key = [&](uint32_t r, uint32_t* k) {
    const BFace& f = faces[r / 4];
    const int i = int(r % 4), n = f.nv();
    if (i >= n) return false;
    const uint32_t a = f.v[size_t(i)], b = f.v[size_t((i + 1) % n)];
    k[0] = std::min(a, b);
    k[1] = std::max(a, b);
    return true;
  };
  const auto ge = group_rows<2>(4 * nf, nb, edge_key);
  UnionFind uf(nf);
  size_t open_edges = 0, nonmanifold_edges = 0, misoriented = 0;
  // Per edge: its first face and whether it is open, for per-component edge counts.
  std::vector<uint32_t> edge_face;
  std::vector<uint8_t> edge_open;
  ge.for_each_run([&](uint32_t b, uint32_t e) {
    const uint32_t c = e - b;
    edge_face.push_back(ge.row(b) / 4);
    edge_open.push_back(c == 1 ? 1 : 0);
    for (uint32_t i = b + 1; i < e; ++i) uf.unite(ge.row(b) / 4, ge.row(i) / 4);
    if (c == 1) {
      ++open_edges;
    } else if (c >= 3) {
      ++nonmanifold_edges;
    } else {
      const uint32_t r0 = ge.row(b), r1 = ge.row(b + 1);
      const BFace &f0 = faces[r0 / 4], &f1 = faces[r1 / 4];
      const uint32_t a0 = f0.v[r0 % 4], a1 = f1.v[r1 % 4];
      if (a0 == a1) {
        ++misoriented;
      } else {
        const Vec3 n0 = face_normal(m, f0), n1 = face_normal(m, f1);
        const double l = norm(n0) * norm(n1);
        if (l > 0 && dot(n0, n1) < -(1.0 - 1e-8) * l) ++res.folds;
      }
    }
  });

  // Vertex → incident faces (CSR).
  std::vector<uint32_t> vstart(nv + 1, 0);
  for (const BFace& f : faces)
    for (int i = 0; i < f.nv(); ++i) ++vstart[f.v[size_t(i)] + 1];
  for (size_t v = 0; v < nv; ++v) vstart[v + 1] += vstart[v];
  std::vector<uint32_t> vfaces(vstart[nv]);
  {
    std::vector<uint32_t> fill(vstart.begin(), vstart.end() - 1);
    for (size_t fi = 0; fi < nf; ++fi)
      for (int i = 0; i < faces[fi].nv(); ++i) vfaces[fill[faces[fi].v[size_t(i)]]++] = uint32_t(fi);
  }
  // Vertex manifoldness: the faces at v, joined through their edges at v, form one group.
  const int slabs = std::max(1, std::min(thread_count(), int(nv / 8192 + 1)));
  std::vector<size_t> bad_vertices(size_t(slabs), 0);
  parallel_slabs(nv, slabs, [&](int s, size_t v0, size_t v1) {
    std::vector<uint32_t> nbr, parent;  // two neighbour vertices per incident face
    for (size_t v = v0; v < v1; ++v) {
      const uint32_t b = vstart[v], e = vstart[v + 1], k = e - b;
      if (k == 0) continue;
      nbr.assign(2 * size_t(k), kNone);
      parent.resize(k);
      for (uint32_t i = 0; i < k; ++i) {
        parent[i] = i;
        const BFace& f = faces[vfaces[b + i]];
        const int n = f.nv();
        for (int j = 0; j < n; ++j)
          if (f.v[size_t(j)] == v) {
            nbr[2 * i] = f.v[size_t((j + 1) % n)];
            nbr[2 * i + 1] = f.v[size_t((j + n - 1) % n)];
            break;
          }
      }
      auto find = [&](uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
      };
      for (uint32_t i = 0; i < k; ++i)
        for (uint32_t j = i + 1; j < k; ++j) {
          const bool share = nbr[2 * i] == nbr[2 * j] || nbr[2 * i] == nbr[2 * j + 1] ||
                             nbr[2 * i + 1] == nbr[2 * j] || nbr[2 * i + 1] == nbr[2 * j + 1];
          if (share) {
            const uint32_t a = find(i), c = find(j);
            if (a != c) parent[std::max(a, c)] = std::min(a, c);
          }
        }
      uint32_t groups = 0;
      for (uint32_t i = 0; i < k; ++i) groups += find(i) == i ? 1 : 0;
      if (groups != 1) ++bad_vertices[size_t(s)];
    }
  });
  size_t nonmanifold_vertices = 0;
  for (size_t c : bad_vertices) nonmanifold_vertices += c;

  // Stored faces: match to computed faces by vertex set; take their tags.
  res.face_tag.assign(nf, 0);
  size_t stored_unmatched = 0, stored_duplicate = 0, computed_unstored = 0;
  const size_t nst = m.num_tris(), nsq = m.num_quads();
  // Labels mode: a triangle between two labels lies inside the union, not on its boundary.
  auto outer_tri = [&](size_t t) {
    return !m.has_label_pairs() || 2 * t >= m.tri_labels.size() || m.tri_labels[2 * t] == 0;
  };
  size_t nst_outer = 0;
  for (size_t t = 0; t < nst; ++t) nst_outer += outer_tri(t);
  res.stored_present = use_stored && !surface_only && (nst_outer + nsq) > 0;
  if (use_stored && surface_only) {
    for (size_t fi = 0; fi < nf; ++fi) {
      const BFace& f = faces[fi];
      const auto& tags = f.owner_kind == 2 ? m.tri_tag : m.quad_tag;
      res.face_tag[fi] = f.owner < tags.size() ? tags[f.owner] : 0;
    }
  } else if (res.stored_present) {
    std::vector<uint8_t> matched(nf, 0);
    auto match = [&](const uint32_t* s, int n, int32_t tag) {
      std::array<uint32_t, 4> ks{kNone, kNone, kNone, kNone};
      for (int i = 0; i < n; ++i) ks[size_t(i)] = s[i];
      std::sort(ks.begin(), ks.begin() + n);
      const uint32_t v = s[0];
      for (uint32_t i = vstart[v]; i < vstart[v + 1]; ++i) {
        const BFace& f = faces[vfaces[i]];
        if (f.nv() != n) continue;
        std::array<uint32_t, 4> kf = f.v;
        std::sort(kf.begin(), kf.begin() + n);
        if (kf != ks) continue;
        if (matched[vfaces[i]]) {
          ++stored_duplicate;
          return;
        }
        matched[vfaces[i]] = 1;
        res.face_tag[vfaces[i]] = tag;
        // Same orientation: s is a cyclic rotation of f.v.
        int j0 = 0;
        while (j0 < n && f.v[size_t(j0)] != s[0]) ++j0;
        bool same = true;
        for (int j = 0; j < n && same; ++j) same = f.v[size_t((j0 + j) % n)] == s[j];
        if (!same) ++res.stored_flipped;
        return;
      }
      ++stored_unmatched;
    };
    for (size_t t = 0; t < nst; ++t)
      if (outer_tri(t)) match(&m.tris[3 * t], 3, t < m.tri_tag.size() ? m.tri_tag[t] : 0);
    for (size_t q = 0; q < nsq; ++q) match(&m.quads[4 * q], 4, q < m.quad_tag.size() ? m.quad_tag[q] : 0);
    for (size_t fi = 0; fi < nf; ++fi) computed_unstored += matched[fi] ? 0 : 1;
    res.stored_match = stored_unmatched == 0 && stored_duplicate == 0 && computed_unstored == 0;
  }

  // Components, ordered by face count (descending), then by their smallest face.
  std::vector<uint32_t> root(nf);
  for (size_t f = 0; f < nf; ++f) root[f] = uf.find(uint32_t(f));
  std::vector<uint32_t> comp_of_root(nf, kNone), roots;
  for (size_t f = 0; f < nf; ++f)
    if (comp_of_root[root[f]] == kNone) {
      comp_of_root[root[f]] = uint32_t(roots.size());
      roots.push_back(root[f]);
    }
  const size_t nc = roots.size();
  std::vector<long long> F(nc, 0), E(nc, 0), V(nc, 0), open(nc, 0);
  std::vector<std::map<int32_t, size_t>> tagcount(nc);
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t c = comp_of_root[root[f]];
    ++F[c];
    if (res.face_tag[f] != 0) ++tagcount[c][res.face_tag[f]];
  }
  for (size_t r = 0; r < edge_face.size(); ++r) {
    const uint32_t c = comp_of_root[root[edge_face[r]]];
    ++E[c];
    open[c] += edge_open[r];
  }
  {
    std::vector<uint32_t> seen;
    for (size_t v = 0; v < nv; ++v) {
      seen.clear();
      for (uint32_t i = vstart[v]; i < vstart[v + 1]; ++i) seen.push_back(comp_of_root[root[vfaces[i]]]);
      std::sort(seen.begin(), seen.end());
      seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
      for (uint32_t c : seen) ++V[c];
    }
  }
  std::vector<uint32_t> order(nc);
  for (size_t c = 0; c < nc; ++c) order[c] = uint32_t(c);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    if (F[a] != F[b]) return F[a] > F[b];
    return roots[a] < roots[b];
  });
  nlohmann::json comps = nlohmann::json::array();
  for (uint32_t c : order) {
    nlohmann::json j;
    const long long euler = V[c] - E[c] + F[c];
    if (tagcount[c].empty()) {
      j["tag"] = nullptr;
    } else {
      int32_t best = 0;
      size_t bestn = 0;
      for (const auto& [t, n] : tagcount[c])
        if (n > bestn) best = t, bestn = n;  // ties: the smallest tag (map order)
      j["tag"] = best;
      if (tagcount[c].size() > 1) {
        nlohmann::json tl = nlohmann::json::array();
        for (const auto& [t, n] : tagcount[c]) tl.push_back(t);
        j["tags"] = tl;
      }
    }
    j["faces"] = F[c];
    j["vertices"] = V[c];
    j["edges"] = E[c];
    j["euler"] = euler;
    j["closed"] = open[c] == 0;
    j["genus"] = open[c] == 0 ? genus_value(euler) : nlohmann::json(nullptr);
    comps.push_back(j);
  }

  // Enclosed volume by the divergence theorem (fan-split quads).
  {
    double vol = 0;
    for (const BFace& f : faces) {
      const Vec3 a = vertex(m, f.v[0]);
      for (int i = 1; i + 1 < f.nv(); ++i)
        vol += dot(a, cross(vertex(m, f.v[size_t(i)]), vertex(m, f.v[size_t(i + 1)])));
    }
    res.enclosed_volume = vol / 6.0;
  }

  res.closed = open_edges == 0 && nonmanifold_edges == 0;
  res.manifold = nonmanifold_edges == 0 && nonmanifold_vertices == 0;
  res.oriented = misoriented == 0;
  nlohmann::json& j = res.json;
  j["closed"] = res.closed;
  j["manifold"] = res.manifold;
  j["oriented"] = res.oriented;
  j["faces"] = nf;
  j["open_edges"] = open_edges;
  j["nonmanifold_edges"] = nonmanifold_edges;
  j["nonmanifold_vertices"] = nonmanifold_vertices;
  j["misoriented_edges"] = misoriented;
  j["folds"] = res.folds;
  j["components"] = comps;
  if (!surface_only && use_stored) {
    j["stored_faces"] = nst_outer + nsq;
    j["stored_faces_match"] = res.stored_present ? nlohmann::json(res.stored_match) : nlohmann::json(nullptr);
    if (res.stored_present) {
      j["stored_faces_unmatched"] = stored_unmatched + stored_duplicate;
      j["computed_faces_unstored"] = computed_unstored;
      j["stored_faces_flipped"] = res.stored_flipped;
    }
  }
  return res;
}

}  // namespace ivmesh::check_detail
