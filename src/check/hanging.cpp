// Hanging nodes: a vertex lying inside an edge or a face of an element it is not a vertex of.
//
// Where to look: if every face around an element edge or face were matched, the neighbourhood of
// that edge/face would be covered by the elements around it, and a vertex of some other element
// there would mean overlapping elements. So a hanging vertex always lies on a face used once (the
// coarse face against which the finer faces, themselves used once, are laid), and it is itself a
// vertex of such faces. The test therefore runs over the computed boundary faces and the vertices
// of those faces, found through a uniform spatial hash (cell = mean boundary edge length, sorted
// cell keys plus an open-addressing table of cell ranges): O(n) expected.
// Tolerance: tol = 1e-6 × the face's longest edge, for the distance to the face's plane or edge
// and for "not at a corner". Quads are tested as both of their triangle splits.
#include <cmath>

#include "check/check_internal.hpp"

namespace ivmesh::check_detail {
namespace {

constexpr double kRelTol = 1e-6;

uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// p strictly inside triangle (a, b, c) or inside one of its edges, away from the corners.
bool on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c, double tol) {
  const double tol2 = tol * tol;
  if (norm2(p - a) <= tol2 || norm2(p - b) <= tol2 || norm2(p - c) <= tol2) return false;
  // Edges.
  const Vec3 ends[3][2] = {{a, b}, {b, c}, {c, a}};
  for (const auto& e : ends) {
    const Vec3 d = e[1] - e[0];
    const double dd = norm2(d);
    if (dd <= 0) continue;
    const double t = dot(p - e[0], d) / dd;
    if (t <= 0 || t >= 1) continue;
    if (norm2(p - (e[0] + t * d)) <= tol2) return true;
  }
  const Vec3 n = cross(b - a, c - a);
  const double nn = norm2(n);
  if (nn <= 0) return false;
  const double dist = dot(p - a, n) / std::sqrt(nn);
  if (std::fabs(dist) > tol) return false;
  const double wa = dot(cross(b - p, c - p), n), wb = dot(cross(c - p, a - p), n),
               wc = dot(cross(a - p, b - p), n);
  return wa > 0 && wb > 0 && wc > 0;
}

}  // namespace

