// Multi-region (labels mode) checks: each tet region's boundary (the faces of its tets used once
// among its own tets) with its components and genus, the interfaces between regions computed from
// tet adjacency (a face shared by tets of regions A ≠ B is interface (A, B); a face used once
// overall is interface (region, 0)), cracks (two faces of the union's boundary at the same place
// that share no vertices: an interface whose two sides were not glued), and the stored interface
// triangles (Mesh::tri_labels) against the computed ones. Independent of the extractors.
#include <cmath>
#include <map>

#include "check/check_internal.hpp"

namespace ivmesh::check_detail {
namespace {

using nlohmann::json;
using Pair = std::pair<int32_t, int32_t>;

int32_t region_of(const Mesh& m, size_t t) { return t < m.tet_region.size() ? m.tet_region[t] : 0; }

BFace tet_bface(const Mesh& m, uint32_t row) {
  BFace f;
  for (int i = 0; i < 3; ++i) f.v[size_t(i)] = m.tets[4 * size_t(row / 4) + size_t(kTetFaces[row % 4][i])];
  f.owner = row / 4;
  return f;
}

double tri_area(const Mesh& m, const BFace& f) {
  const Vec3 a = vertex(m, f.v[0]);
  return 0.5 * norm(cross(vertex(m, f.v[1]) - a, vertex(m, f.v[2]) - a));
}

// One computed interface face: its outward vertices (from A's tet, or B's when A is 0) and pair.
struct IFace {
  std::array<uint32_t, 3> key;  // sorted ids
  BFace f;
  Pair labels;
};

// A region's boundary entry; `enclosed` gets the volume its faces enclose.
json boundary_json(const Mesh& m, const std::vector<BFace>& faces, bool surface_only, double& enclosed) {
  const BoundaryResult b = analyze_boundary(m, faces, surface_only, false);
  enclosed = b.enclosed_volume;
  json comps = json::array();
  for (const auto& c : b.json["components"])
    comps.push_back({{"faces", c["faces"]}, {"euler", c["euler"]}, {"closed", c["closed"]}, {"genus", c["genus"]}});
  return {{"closed", b.closed},
          {"manifold", b.manifold},
          {"oriented", b.oriented},
          {"faces", faces.size()},
          {"components", comps}};
}

// Union-boundary faces that lie exactly on another one (the same three positions) without sharing
// its vertices: the two sides of an interface that were meshed apart. Vertices are identified by
// their exact coordinates, so the test is deterministic and needs no tolerance.
size_t count_cracks(const Mesh& m, const std::vector<BFace>& faces, std::vector<uint64_t>& ex) {
  std::vector<uint32_t> verts;
  for (const BFace& f : faces)
    for (int i = 0; i < f.nv(); ++i) verts.push_back(f.v[size_t(i)]);
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  auto less = [&](uint32_t a, uint32_t b) {
    if (m.x[a] != m.x[b]) return m.x[a] < m.x[b];
    if (m.y[a] != m.y[b]) return m.y[a] < m.y[b];
    if (m.z[a] != m.z[b]) return m.z[a] < m.z[b];
    return a < b;
  };
  std::vector<uint32_t> by_pos = verts;
  std::sort(by_pos.begin(), by_pos.end(), less);
  std::vector<uint32_t> rep(m.num_vertices(), kNone);  // the smallest id at the same position
  bool any_shared = false;
  for (size_t i = 0; i < by_pos.size(); ++i) {
    const uint32_t v = by_pos[i];
    const uint32_t u = i > 0 ? by_pos[i - 1] : kNone;
    const bool same = u != kNone && m.x[u] == m.x[v] && m.y[u] == m.y[v] && m.z[u] == m.z[v];
    rep[v] = same ? rep[by_pos[i - 1]] : v;
    any_shared = any_shared || same;
  }
  if (!any_shared) return 0;
  std::vector<std::pair<std::array<uint32_t, 4>, uint32_t>> keys;
  for (size_t i = 0; i < faces.size(); ++i) {
    const BFace& f = faces[i];
    std::array<uint32_t, 4> k{kNone, kNone, kNone, kNone};
    for (int j = 0; j < f.nv(); ++j) k[size_t(j)] = rep[f.v[size_t(j)]];
    std::sort(k.begin(), k.end());
    keys.push_back({k, uint32_t(i)});
  }
  std::sort(keys.begin(), keys.end());
  size_t n = 0;
  for (size_t b = 0; b < keys.size();) {
    size_t e = b + 1;
    while (e < keys.size() && keys[e].first == keys[b].first) ++e;
    if (e - b > 1) {
      n += e - b;
      for (size_t i = b; i < e; ++i) {
        const BFace& f = faces[keys[i].second];  // element ids: hexes after tets
        if (ex.size() < kMaxExamples) ex.push_back(f.owner_kind == 1 ? m.num_tets() + f.owner : f.owner);
      }
    }
    b = e;
  }
  return n;
}

}  // namespace

bool has_regions(const Mesh& m) {
  if (m.has_label_pairs()) return true;
  for (size_t t = 1; t < m.num_tets(); ++t)
    if (region_of(m, t) != region_of(m, 0)) return true;
  return false;
}

namespace {

struct Computed {
  std::vector<int32_t> labels;             // sorted distinct region values
  std::vector<std::vector<BFace>> faces;   // per label: its boundary, outward
  std::vector<size_t> tets;                // per label
  std::vector<double> volume;              // per label (tets: the sum of their signed volumes)
  std::vector<IFace> ifaces;               // in a deterministic order
};

size_t label_index(const std::vector<int32_t>& labels, int32_t l) {
  return size_t(std::lower_bound(labels.begin(), labels.end(), l) - labels.begin());
}

IFace make_iface(const BFace& f, int32_t a, int32_t b) {
  IFace i{{f.v[0], f.v[1], f.v[2]}, f, {std::min(a, b), std::max(a, b)}};
  sort3(i.key.data());
  return i;
}

// From the tets: faces grouped by vertex set; a run of one is on the union's boundary, a run of two
// with different regions is an interface (runs of three or more are nonconforming, counted by
// topology.cpp, and left out here).
Computed from_tets(const Mesh& m) {
  Computed c;
  const size_t nt = m.num_tets();
  for (size_t t = 0; t < nt; ++t) c.labels.push_back(region_of(m, t));
  std::sort(c.labels.begin(), c.labels.end());
  c.labels.erase(std::unique(c.labels.begin(), c.labels.end()), c.labels.end());
  const size_t nl = c.labels.size();
  c.faces.resize(nl);
  c.tets.assign(nl, 0);
  c.volume.assign(nl, 0.0);
  for (size_t t = 0; t < nt; ++t) {
    const size_t r = label_index(c.labels, region_of(m, t));
    const uint32_t* v = &m.tets[4 * t];
    ++c.tets[r];
    c.volume[r] += orient6(vertex(m, v[0]), vertex(m, v[1]), vertex(m, v[2]), vertex(m, v[3])) / 6.0;
  }
  const auto g = group_rows<3>(4 * nt, uint32_t(m.num_vertices()), [&](uint32_t r, uint32_t* k) {
    for (int i = 0; i < 3; ++i) k[i] = m.tets[4 * size_t(r / 4) + size_t(kTetFaces[r % 4][i])];
    sort3(k);
    return true;
  });
  g.for_each_run([&](uint32_t b, uint32_t e) {
    const uint32_t r0 = g.row(b);
    const int32_t l0 = region_of(m, r0 / 4);
    if (e - b == 1) {
      const BFace f = tet_bface(m, r0);
      c.faces[label_index(c.labels, l0)].push_back(f);
      c.ifaces.push_back(make_iface(f, 0, l0));
    } else if (e - b == 2) {
      const uint32_t r1 = g.row(b + 1);
      const int32_t l1 = region_of(m, r1 / 4);
      if (l0 == l1) return;
      const BFace f0 = tet_bface(m, r0), f1 = tet_bface(m, r1);
      c.faces[label_index(c.labels, l0)].push_back(f0);
      c.faces[label_index(c.labels, l1)].push_back(f1);
      c.ifaces.push_back(make_iface(l0 < l1 ? f0 : f1, l0, l1));
    }
  });
  return c;
}

// From the stored triangles of a surface-only mesh with label pairs: region L's boundary is the
// triangles whose pair holds L, turned to point out of L (stored ones point out of A, or out of B
// when A is 0).
Computed from_stored(const Mesh& m) {
  Computed c;
  const size_t nf = std::min(m.num_tris(), m.tri_labels.size() / 2);
  for (size_t t = 0; t < 2 * nf; ++t)
    if (m.tri_labels[t] != 0) c.labels.push_back(m.tri_labels[t]);
  std::sort(c.labels.begin(), c.labels.end());
  c.labels.erase(std::unique(c.labels.begin(), c.labels.end()), c.labels.end());
  c.faces.resize(c.labels.size());
  c.tets.assign(c.labels.size(), 0);
  c.volume.assign(c.labels.size(), 0.0);
  for (size_t t = 0; t < nf; ++t) {
    BFace f;
    for (int i = 0; i < 3; ++i) f.v[size_t(i)] = m.tris[3 * t + size_t(i)];
    f.owner_kind = 2;
    f.owner = uint32_t(t);
    const int32_t a = m.tri_labels[2 * t], b = m.tri_labels[2 * t + 1];
    if (a != 0) c.faces[label_index(c.labels, a)].push_back(f);
    BFace r = f;
    if (a != 0) std::swap(r.v[1], r.v[2]);
    if (b != 0) c.faces[label_index(c.labels, b)].push_back(r);
    c.ifaces.push_back(make_iface(f, a, b));
  }
  return c;
}

// The stored label-pair triangles against the computed interfaces: by vertex set, then the pair,
// then the orientation.
void match_stored(const Mesh& m, std::vector<IFace> computed, RegionsResult& res) {
  std::sort(computed.begin(), computed.end(), [](const IFace& a, const IFace& b) { return a.key < b.key; });
  std::vector<uint8_t> used(computed.size(), 0);
  size_t unmatched = 0, mislabelled = 0;
  const size_t nf = m.num_tris();
  for (size_t t = 0; t < nf; ++t) {
    std::array<uint32_t, 3> k{m.tris[3 * t], m.tris[3 * t + 1], m.tris[3 * t + 2]};
    sort3(k.data());
    const auto it = std::lower_bound(computed.begin(), computed.end(), k,
                                     [](const IFace& f, const std::array<uint32_t, 3>& x) { return f.key < x; });
    const size_t i = size_t(it - computed.begin());
    if (it == computed.end() || it->key != k || used[i]) {
      ++unmatched;
      continue;
    }
    used[i] = 1;
    const Pair p = 2 * t + 1 < m.tri_labels.size() ? Pair{m.tri_labels[2 * t], m.tri_labels[2 * t + 1]} : Pair{0, 0};
    if (p != it->labels) {
      ++mislabelled;
      continue;
    }
    int j0 = 0;
    while (j0 < 3 && it->f.v[size_t(j0)] != m.tris[3 * t]) ++j0;
    if (it->f.v[size_t((j0 + 1) % 3)] != m.tris[3 * t + 1]) ++res.stored_flipped;
  }
  size_t unstored = 0;
  for (uint8_t u : used) unstored += u ? 0 : 1;
  res.stored_present = true;
  res.stored_match = unmatched == 0 && mislabelled == 0 && unstored == 0;
  res.interface_check["stored_faces"] = nf;
  res.interface_check["stored_faces_match"] = res.stored_match;
  res.interface_check["stored_faces_unmatched"] = unmatched;
  res.interface_check["stored_faces_mislabelled"] = mislabelled;
  res.interface_check["computed_faces_unstored"] = unstored;
  res.interface_check["stored_faces_flipped"] = res.stored_flipped;
}

}  // namespace

RegionsResult analyze_regions(const Mesh& m, const std::vector<BFace>& union_boundary) {
  RegionsResult res;
  const bool surface_only = !m.has_volume_elements();
  const Computed c = surface_only ? from_stored(m) : from_tets(m);
  for (size_t r = 0; r < c.labels.size(); ++r) {
    double enclosed = 0;
    json b = boundary_json(m, c.faces[r], surface_only, enclosed);
    res.regions.push_back({{"label", c.labels[r]},
                           {"tets", c.tets[r]},
                           {"volume", surface_only ? enclosed : c.volume[r]},
                           {"boundary", std::move(b)}});
  }
  std::map<Pair, std::pair<size_t, double>> per_pair;
  for (const IFace& f : c.ifaces) {
    auto& e = per_pair[f.labels];
    ++e.first;
    e.second += tri_area(m, f.f);
  }
  for (const auto& [p, e] : per_pair)
    res.interfaces.push_back({{"labels", {p.first, p.second}}, {"faces", e.first}, {"area", e.second}});

  std::vector<uint64_t> ex;
  if (!surface_only) res.cracked_faces = count_cracks(m, union_boundary, ex);
  add_examples(res.examples, "interface_cracks", ex);
  res.interface_check["cracked_faces"] = res.cracked_faces;
  res.interface_check["stored_faces_match"] = nullptr;
  if (!surface_only && m.has_label_pairs()) match_stored(m, c.ifaces, res);
  return res;
}

}  // namespace ivmesh::check_detail
