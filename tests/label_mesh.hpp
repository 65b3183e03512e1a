// Test meshes of labelled voxels: a block of unit voxels, each split into 6 Kuhn tets (the split
// shares its face diagonals across cells, so the mesh conforms), tet_region = the voxel's label
// (0: not meshed), and, like labels mode, every interface triangle stored with its label pair (A <
// B, pointing out of A, or out of B when A is 0) and its interface number (the pair's rank) as tag.
// The interfaces are found here by brute force, independently of the checker.
#pragma once
#include <algorithm>
#include <array>
#include <functional>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include "core/mesh.hpp"
#include "core/vec3.hpp"

namespace label_mesh {

inline ivmesh::Mesh block(int nx, int ny, int nz, const std::function<int(int, int, int)>& label,
                          bool store_interfaces = true) {
  using ivmesh::Vec3;
  ivmesh::Mesh m;
  std::map<std::tuple<int, int, int>, uint32_t> ids;
  auto at = [&](int i, int j, int k) {
    const auto key = std::make_tuple(i, j, k);
    const auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    return ids[key] = m.add_vertex(i, j, k);
  };
  auto P = [&](uint32_t v) { return Vec3{m.x[v], m.y[v], m.z[v]}; };
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int l = label(i, j, k);
        if (l == 0) continue;
        for (const auto& p : perms) {
          int c[3] = {i, j, k};
          uint32_t v[4];
          v[0] = at(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            c[p[s]] += 1;
            v[s + 1] = at(c[0], c[1], c[2]);
          }
          if (ivmesh::orient6(P(v[0]), P(v[1]), P(v[2]), P(v[3])) < 0) std::swap(v[2], v[3]);
          m.tets.insert(m.tets.end(), v, v + 4);
          m.tet_region.push_back(l);
        }
      }
  if (!store_interfaces) return m;
  // Every tet face by vertex set: (label, outward face) of each tet having it.
  const int faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  std::map<std::array<uint32_t, 3>, std::vector<std::pair<int, std::array<uint32_t, 3>>>> by_face;
  for (size_t t = 0; t < m.num_tets(); ++t)
    for (const auto& f : faces) {
      const uint32_t* tv = &m.tets[4 * t];
      std::array<uint32_t, 3> v{tv[f[0]], tv[f[1]], tv[f[2]]};
      auto key = v;
      std::sort(key.begin(), key.end());
      by_face[key].push_back({m.tet_region[t], v});
    }
  // (pair, face key) -> outward vertices, sorted, so tris come in pair order.
  std::map<std::pair<std::pair<int, int>, std::array<uint32_t, 3>>, std::array<uint32_t, 3>> tris;
  for (const auto& [key, users] : by_face) {
    if (users.size() == 1) {
      tris[{{0, users[0].first}, key}] = users[0].second;
    } else if (users[0].first != users[1].first) {
      const auto& a = users[0].first < users[1].first ? users[0] : users[1];
      const auto& b = users[0].first < users[1].first ? users[1] : users[0];
      tris[{{a.first, b.first}, key}] = a.second;
    }
  }
  std::vector<std::pair<int, int>> pairs;
  for (const auto& [k, v] : tris) {
    if (pairs.empty() || pairs.back() != k.first) pairs.push_back(k.first);
    m.tris.insert(m.tris.end(), v.begin(), v.end());
    m.tri_labels.insert(m.tri_labels.end(), {k.first.first, k.first.second});
    m.tri_tag.push_back(int32_t(pairs.size()));
  }
  return m;
}

// The 2x2x2 cube of voxels labelled 1..8 (label = 1 + i + 2j + 4k).
inline ivmesh::Mesh eight_voxels(bool store_interfaces = true) {
  return block(2, 2, 2, [](int i, int j, int k) { return 1 + i + 2 * j + 4 * k; }, store_interfaces);
}

// Separates the regions `a` and `b` along their interface: region b's tets get their own copies
// (same coordinates) of the vertices they share with region a. The stored faces are dropped.
inline ivmesh::Mesh crack(ivmesh::Mesh m, int a, int b) {
  std::vector<uint8_t> in_a(m.num_vertices(), 0);
  for (size_t t = 0; t < m.num_tets(); ++t)
    if (m.tet_region[t] == a)
      for (int i = 0; i < 4; ++i) in_a[m.tets[4 * t + size_t(i)]] = 1;
  std::map<uint32_t, uint32_t> copy;
  for (size_t t = 0; t < m.num_tets(); ++t) {
    if (m.tet_region[t] != b) continue;
    for (int i = 0; i < 4; ++i) {
      uint32_t& v = m.tets[4 * t + size_t(i)];
      if (!in_a[v]) continue;
      auto it = copy.find(v);
      if (it == copy.end()) it = copy.emplace(v, m.add_vertex(m.x[v], m.y[v], m.z[v])).first;
      v = it->second;
    }
  }
  m.tris.clear();
  m.tri_tag.clear();
  m.tri_labels.clear();
  return m;
}

}  // namespace label_mesh
