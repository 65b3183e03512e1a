// The leaf cells of the (padded) voxel grid after leaf selection and topology subdivision (paper
// §4.1 Fig. 5, §5, §6). Leaves sit at any level: coarse leaves above the voxel (merged octree
// cells, aligned on the volume's cells: a level-m leaf covers volume cells [a·2^m, (a+1)·2^m) per
// axis, so its lattice corner is (a·2^m + 1)·kVoxel), voxel cells, and sub-voxel cells below them.
// Every voxel cell of the extended grid stores the level of the leaf that holds it (or "split"),
// so a point is located by one byte read, plus a few hash probes below the voxel. Leaves are 2:1
// balanced across faces and edges.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/hash_map.hpp"
#include "octree/lattice.hpp"
#include "octree/point_states.hpp"
#include "octree/sampler.hpp"

namespace ivmesh {

// The boundary of one leaf at half its size: corners, midpoints of split edges, centres of split
// faces, the minimal edges between them and the minimal faces they bound (DESIGN §4: minimal edges
// and faces).
struct LeafBoundary {
  int npoints = 0;
  std::array<LPoint, 26> point{};
  std::array<uint8_t, 26> state{};
  int nedges = 0;
  std::array<std::array<uint8_t, 2>, 48> edge{};  // point indices
  int nfaces = 0;
  std::array<std::array<uint8_t, 8>, 24> face{};  // cycles of point indices
  std::array<uint8_t, 24> face_len{};
  std::array<uint8_t, 24> face_edge_count{};
  std::array<std::array<uint8_t, 8>, 24> face_edges{};  // edge indices around each face
};

class LeafSet {
 public:
  // Builds the voxel leaves of the extended grid and, when `subdivide`, splits ambiguous cells and
  // cells holding both surfaces until every leaf is manifold (throws resource Error past kDepth).
  // At most max_splits split cells (0: one per kVoxelsPerSplit voxel cells, at least
  // kMinSplitBudget), else an input Error: a field whose subdivision explodes (thin interval
  // shells over noise, an interval over label values) gets a clear refusal in seconds instead of
  // minutes of work and tens of millions of tets. The time is bounded too: a round whose splits
  // would pass the budget refuses before making them, and the leaf tests of all rounds together
  // may not pass kTestsPerSplit per budgeted split (each split is retested with its neighbours).
  // The real volumes need at most 0.0065 split cells per voxel (CT head interval −500.5..300.5).
  // `coarse`: the leaf level (≥ kDepth) of every extended voxel cell from leaf selection
  // (leaf_selection.hpp; moved from), 2:1 balanced here before the subdivision; null: every voxel
  // cell a leaf.
  // `initial`: the point states to start from (the hexes' well-composed repair); null: the
  // sampler's. The tie-breaks add to them; states() is the result.
  LeafSet(const FieldSampler& sampler, bool subdivide, size_t max_splits = 0,
          std::vector<uint8_t>* coarse = nullptr, const PointStates* initial = nullptr);
  static constexpr size_t kVoxelsPerSplit = 16, kMinSplitBudget = 200000, kTestsPerSplit = 16;
  // voxel_level() of a voxel cell split below the voxel.
  static constexpr uint8_t kSplitVoxel = kDepth - 1;

  const FieldSampler& sampler() const { return s_; }
  // The point states every later stage reads: the sampler's with the tie-break overrides.
  const PointStates& states() const { return states_; }
  int64_t cells(int a) const { return nc_[a]; }

  // The leaf containing the doubled-lattice point q (odd coordinates lie strictly inside a leaf);
  // an invalid Leaf outside the grid.
  Leaf locate(int64_t qx, int64_t qy, int64_t qz) const;
  bool is_split(const Leaf& l) const;
  bool voxel_split(int64_t i, int64_t j, int64_t k) const { return voxel_level_[vindex(i, j, k)] < kDepth; }
  // The level of the leaf holding voxel cell (i, j, k): kDepth for a voxel leaf, above for a coarse
  // leaf, kSplitVoxel when the cell is split.
  uint8_t voxel_level(int64_t i, int64_t j, int64_t k) const { return voxel_level_[vindex(i, j, k)]; }
  uint8_t voxel_level_at(size_t cell_index) const { return voxel_level_[cell_index]; }  // i + nx·(j + ny·k)
  bool has_coarse() const { return coarse_leaves_ > 0; }
  size_t coarse_leaves() const { return coarse_leaves_; }
  // The coarse leaf (level above kDepth) holding voxel cell (i, j, k) at level `level`.
  Leaf coarse_leaf(int64_t i, int64_t j, int64_t k, int level) const;
  // Sub-voxel splits (what the budget counts).
  size_t split_count() const { return split_list_.size(); }
  const std::vector<Leaf>& splits() const { return split_list_; }
  size_t tie_breaks() const { return tie_breaks_; }
  // The leaf across face (axis, side ±1) of l, located at the face centre.
  Leaf face_neighbour(const Leaf& l, int axis, int side) const;
  // The leaves around the edge from p along axis with length len, in the order of the quadrants
  // (−,−) (+,−) (+,+) (−,+) of the two other axes (b, c) = (axis+1, axis+2): counter-clockwise
  // about +axis.
  std::array<Leaf, 4> ring(const LPoint& p, int axis, int32_t len) const;
  // Whether the edge is split by a smaller leaf touching it.
  bool edge_split(const LPoint& p, int axis, int32_t len) const;

