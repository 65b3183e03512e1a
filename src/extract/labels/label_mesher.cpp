#include "extract/labels/label_mesher.hpp"

#include <algorithm>
#include <chrono>

#include "core/hash_map.hpp"
#include "core/vec3.hpp"
#include "extract/labels/coarse_cell.hpp"
#include "extract/labels/kuhn_cut.hpp"
#include "extract/labels/label_octree.hpp"
#include "core/stopwatch.hpp"

namespace ivmesh {

namespace {

using P3 = std::array<int64_t, 3>;

int offset_code(const P3& d) { return int(d[0] + 2 * d[1] + 4 * d[2]); }

// Whether b − a is in {0, 1}³: a Kuhn edge's offset from its lower end.
bool kuhn_offset(const P3& b, const P3& a) {
  for (int k = 0; k < 3; ++k)
    if (b[size_t(k)] - a[size_t(k)] < 0 || b[size_t(k)] - a[size_t(k)] > 1) return false;
  return true;
}

struct Interface {
  std::array<uint32_t, 3> v;
  uint16_t a, b;
};

class Emitter {
 public:
  Emitter(const LabelVolume& v, const LabelOctree& t) : v_(v), t_(t), ids_(1024), coarse_edges_(16) {}

  void run();
  Mesh take(LabelMeshStats* stats);

 private:
  uint64_t sample_index(const P3& p) const { return uint64_t(v_.index(p[0], p[1], p[2])); }
  uint32_t keyed(uint64_t key, double x, double y, double z) {
    const auto r = ids_.insert(key, uint32_t(m_.x.size()));
    if (r.second) m_.add_vertex(x, y, z);
    return r.first;
  }
  uint32_t sample(const P3& p) { return keyed(sample_index(p) * 128, double(p[0]), double(p[1]), double(p[2])); }
  double signed_volume(const std::array<uint32_t, 4>& t) const;
  void tet(std::array<uint32_t, 4> t, uint16_t label, bool at_box);
  void box_faces(const std::array<uint32_t, 4>& t, uint16_t label);
  void interface(std::array<uint32_t, 3> f, uint16_t owner, uint16_t other);

  void coarse_cell(int l, const P3& c, uint16_t label);
  void voxel_cell(const P3& c, uint16_t label);
  void split_tet(const std::array<P3, 4>& q, bool at_box);
  uint32_t split_vertex(const SplitPoint& p, const std::array<P3, 4>& q, const Pos3& at);
  std::array<uint32_t, 3> outward_face(uint32_t a, uint32_t b, uint32_t c, uint32_t d) const;
  bool touches_box(const P3& lo, int64_t size) const {
    for (int a = 0; a < 3; ++a)
      if (lo[size_t(a)] == 0 || lo[size_t(a)] + size >= v_.dims[size_t(a)] - 1) return true;
    return false;
  }

