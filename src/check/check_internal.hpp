// Internals of the mesh checker shared by src/check/*.cpp (not a public interface).
//
// Face and duplicate matching never uses a map: rows (faces, elements, edges) are given by a key
// function that writes their sorted vertex ids; rows are bucketed by their smallest id with a
// counting sort, then each small bucket is sorted by the remaining ids (and the row id, so the
// order is deterministic). Equal keys end up adjacent ("runs").
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/error.hpp"
#include "core/mesh.hpp"
#include "core/parallel.hpp"
#include "core/vec3.hpp"
#include "core/volume.hpp"

namespace ivmesh::check_detail {

inline constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
inline constexpr size_t kMaxExamples = 10;

// Rows grouped by equal keys, runs in lexicographic key order, rows inside a run by increasing id.
// Kept lean (this is the checker's largest allocation: 12 bytes a tet face): one entry per row with
// the key's tail and the row id, whose top bit marks the first row of a run.
template <int W>
struct Grouping {
  struct Entry {
    std::array<uint32_t, W - 1> k;
    uint32_t row;
  };
  static constexpr uint32_t kStart = 0x80000000u;
  std::unique_ptr<Entry[]> e;
  size_t n = 0;
  uint32_t row(size_t i) const { return e[i].row & ~kStart; }
  // f(b, e) for each run [b, e), in order.
  template <class F>
  void for_each_run(F f) const {
    size_t b = 0;
    while (b < n) {
      size_t x = b + 1;
      while (x < n && !(e[x].row & kStart)) ++x;
      f(uint32_t(b), uint32_t(x));
      b = x;
    }
  }
};

// key(row, out) fills out[0..W) with the row's ids sorted ascending (out[0] < nbuckets) and returns
// false to leave the row out. A parallel, stable counting sort by out[0] (per-slab bucket offsets,
// merged in slab order), then a sort of each bucket by the remaining ids (ties keep row order):
// the result is the same for any thread count.
template <int W, class KeyFn>
Grouping<W> group_rows(size_t n, uint32_t nbuckets, KeyFn key) {
  static_assert(W >= 2);
  using Entry = typename Grouping<W>::Entry;
  if (n >= size_t(Grouping<W>::kStart)) throw resource_error("check: too many faces/elements for 31-bit row ids");
  const size_t nb = nbuckets;
  const int slabs = int(std::max<size_t>(1, std::min<size_t>({size_t(thread_count()), 8, n / 65536 + 1})));
  // counts[s * (nb + 1) + b]: rows of slab s in bucket b, turned into that slab's write offsets.
  std::vector<uint32_t> counts(size_t(slabs) * (nb + 1), 0);
  parallel_slabs(n, slabs, [&](int s, size_t r0, size_t r1) {
    uint32_t* c = &counts[size_t(s) * (nb + 1)];
    std::array<uint32_t, W> k{};
    for (size_t r = r0; r < r1; ++r)
      if (key(uint32_t(r), k.data())) ++c[k[0]];
  });
  std::vector<uint32_t> start(nb + 1, 0);
  {
    uint32_t total = 0;
    for (size_t b = 0; b < nb; ++b) {
      start[b] = total;
      for (int s = 0; s < slabs; ++s) {
        uint32_t& c = counts[size_t(s) * (nb + 1) + b];
        const uint32_t here = c;
        c = total;
        total += here;
      }
    }
    start[nb] = total;
  }
  Grouping<W> g;
  g.n = start[nb];
  g.e.reset(new Entry[g.n]);  // left uninitialized: every entry is written below
  Entry* entries = g.e.get();
  parallel_slabs(n, slabs, [&](int s, size_t r0, size_t r1) {
    uint32_t* c = &counts[size_t(s) * (nb + 1)];
    std::array<uint32_t, W> k{};
    for (size_t r = r0; r < r1; ++r)
      if (key(uint32_t(r), k.data())) {
        Entry& en = entries[c[k[0]]++];
        for (int i = 1; i < W; ++i) en.k[size_t(i - 1)] = k[size_t(i)];
        en.row = uint32_t(r);
      }
  });
  counts.clear();
  counts.shrink_to_fit();
  const int bslabs = std::max(1, std::min(thread_count(), int(nb / 1024 + 1)));
  parallel_slabs(nb, bslabs, [&](int, size_t b0, size_t b1) {
    for (size_t b = b0; b < b1; ++b) {
      const uint32_t s = start[b], e = start[b + 1];
      if (s == e) continue;
      Entry* first = entries + s;
      const uint32_t len = e - s;
      if (len > 32) {
        std::stable_sort(first, first + len, [](const Entry& x, const Entry& y) { return x.k < y.k; });
      } else {  // stable insertion sort
        for (uint32_t i = 1; i < len; ++i) {
          const Entry x = first[i];
          uint32_t j = i;
          while (j > 0 && x.k < first[j - 1].k) {
            first[j] = first[j - 1];
            --j;
          }
          first[j] = x;
        }
      }
      first[0].row |= Grouping<W>::kStart;
      for (uint32_t i = 1; i < len; ++i)
        if (first[i].k != first[i - 1].k) first[i].row |= Grouping<W>::kStart;
    }
  });
  return g;
}

template <int W>
inline void sort_small(uint32_t* v) {
  std::sort(v, v + W);
}
inline void sort3(uint32_t* v) {
  if (v[0] > v[1]) std::swap(v[0], v[1]);
  if (v[1] > v[2]) std::swap(v[1], v[2]);
  if (v[0] > v[1]) std::swap(v[0], v[1]);
}

// Outward faces of a positive tet (local vertex ids) and of a VTK hexahedron.
inline constexpr int kTetFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
inline constexpr int kHexFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                        {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

// One face of the computed boundary surface: 3 or 4 vertex ids in outward order (v[3] == kNone for
// a triangle), and the element (or, for a surface-only mesh, the stored face) it comes from.
struct BFace {
  std::array<uint32_t, 4> v{kNone, kNone, kNone, kNone};
  uint8_t owner_kind = 0;  // 0 tet, 1 hex, 2 stored tri, 3 stored quad
  uint32_t owner = 0;
  int nv() const { return v[3] == kNone ? 3 : 4; }
};

struct TopologyResult {
  size_t nonconforming_faces = 0;  // total of the three below
  size_t shared_3plus = 0, same_side = 0, quad_vs_tris = 0;
  size_t duplicate_elements = 0;
  size_t unused_vertices = 0;
  nlohmann::json examples = nlohmann::json::object();
  std::vector<BFace> boundary;  // computed boundary (or the stored faces of a surface-only mesh)
};

// Vertex ids of an owner (element or stored face), for "is p a vertex of this element".
inline int owner_vertices(const Mesh& m, const BFace& f, uint32_t* out) {
  switch (f.owner_kind) {
    case 0:
      for (int i = 0; i < 4; ++i) out[i] = m.tets[4 * size_t(f.owner) + size_t(i)];
      return 4;
    case 1:
      for (int i = 0; i < 8; ++i) out[i] = m.hexes[8 * size_t(f.owner) + size_t(i)];
      return 8;
    default:
      for (int i = 0; i < f.nv(); ++i) out[i] = f.v[size_t(i)];
      return f.nv();
  }
}

inline Vec3 vertex(const Mesh& m, uint32_t i) { return {m.x[i], m.y[i], m.z[i]}; }

// Appends up to kMaxExamples ids to examples[name].
inline void add_examples(nlohmann::json& ex, const char* name, const std::vector<uint64_t>& ids) {
  if (ids.empty()) return;
  auto& a = ex[name];
  if (!a.is_array()) a = nlohmann::json::array();
  for (uint64_t id : ids) {
    if (a.size() >= kMaxExamples) break;
    a.push_back(id);
  }
}

TopologyResult analyze_topology(const Mesh& mesh);

struct HangingResult {
  size_t count = 0;
  std::vector<uint64_t> examples;
};
// Vertices lying in the interior of an edge or face of the boundary faces (faces used once) of an
// element they are not a vertex of.
HangingResult find_hanging_nodes(const Mesh& mesh, const std::vector<BFace>& faces);

struct BoundaryResult {
  nlohmann::json json;
  bool closed = true, manifold = true, oriented = true;
  size_t folds = 0;
  bool stored_match = true;  // stored boundary faces equal the computed ones (true when none stored)
  bool stored_present = false;
  size_t stored_flipped = 0;
  double enclosed_volume = 0;  // divergence-theorem volume (for surface-only meshes)
  std::vector<int32_t> face_tag;  // tag per computed boundary face (0 when unknown)
};
// use_stored false: the faces are some other surface (a region's boundary), so the mesh's stored
// faces are neither matched nor used for tags. In labels mode only the stored triangles with label
// pair (0, B) belong to the boundary; the others are interior interfaces (check/regions.cpp).
BoundaryResult analyze_boundary(const Mesh& mesh, const std::vector<BFace>& faces, bool surface_only,
                                bool use_stored = true);

// Labels / multi-region meshes (check/regions.cpp): the per-region and per-interface JSON, the
// crack test and the stored interface triangles against the computed interfaces.
struct RegionsResult {
  nlohmann::json regions = nlohmann::json::array(), interfaces = nlohmann::json::array();
  nlohmann::json interface_check;
  size_t cracked_faces = 0;
  bool stored_present = false, stored_match = true;
  size_t stored_flipped = 0;
  nlohmann::json examples = nlohmann::json::object();
};
// True when the mesh has label pairs or more than one tet region value.
bool has_regions(const Mesh& mesh);
RegionsResult analyze_regions(const Mesh& mesh, const std::vector<BFace>& union_boundary);

struct ElementResult {
  size_t inverted = 0, zero_volume = 0, nonfinite_vertices = 0;
  double volume = 0;
  nlohmann::json quality, histograms;
  nlohmann::json examples = nlohmann::json::object();
};
// Per-element metrics, orientation and volume, in parallel over fixed-size chunks (reduced in
// chunk order, so the result does not depend on the thread count).
ElementResult analyze_elements(const Mesh& mesh);

// iso_distance_vox (see checker.hpp).
nlohmann::json iso_distance(const Mesh& mesh, const std::vector<BFace>& faces,
                            const std::vector<int32_t>& face_tag, const Volume& volume, double iso1,
                            std::optional<double> iso2);

}  // namespace ivmesh::check_detail
