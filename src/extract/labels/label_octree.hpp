// The labels mesher's octree (issue 19): a cell is uniform when every sample of its closed cube has
// one label, and uniform cells are leaves at any level. With a tolerance (--tol), a cell whose
// samples carry exactly two labels is a leaf too when its children are all uniform or such leaves
// and its coarse cut passes flat_interface.hpp's test, before balancing and again, with its faces
// as the balanced neighbours split them, after (a cell that fails then is split and the tree
// rebalanced until every one passes). With component biases (component_bias.hpp), a component
// whose volume the two-label leaves change by more than 1% of its samples loses the leaves that
// change it most (keep_component_volumes), so it stays near the volume its bias was solved for. Every other cell with several labels is
// split to voxel cells (level 0). Leaves are then 2:1 balanced across faces and edges, all leaves alike (empty ones too),
// so that a leaf's faces and edges carry at most their midpoints and face centres, and those
// follow from the level-l cells' states alone (edge_split, face_split): the face rule's input.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "extract/labels/label_volume.hpp"
#include "octree/size_limits.hpp"

namespace ivmesh {

constexpr uint16_t kLabelVoid = 0xFFFE;   // a cell beyond the samples
constexpr uint16_t kLabelMixed = 0xFFFF;  // a cell whose samples carry several labels

class LabelOctree {
 public:
  // limits: the size options (--max-size, --refine, --size-field), or none; a uniform cell larger
  // than they allow is split like a mixed one.
  // limits->tol: the two-label cells' tolerance in voxels (0: none, interfaces at voxel cells).
  explicit LabelOctree(const LabelVolume& labels, const SelectionParams* limits = nullptr);

  int levels() const { return top_ + 1; }
  // Cells per axis at level l (level 0: one per voxel cell).
  const std::array<int64_t, 3>& cells(int l) const { return cells_[size_t(l)]; }
  bool inside(int l, int64_t i, int64_t j, int64_t k) const {
    const auto& c = cells_[size_t(l)];
    return i >= 0 && j >= 0 && k >= 0 && i < c[0] && j < c[1] && k < c[2];
  }
  // The cell's label: a label, kLabelVoid or kLabelMixed (a leaf at level ≥ 1 that is mixed is a
  // two-label cell: two_labels gives them).
  uint16_t label(int l, int64_t i, int64_t j, int64_t k) const;
  std::array<uint16_t, 2> two_labels(int l, int64_t i, int64_t j, int64_t k) const { return pair_[size_t(l)][at(l, i, j, k)]; }
  bool leaf(int l, int64_t i, int64_t j, int64_t k) const;
  bool internal(int l, int64_t i, int64_t j, int64_t k) const { return l > 0 && state(l, i, j, k) == kInternal; }

  // For a leaf at level l ≥ 1: whether the midpoint of its edge along `axis` at sides (sb, sc) of
  // the two other axes (in axis order) is a vertex of a finer leaf; whether its face normal to
  // `axis` at side s is split into four by finer leaves across it.
  bool edge_split(int l, const std::array<int64_t, 3>& c, int axis, int sb, int sc) const;
  bool face_split(int l, const std::array<int64_t, 3>& c, int axis, int s) const;

  // Leaves per level ≥ 1 (for reports; entry 0 stays 0).
  std::vector<size_t> leaf_counts() const;

 private:
  enum : uint8_t { kCovered = 0, kLeaf = 1, kInternal = 2 };
  size_t at(int l, int64_t i, int64_t j, int64_t k) const {
    const auto& c = cells_[size_t(l)];
    return size_t(i) + size_t(c[0]) * (size_t(j) + size_t(c[1]) * size_t(k));
  }
  uint8_t state(int l, int64_t i, int64_t j, int64_t k) const { return state_[size_t(l)][at(l, i, j, k)]; }
  uint16_t voxel_label(int64_t i, int64_t j, int64_t k) const;
  std::array<uint16_t, 2> voxel_pair(int64_t i, int64_t j, int64_t k) const;
  void build_labels();
  void build_pairs();
  bool flat(int l, int64_t i, int64_t j, int64_t k) const { return l >= 1 && l < int(flat_.size()) && !flat_[size_t(l)].empty() && flat_[size_t(l)][at(l, i, j, k)]; }
  void settle_flat_cells();
  void keep_component_volumes();
  void split_unflagged_leaves();
  void split_leaf(int l, const std::array<int64_t, 3>& c);
  // f(l, c, labels) for every two-label leaf.
  template <class F>
  void for_each_flat_leaf(F f) {
    for (int l = 1; l < int(flat_.size()); ++l) {
      const auto& n = cells_[size_t(l)];
      for (int64_t k = 0; k < n[2]; ++k)
        for (int64_t j = 0; j < n[1]; ++j)
          for (int64_t i = 0; i < n[0]; ++i)
            if (state(l, i, j, k) == kLeaf && flat(l, i, j, k)) f(l, std::array<int64_t, 3>{i, j, k}, pair_[size_t(l)][at(l, i, j, k)]);
    }
  }
  uint32_t component_of(int l, const std::array<int64_t, 3>& c, uint16_t label) const;
  uint32_t split_signature(int l, const std::array<int64_t, 3>& c) const;
  void choose_leaves(const SizeLimits* limits);
  bool splits(const SizeLimits* limits, int l, int64_t i, int64_t j, int64_t k) const;
  void balance();
  void balance_neighbour(int l, const std::array<int64_t, 3>& n);
  void split_towards(int m, std::array<int64_t, 3> cell, int down_to);

  const LabelVolume* v_;
  int top_ = 0;
  std::vector<std::array<int64_t, 3>> cells_;
  std::vector<std::vector<uint16_t>> label_;  // levels ≥ 1 (index 0 unused)
  std::vector<std::vector<uint8_t>> state_;   // levels ≥ 1 (level-0 leaves: children of internal cells)
  double tol_ = 0, min_size_ = 0;
  bool two_label_cells() const { return tol_ > 0 || min_size_ > 0; }
  // The cut distance a level-l two-label cell may keep: --tol, or any at most --min-size voxels
  // (as the other modes' below_min: there only the topology tests decide).
  double cell_tol(int l) const { return double(int64_t(1) << l) <= min_size_ ? HUGE_VAL : tol_; }
  // Levels 1..kMaxFlatLevel with a tolerance: each cell's labels when it has at most two
  // ({x, x}: uniform; kLabelMixed: more, or void), and whether it is a two-label leaf candidate.
  std::vector<std::vector<std::array<uint16_t, 2>>> pair_;
  std::vector<std::vector<uint8_t>> flat_;
  std::vector<std::vector<uint32_t>> passed_;  // the split_signature a candidate last passed with
};

}  // namespace ivmesh