  const LabelVolume& v_;
  const LabelOctree& t_;
  Mesh m_;
  HashMap64 ids_;
  std::vector<Interface> faces_;
  HashMap64 coarse_edges_;  // cut points on edges that are no Kuhn edge (two-label cells)
  double mixed_cells_ = 0, split_tets_ = 0, coned_tets_ = 0, two_label_cells_ = 0;
};

double Emitter::signed_volume(const std::array<uint32_t, 4>& t) const {
  const auto p = [&](int i) { return Vec3{m_.x[t[size_t(i)]], m_.y[t[size_t(i)]], m_.z[t[size_t(i)]]}; };
  return orient6(p(0), p(1), p(2), p(3));
}

void Emitter::tet(std::array<uint32_t, 4> t, uint16_t label, bool at_box) {
  if (signed_volume(t) < 0) std::swap(t[2], t[3]);
  m_.tets.insert(m_.tets.end(), t.begin(), t.end());
  m_.tet_region.push_back(int32_t(label));
  if (at_box) box_faces(t, label);
}

// Outward faces of a positive tet that lie in a plane of the volume's box: the region meets the
// edge of the volume there (pair label, 0).
void Emitter::box_faces(const std::array<uint32_t, 4>& t, uint16_t label) {
  static const int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  for (const auto& f : kFace) {
    const std::array<uint32_t, 3> v{t[size_t(f[0])], t[size_t(f[1])], t[size_t(f[2])]};
    for (int a = 0; a < 3; ++a) {
      const auto& c = a == 0 ? m_.x : a == 1 ? m_.y : m_.z;
      const double x = c[v[0]];
      if (x != c[v[1]] || x != c[v[2]]) continue;
      if (x == 0 || x == double(v_.dims[size_t(a)] - 1)) interface(v, label, 0);
    }
  }
}

// An interface face oriented outward from `owner`'s tet; stored outward from the smaller nonzero
// label of the pair (mesh.hpp's convention).
void Emitter::interface(std::array<uint32_t, 3> f, uint16_t owner, uint16_t other) {
  const uint16_t a = std::min(owner, other), b = std::max(owner, other);
  const uint16_t from = a == 0 ? b : a;
  if (from != owner) std::swap(f[1], f[2]);
  faces_.push_back({f, a, b});
}

// A coarse leaf's tets (coarse_cell.hpp): a uniform cell's as they are, a two-label cell's (--tol)
// cut like mixed Kuhn tets.
void Emitter::coarse_cell(int l, const P3& c, uint16_t label) {
  const int64_t s = int64_t(1) << l;
  const bool at_box = touches_box({c[0] * s, c[1] * s, c[2] * s}, s);
  if (label == kLabelMixed) {
    ++two_label_cells_;
    for_each_coarse_tet(&t_, l, c, [&](const CellTet& q) { split_tet(q, at_box); });
    return;
  }
  sample({c[0] * s + s / 2, c[1] * s + s / 2, c[2] * s + s / 2});  // the centre first, as ever
  for_each_coarse_tet(&t_, l, c, [&](const CellTet& q) { tet({sample(q[0]), sample(q[1]), sample(q[2]), sample(q[3])}, label, at_box); });
}

// The six Kuhn tets of voxel cell c (kuhn_cut.hpp).
void Emitter::voxel_cell(const P3& c, uint16_t label) {
  const bool at_box = touches_box(c, 1);
  if (label == kLabelMixed) ++mixed_cells_;
  for (const auto& q : kuhn_tets(c)) {
    if (label != kLabelMixed) {
      tet({sample(q[0]), sample(q[1]), sample(q[2]), sample(q[3])}, label, at_box);
    } else {
      split_tet(q, at_box);
    }
  }
}

// A mixed Kuhn tet (or a two-label cell's tet): cut_kuhn_tet's pieces as mesh tets, and the faces between pieces of
// different labels (label-0 pieces included, then dropped) as interfaces. Vertices are made only
// for points that a kept piece uses.
void Emitter::split_tet(const std::array<P3, 4>& q, bool at_box) {
  const PlacedCut cut = cut_kuhn_tet(v_, q);
  const KuhnSplit& s = cut.split;
  const auto& lab = cut.label;
  if (s.pieces.size() == 1) {
    if (lab[0] != 0) tet({sample(q[0]), sample(q[1]), sample(q[2]), sample(q[3])}, lab[0], at_box);
    return;
  }
  ++split_tets_;
  coned_tets_ += cut.coned;
  const auto& pos = cut.pos;
  std::array<uint32_t, 16> id;
  id.fill(~0u);
  const auto vertex = [&](uint8_t i) {
    if (id[i] == ~0u) id[i] = split_vertex(s.points[i], q, pos[i]);
    return id[i];
  };
  // Faces shared by two pieces, found through their sorted local point triples (points < 16).
  std::array<uint16_t, 96> seen_key;
  std::array<uint8_t, 96> seen_piece;
  size_t ns = 0;
  static const int kFace[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  for (size_t i = 0; i < s.pieces.size(); ++i) {
    const auto& pi = s.pieces[i];
    for (const auto& fi : kFace) {
      std::array<uint8_t, 3> f{pi.p[size_t(fi[0])], pi.p[size_t(fi[1])], pi.p[size_t(fi[2])]};
      std::sort(f.begin(), f.end());
      const uint16_t k = uint16_t(f[0] * 256 + f[1] * 16 + f[2]);
      const size_t at = size_t(std::find(seen_key.begin(), seen_key.begin() + ns, k) - seen_key.begin());
      if (at == ns) {
        seen_key[ns] = k, seen_piece[ns++] = uint8_t(i);
        continue;
      }
      const auto& pj = s.pieces[seen_piece[at]];
      if (pj.label == pi.label) continue;
      const uint16_t lo = std::min(pi.label, pj.label), hi = std::max(pi.label, pj.label);
      const auto& owner = (lo == 0 ? hi : lo) == pi.label ? pi : pj;
      const uint16_t other = owner.label == pi.label ? pj.label : pi.label;
      uint8_t rest = owner.p[0];
      for (uint8_t x : owner.p)
        if (x != f[0] && x != f[1] && x != f[2]) rest = x;
      interface(outward_face(vertex(f[0]), vertex(f[1]), vertex(f[2]), vertex(rest)), owner.label, other);
    }
  }
  for (const auto& pc : s.pieces)
    if (pc.label != 0) tet({vertex(pc.p[0]), vertex(pc.p[1]), vertex(pc.p[2]), vertex(pc.p[3])}, pc.label, at_box);
}

// The mesh vertex of a split point: corners are samples, edge points and face points are shared
// through their keys (the Kuhn simplex's lowest sample and the offsets of the others; an edge of a
// two-label cell that is no Kuhn edge by its two samples), the centre is the tet's own.
uint32_t Emitter::split_vertex(const SplitPoint& p, const std::array<P3, 4>& q, const Pos3& at) {
  if (p.kind == SplitPoint::corner) return sample(q[p.v[0]]);
  if (p.kind == SplitPoint::centre) return m_.add_vertex(at[0], at[1], at[2]);
  const int n = p.kind == SplitPoint::edge ? 2 : 3;
  std::array<P3, 3> f{};
  for (int i = 0; i < n; ++i) f[size_t(i)] = q[p.v[size_t(i)]];
  for (int i = 1; i < n; ++i)  // by sample index: a Kuhn simplex's corners in their chain order
    for (int j = i; j > 0 && sample_index(f[size_t(j)]) < sample_index(f[size_t(j - 1)]); --j) std::swap(f[size_t(j)], f[size_t(j - 1)]);
  if (n == 2 && !kuhn_offset(f[1], f[0])) {
    const uint64_t key = (sample_index(f[0]) << 32) | sample_index(f[1]);
    const auto r = coarse_edges_.insert(key, uint32_t(m_.x.size()));
    if (r.second) m_.add_vertex(at[0], at[1], at[2]);
    return r.first;
  }
  const auto code = [&](int i) { return uint64_t(offset_code({f[size_t(i)][0] - f[0][0], f[size_t(i)][1] - f[0][1], f[size_t(i)][2] - f[0][2]})); };
  const uint64_t key = sample_index(f[0]) * 128 + (n == 2 ? code(1) : 8 + 8 * code(1) + code(2));
  return keyed(key, at[0], at[1], at[2]);
}

// Face (a, b, c) of a tet with fourth vertex d, oriented away from d.
std::array<uint32_t, 3> Emitter::outward_face(uint32_t a, uint32_t b, uint32_t c, uint32_t d) const {
  return signed_volume({a, b, c, d}) > 0 ? std::array<uint32_t, 3>{a, c, b} : std::array<uint32_t, 3>{a, b, c};
}

void Emitter::run() {
  for (int l = t_.levels() - 1; l >= 1; --l) {
    const auto& n = t_.cells(l);
    for (int64_t k = 0; k < n[2]; ++k)
      for (int64_t j = 0; j < n[1]; ++j)
        for (int64_t i = 0; i < n[0]; ++i) {
          if (!t_.leaf(l, i, j, k)) continue;
          const uint16_t lab = t_.label(l, i, j, k);
          if (lab != 0 && lab != kLabelVoid) coarse_cell(l, {i, j, k}, lab);
        }
  }
  const auto& n = t_.cells(0);
  for (int64_t k = 0; k < n[2]; ++k)
    for (int64_t j = 0; j < n[1]; ++j)
      for (int64_t i = 0; i < n[0]; ++i) {
        if (!t_.leaf(0, i, j, k)) continue;
        const uint16_t lab = t_.label(0, i, j, k);
        if (lab != 0 && lab != kLabelVoid) voxel_cell({i, j, k}, lab);
      }
}

// Interface numbers in (A, B) order: tri_tag; the pairs: tri_labels.
Mesh Emitter::take(LabelMeshStats* stats) {
  std::vector<std::pair<uint16_t, uint16_t>> pairs;
  for (const auto& f : faces_) pairs.push_back({f.a, f.b});
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  for (const auto& f : faces_) {
    m_.tris.insert(m_.tris.end(), f.v.begin(), f.v.end());
    const auto it = std::lower_bound(pairs.begin(), pairs.end(), std::make_pair(f.a, f.b));
    m_.tri_tag.push_back(int32_t(it - pairs.begin()) + 1);
    m_.tri_labels.push_back(f.a), m_.tri_labels.push_back(f.b);
  }
  if (stats) {
    stats->counters["mixed_voxel_cells"] = mixed_cells_;
    stats->counters["split_kuhn_tets"] = split_tets_;
    if (two_label_cells_ > 0) stats->counters["two_label_cells"] = two_label_cells_;
    if (v_.moved_crossings()) stats->counters["coned_kuhn_tets"] = coned_tets_;
    stats->counters["interfaces"] = double(pairs.size());
    const auto leaves = t_.leaf_counts();
    for (size_t l = 1; l < leaves.size(); ++l)
      if (leaves[l]) stats->counters["leaves_level_" + std::to_string(l)] = double(leaves[l]);
  }
  return std::move(m_);
}

}  // namespace

Mesh mesh_labels(const LabelVolume& labels, LabelMeshStats* stats, const SelectionParams* limits) {
  auto t0 = std::chrono::steady_clock::now();
  const LabelOctree tree(labels, limits);
  if (stats) stats->octree_ms = ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  Emitter e(labels, tree);
  e.run();
  Mesh m = e.take(stats);
  if (stats) stats->extract_ms = ms_since(t0);
  return m;
}

}  // namespace ivmesh