  LeafBoundary boundary(const Leaf& l) const;
  // In-corner count of a leaf: 8 interior, 0 empty, else boundary.
  int in_corners(const Leaf& l) const;

  // All leaves in the canonical order: voxel cells z, y, x (a coarse leaf at its lowest voxel
  // cell); split cells by depth-first child order.
  template <class F>
  void for_each_leaf(F&& f) const;
  template <class F>
  void for_each_leaf_in_voxel(int64_t i, int64_t j, int64_t k, F&& f) const;
  // The leaves that voxel cell (i, j, k) starts in the canonical order: its own (or its split
  // cells), the coarse leaf whose lowest voxel cell it is, or none.
  template <class F>
  void for_each_leaf_at_voxel(int64_t i, int64_t j, int64_t k, F&& f) const;

 private:
  size_t vindex(int64_t i, int64_t j, int64_t k) const { return size_t(i + nc_[0] * (j + nc_[1] * k)); }
  // `made` (optional): where to list the leaves the split makes, its own children and its cascade's.
  void split(const Leaf& l, std::vector<Leaf>& touched, std::vector<Leaf>* made = nullptr);
  void set_level(const Leaf& l, uint8_t level);  // every voxel cell of coarse or voxel leaf l
  std::vector<Leaf> balance_coarse();  // the coarse leaves it leaves, in the canonical order
  bool coarse_unbalanced(const Leaf& l) const;
  std::vector<Leaf> voxel_candidates() const;
  [[noreturn]] void refuse_subdivision() const;  // the budget's input Error  // voxel leaves with corners in and out (or on both surfaces)
  void tie_break(const Leaf& finest, std::vector<Leaf>& touched);
  static constexpr size_t kMaxTieBreaks = 1000000;  // a bound, not a budget: the rounds terminate
  size_t tie_breaks_ = 0;
  size_t max_splits_ = 0;
  bool needs_split(const Leaf& l) const;
  template <class F>
  void visit(const Leaf& l, F& f) const;

  const FieldSampler& s_;
  PointStates states_;
  int64_t nc_[3];
  std::vector<uint8_t> voxel_level_;
  size_t coarse_leaves_ = 0;
  HashMap64 split_sub_;      // keys of split cells below the voxel level
  std::vector<Leaf> split_list_;
};

template <class F>
void LeafSet::visit(const Leaf& l, F& f) const {
  if (!is_split(l)) {
    f(l);
    return;
  }
  const int32_t h = l.size() / 2;
  for (int c = 0; c < 8; ++c)
    visit(Leaf{l.x + ((c & 1) ? h : 0), l.y + ((c & 2) ? h : 0), l.z + ((c & 4) ? h : 0), l.level - 1}, f);
}

template <class F>
void LeafSet::for_each_leaf_in_voxel(int64_t i, int64_t j, int64_t k, F&& f) const {
  visit(Leaf{int32_t(i * kVoxel), int32_t(j * kVoxel), int32_t(k * kVoxel), kDepth}, f);
}

template <class F>
void LeafSet::for_each_leaf_at_voxel(int64_t i, int64_t j, int64_t k, F&& f) const {
  const int lv = voxel_level_[vindex(i, j, k)];
  if (lv <= kDepth) return for_each_leaf_in_voxel(i, j, k, f);
  const int64_t mask = (int64_t(1) << (lv - kDepth)) - 1;
  if (((i - 1) & mask) == 0 && ((j - 1) & mask) == 0 && ((k - 1) & mask) == 0) f(coarse_leaf(i, j, k, lv));
}

// As for_each_leaf_at_voxel over every voxel cell, but a row steps over a coarse leaf's cells at
// once (an adaptive grid is mostly coarse leaves; one call per voxel cell was most of the leaf
// set's build time).
template <class F>
void LeafSet::for_each_leaf(F&& f) const {
  for (int64_t k = 0; k < nc_[2]; ++k)
    for (int64_t j = 0; j < nc_[1]; ++j) {
      const uint8_t* row = &voxel_level_[vindex(0, j, k)];
      for (int64_t i = 0; i < nc_[0];) {
        const int lv = row[i];
        if (lv <= kDepth) {
          for_each_leaf_in_voxel(i, j, k, f);
          ++i;
          continue;
        }
        const int64_t mask = (int64_t(1) << (lv - kDepth)) - 1;
        const int64_t i0 = ((i - 1) & ~mask) + 1;  // the leaf's first voxel cell along x
        if (i == i0 && ((j - 1) & mask) == 0 && ((k - 1) & mask) == 0) f(coarse_leaf(i, j, k, lv));
        i = i0 + mask + 1;
      }
    }
}

}  // namespace ivmesh