HangingResult find_hanging_nodes(const Mesh& m, const std::vector<BFace>& faces) {
  HangingResult res;
  if (faces.empty()) return res;
  // Vertices of the boundary faces.
  std::vector<uint32_t> verts;
  verts.reserve(faces.size() * 3);
  for (const BFace& f : faces)
    for (int i = 0; i < f.nv(); ++i) verts.push_back(f.v[size_t(i)]);
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());

  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (uint32_t v : verts) {
    const Vec3 p = vertex(m, v);
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(p[a])) continue;
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  if (!(lo[0] <= hi[0])) return res;
  double esum = 0;
  size_t ecount = 0;
  for (const BFace& f : faces)
    for (int i = 0; i < f.nv(); ++i) {
      const double l = norm(vertex(m, f.v[size_t(i)]) - vertex(m, f.v[size_t((i + 1) % f.nv())]));
      if (std::isfinite(l)) esum += l, ++ecount;
    }
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  double h = ecount ? esum / double(ecount) : 0;
  h = std::max(h, extent / double(1 << 20));
  if (!(h > 0)) h = 1;
  auto cell_of = [&](double c, int a) -> int64_t {
    const double q = std::floor((c - lo[a]) / h);
    return int64_t(std::clamp(q, 0.0, double((1 << 21) - 1)));
  };
  auto key_of = [](int64_t i, int64_t j, int64_t k) {
    return uint64_t(i) | (uint64_t(j) << 21) | (uint64_t(k) << 42);
  };
  // Sorted (cell, vertex) pairs, and a table from cell key to its range.
  std::vector<std::pair<uint64_t, uint32_t>> cells;
  cells.reserve(verts.size());
  for (uint32_t v : verts) {
    const Vec3 p = vertex(m, v);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    cells.emplace_back(key_of(cell_of(p.x, 0), cell_of(p.y, 1), cell_of(p.z, 2)), v);
  }
  std::sort(cells.begin(), cells.end());
  size_t cap = 16;
  while (cap < 2 * cells.size()) cap <<= 1;
  std::vector<uint64_t> tkey(cap, ~0ull);
  std::vector<uint32_t> tbeg(cap, 0), tend(cap, 0);
  size_t unique_cells = 0;
  for (size_t i = 0; i < cells.size();) {
    size_t j = i;
    while (j < cells.size() && cells[j].first == cells[i].first) ++j;
    size_t s = mix(cells[i].first) & (cap - 1);
    while (tkey[s] != ~0ull) s = (s + 1) & (cap - 1);
    tkey[s] = cells[i].first;
    tbeg[s] = uint32_t(i);
    tend[s] = uint32_t(j);
    ++unique_cells;
    i = j;
  }
  auto lookup = [&](uint64_t k, uint32_t& b, uint32_t& e) {
    size_t s = mix(k) & (cap - 1);
    while (tkey[s] != ~0ull) {
      if (tkey[s] == k) {
        b = tbeg[s];
        e = tend[s];
        return true;
      }
      s = (s + 1) & (cap - 1);
    }
    return false;
  };

  const int slabs = std::max(1, std::min(thread_count(), int(faces.size() / 4096 + 1)));
  std::vector<std::vector<uint32_t>> found(static_cast<size_t>(slabs));
  parallel_slabs(faces.size(), slabs, [&](int s, size_t f0, size_t f1) {
    auto& out = found[size_t(s)];
    uint32_t own[8];
    for (size_t fi = f0; fi < f1; ++fi) {
      const BFace& f = faces[fi];
      const int n = f.nv();
      Vec3 p[4];
      double bl[3] = {INFINITY, INFINITY, INFINITY}, bh[3] = {-INFINITY, -INFINITY, -INFINITY};
      double lmax = 0;
      for (int i = 0; i < n; ++i) {
        p[i] = vertex(m, f.v[size_t(i)]);
        for (int a = 0; a < 3; ++a) bl[a] = std::min(bl[a], p[i][a]), bh[a] = std::max(bh[a], p[i][a]);
      }
      for (int i = 0; i < n; ++i) lmax = std::max(lmax, norm(p[(i + 1) % n] - p[i]));
      if (n == 4) lmax = std::max({lmax, norm(p[2] - p[0]), norm(p[3] - p[1])});
      if (!std::isfinite(lmax) || lmax <= 0) continue;
      const double tol = kRelTol * lmax;
      const int no = owner_vertices(m, f, own);
      auto test = [&](uint32_t v) {
        for (int i = 0; i < no; ++i)
          if (own[i] == v) return;
        const Vec3 q = vertex(m, v);
        for (int a = 0; a < 3; ++a)
          if (q[a] < bl[a] - tol || q[a] > bh[a] + tol) return;
        bool hit = on_triangle(q, p[0], p[1], p[2], tol);
        if (n == 4 && !hit)
          hit = on_triangle(q, p[0], p[2], p[3], tol) || on_triangle(q, p[0], p[1], p[3], tol) ||
                on_triangle(q, p[1], p[2], p[3], tol);
        if (hit) out.push_back(v);
      };
      int64_t c0[3], c1[3];
      double ncell = 1;
      for (int a = 0; a < 3; ++a) {
        c0[a] = cell_of(bl[a] - tol, a);
        c1[a] = cell_of(bh[a] + tol, a);
        ncell *= double(c1[a] - c0[a] + 1);
      }
      if (ncell > double(unique_cells)) {
        for (const auto& c : cells) test(c.second);
        continue;
      }
      for (int64_t k = c0[2]; k <= c1[2]; ++k)
        for (int64_t j = c0[1]; j <= c1[1]; ++j)
          for (int64_t i = c0[0]; i <= c1[0]; ++i) {
            uint32_t b, e;
            if (!lookup(key_of(i, j, k), b, e)) continue;
            for (uint32_t x = b; x < e; ++x) test(cells[x].second);
          }
    }
  });
  std::vector<uint32_t> all;
  for (auto& v : found) all.insert(all.end(), v.begin(), v.end());
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  res.count = all.size();
  for (size_t i = 0; i < all.size() && i < kMaxExamples; ++i) res.examples.push_back(all[i]);
  return res;
}

}  // namespace ivmesh::check_detail
