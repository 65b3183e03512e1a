#include "extract/labels/label_octree.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "extract/labels/flat_interface.hpp"

namespace ivmesh {

namespace {

uint16_t combine(uint16_t a, uint16_t b) {
  if (a == b) return a;
  return kLabelMixed;
}

// Two-label cells are leaves up to cells of 16 voxels (their test reads every sample).
constexpr int kMaxFlatLevel = 4;
using Pair = std::array<uint16_t, 2>;
constexpr Pair kNoPair{kLabelMixed, kLabelMixed};

bool valid(uint16_t x) { return x != kLabelMixed && x != kLabelVoid; }

// The labels of both (at most two, ascending; {x, x} for one), or kNoPair.
Pair unite(Pair p, const Pair& q) {
  if (!valid(p[0]) || !valid(q[0])) return kNoPair;
  for (uint16_t x : q) {
    if (x == p[0] || x == p[1]) continue;
    if (p[0] != p[1]) return kNoPair;
    p = {std::min(p[0], x), std::max(p[0], x)};
  }
  return p;
}

}  // namespace

LabelOctree::LabelOctree(const LabelVolume& labels, const SelectionParams* limits) : v_(&labels) {
  std::array<int64_t, 3> c{};
  for (int a = 0; a < 3; ++a) c[size_t(a)] = std::max<int64_t>(labels.dims[size_t(a)] - 1, 1);
  cells_.push_back(c);
  while (c[0] > 1 || c[1] > 1 || c[2] > 1 || cells_.size() < 2) {  // at least one level above voxels
    for (auto& n : c) n = (n + 1) / 2;
    cells_.push_back(c);
  }
  top_ = int(cells_.size()) - 1;
  label_.resize(cells_.size());
  state_.resize(cells_.size());
  build_labels();
  tol_ = limits ? limits->tol : 0;
  min_size_ = limits ? limits->min_size : 0;
  if (two_label_cells()) build_pairs();
  if (limits && limits->sized()) {
    check_size_field(*limits, labels.dims);
    choose_leaves(std::make_unique<SizeLimits>(*limits, cells_[0], top_).get());
  } else {
    choose_leaves(nullptr);
  }
  balance();
  if (two_label_cells()) settle_flat_cells(), keep_component_volumes();
}

uint16_t LabelOctree::voxel_label(int64_t i, int64_t j, int64_t k) const {
  const auto& d = v_->dims;
  if (i + 1 >= d[0] || j + 1 >= d[1] || k + 1 >= d[2]) return kLabelVoid;
  const uint16_t l0 = v_->at(i, j, k);
  for (int c = 1; c < 8; ++c)
    if (v_->at(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)) != l0) return kLabelMixed;
  return l0;
}

std::array<uint16_t, 2> LabelOctree::voxel_pair(int64_t i, int64_t j, int64_t k) const {
  const uint16_t x = voxel_label(i, j, k);
  if (x != kLabelMixed) return valid(x) ? Pair{x, x} : kNoPair;
  Pair p{v_->at(i, j, k), v_->at(i, j, k)};
  for (int c = 1; c < 8; ++c) {
    const uint16_t y = v_->at(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
    p = unite(p, {y, y});
  }
  return p;
}

uint16_t LabelOctree::label(int l, int64_t i, int64_t j, int64_t k) const {
  if (l == 0) return voxel_label(i, j, k);
  return label_[size_t(l)][at(l, i, j, k)];
}

bool LabelOctree::leaf(int l, int64_t i, int64_t j, int64_t k) const {
  if (l == 0) return l < top_ && state(1, i / 2, j / 2, k / 2) == kInternal;
  return state(l, i, j, k) == kLeaf;
}

// Bottom-up: a parent is uniform when its children are all void or all one label.
void LabelOctree::build_labels() {
  for (int l = 1; l <= top_; ++l) {
    const auto& c = cells_[size_t(l)];
    auto& lab = label_[size_t(l)];
    lab.assign(size_t(c[0] * c[1] * c[2]), kLabelVoid);
    for (int64_t k = 0; k < c[2]; ++k)
      for (int64_t j = 0; j < c[1]; ++j)
        for (int64_t i = 0; i < c[0]; ++i) {
          uint16_t r = 0;
          bool first = true;
          for (int ch = 0; ch < 8; ++ch) {
            const int64_t ci = 2 * i + (ch & 1), cj = 2 * j + ((ch >> 1) & 1), ck = 2 * k + ((ch >> 2) & 1);
            const uint16_t x = inside(l - 1, ci, cj, ck) ? label(l - 1, ci, cj, ck) : kLabelVoid;
            r = first ? x : combine(r, x);
            first = false;
          }
          lab[at(l, i, j, k)] = r;
        }
  }
}

// Bottom-up to kMaxFlatLevel: each cell's label pair, and the two-label cells that may be leaves
// (every child uniform or such a cell; flat_interface.hpp's test with unsplit faces).
void LabelOctree::build_pairs() {
  const int top = std::min(top_, kMaxFlatLevel);
  pair_.resize(size_t(top) + 1);
  flat_.resize(size_t(top) + 1);
  passed_.resize(size_t(top) + 1);
  for (int l = 1; l <= top; ++l) {
    const auto& c = cells_[size_t(l)];
    pair_[size_t(l)].assign(size_t(c[0] * c[1] * c[2]), kNoPair);
    flat_[size_t(l)].assign(size_t(c[0] * c[1] * c[2]), 0);
    passed_[size_t(l)].assign(size_t(c[0] * c[1] * c[2]), 0);  // unsplit faces: signature 0
    for (int64_t k = 0; k < c[2]; ++k)
      for (int64_t j = 0; j < c[1]; ++j)
        for (int64_t i = 0; i < c[0]; ++i) {
          const uint16_t x = label(l, i, j, k);
          if (x != kLabelMixed) {  // uniform or void: no candidate
            pair_[size_t(l)][at(l, i, j, k)] = valid(x) ? Pair{x, x} : kNoPair;
            continue;
          }
          Pair p{0, 0};
          bool children_fit = true;
          for (int ch = 0; ch < 8; ++ch) {
            const int64_t ci = 2 * i + (ch & 1), cj = 2 * j + ((ch >> 1) & 1), ck = 2 * k + ((ch >> 2) & 1);
            const Pair q = !inside(l - 1, ci, cj, ck) ? kNoPair : l == 1 ? voxel_pair(ci, cj, ck) : pair_[size_t(l - 1)][at(l - 1, ci, cj, ck)];
            p = ch == 0 ? q : unite(p, q);
            children_fit = children_fit && (l == 1 || (valid(q[0]) && (q[0] == q[1] || flat(l - 1, ci, cj, ck))));
          }
          pair_[size_t(l)][at(l, i, j, k)] = p;
          flat_[size_t(l)][at(l, i, j, k)] = valid(p[0]) && p[0] != p[1] && children_fit &&
                                             two_label_samples_fit(*v_, l, {i, j, k}, p[0], p[1]) &&
                                             coarse_cut_within(*v_, nullptr, l, {i, j, k}, p[0], p[1], cell_tol(l));
        }
  }
}

// After balancing: every two-label leaf tested with its faces as its neighbours split them; one
// that fails is split (its children are uniform or two-label candidates) and the tree rebalanced.
void LabelOctree::settle_flat_cells() {
  for (bool changed = true; changed;) {
    changed = false;
    for_each_flat_leaf([&](int l, const std::array<int64_t, 3>& c, const Pair& p) {
      uint32_t& passed = passed_[size_t(l)][at(l, c[0], c[1], c[2])];
      const uint32_t sig = split_signature(l, c);
      if (sig == passed) return;  // the same tets as when it passed
      if (coarse_cut_within(*v_, this, l, c, p[0], p[1], cell_tol(l))) {
        passed = sig;
        return;
      }
      flat_[size_t(l)][at(l, c[0], c[1], c[2])] = 0;
      split_leaf(l, c);
      changed = true;
    });
    if (changed) balance();
  }
}

uint32_t LabelOctree::component_of(int l, const std::array<int64_t, 3>& c, uint16_t label) const {
  const int64_t s = int64_t(1) << l;
  for (int64_t k = c[2] * s; k <= c[2] * s + s; ++k)
    for (int64_t j = c[1] * s; j <= c[1] * s + s; ++j)
      for (int64_t i = c[0] * s; i <= c[0] * s + s; ++i)
        if (v_->at(i, j, k) == label) return v_->component[v_->index(i, j, k)];
  return LabelVolume::kNoComponent;
}

// A component whose volume the two-label leaves move by more than kDrift of its samples loses
// its leaves that move it most, until it is back within half of that (their children, smaller,
// may pass again); repeated, since splits change their neighbours' tets. After kRounds, a
// component still off loses every two-label leaf.
void LabelOctree::keep_component_volumes() {
  if (v_->component.empty()) return;
  constexpr double kDrift = 0.01;
  constexpr int kRounds = 6;
  const uint32_t none = LabelVolume::kNoComponent;
  std::vector<double> size(v_->component_bias.size(), 0);
  for (uint32_t x : v_->component)
    if (x != none) size[x] += 1;
  struct Moved {
    int l;
    std::array<int64_t, 3> c;
    uint32_t comp;
    double dv;  // the component's volume change
  };
  for (int round = 0;; ++round) {
    std::vector<double> drift(size.size(), 0);
    std::vector<Moved> moved;
    for_each_flat_leaf([&](int l, const std::array<int64_t, 3>& c, const Pair& p) {
      const double dv = coarse_volume_change(*v_, *this, l, c, p[0]);
      const uint32_t ca = component_of(l, c, p[0]), cb = component_of(l, c, p[1]);
      if (ca != none) drift[ca] += dv, moved.push_back({l, c, ca, dv});
      if (cb != none) drift[cb] -= dv, moved.push_back({l, c, cb, -dv});
    });
    std::vector<double> excess(size.size(), 0);  // how much of its drift a component must shed
    bool any = false;
    for (size_t c = 0; c < size.size(); ++c)
      if (std::abs(drift[c]) > kDrift * size[c]) excess[c] = drift[c] - std::copysign(0.5 * kDrift * size[c], drift[c]), any = true;
    if (!any) return;
    std::sort(moved.begin(), moved.end(), [](const Moved& a, const Moved& b) { return std::abs(a.dv) > std::abs(b.dv); });
    for (const Moved& m : moved) {
      double& e = excess[m.comp];
      if (e == 0 || (round < kRounds && m.dv * e <= 0)) continue;
      flat_[size_t(m.l)][at(m.l, m.c[0], m.c[1], m.c[2])] = 0;
      if (round < kRounds) e = std::abs(m.dv) >= std::abs(e) ? 0 : e - m.dv;
    }
    split_unflagged_leaves();
    balance();
    settle_flat_cells();
    if (round == kRounds) return;
  }
}

// The leaf becomes internal, its children (level ≥ 1) leaves.
void LabelOctree::split_leaf(int l, const std::array<int64_t, 3>& c) {
  state_[size_t(l)][at(l, c[0], c[1], c[2])] = kInternal;
  for (int ch = 0; ch < 8 && l >= 2; ++ch) {
    const int64_t ci = 2 * c[0] + (ch & 1), cj = 2 * c[1] + ((ch >> 1) & 1), ck = 2 * c[2] + ((ch >> 2) & 1);
    if (inside(l - 1, ci, cj, ck)) state_[size_t(l - 1)][at(l - 1, ci, cj, ck)] = kLeaf;
  }
}

// Splits every leaf that is mixed and no candidate (any more), top-down, to voxel cells.
void LabelOctree::split_unflagged_leaves() {
  for (int l = int(flat_.size()) - 1; l >= 1; --l) {
    const auto& n = cells_[size_t(l)];
    for (int64_t k = 0; k < n[2]; ++k)
      for (int64_t j = 0; j < n[1]; ++j)
        for (int64_t i = 0; i < n[0]; ++i) {
          if (state(l, i, j, k) == kLeaf && label(l, i, j, k) == kLabelMixed && !flat(l, i, j, k)) split_leaf(l, {i, j, k});
        }
  }
}

// Which of the leaf's faces and edges finer neighbours split, as bits: all that its tets depend on.
uint32_t LabelOctree::split_signature(int l, const std::array<int64_t, 3>& c) const {
  uint32_t sig = 0;
  int bit = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) sig |= uint32_t(face_split(l, c, axis, side)) << bit++;
  for (int axis = 0; axis < 3; ++axis)
    for (int sb = 0; sb < 2; ++sb)
      for (int sc = 0; sc < 2; ++sc) sig |= uint32_t(edge_split(l, c, axis, sb, sc)) << bit++;
  return sig;
}

// Whether the level-l cell (l ≥ 1) splits: it is mixed, or a region's cell larger than the size
// options allow (outside and void cells make no tets and stay whole).
bool LabelOctree::splits(const SizeLimits* limits, int l, int64_t i, int64_t j, int64_t k) const {
  const uint16_t x = label(l, i, j, k);
  return (x == kLabelMixed && !flat(l, i, j, k)) || (limits && x != kLabelVoid && x != 0 && limits->too_big(l, i, j, k));
}

// Top-down: a cell is a leaf when it is uniform (or void) and within the size limits; mixed cells
// are split to level 0.
void LabelOctree::choose_leaves(const SizeLimits* limits) {
  for (int l = 1; l <= top_; ++l) state_[size_t(l)].assign(label_[size_t(l)].size(), kCovered);
  state_[size_t(top_)][0] = top_ > 0 && splits(limits, top_, 0, 0, 0) ? kInternal : kLeaf;
  for (int l = top_; l >= 2; --l) {
    const auto& c = cells_[size_t(l)];
    for (int64_t k = 0; k < c[2]; ++k)
      for (int64_t j = 0; j < c[1]; ++j)
        for (int64_t i = 0; i < c[0]; ++i) {
          if (state(l, i, j, k) != kInternal) continue;
          for (int ch = 0; ch < 8; ++ch) {
            const int64_t ci = 2 * i + (ch & 1), cj = 2 * j + ((ch >> 1) & 1), ck = 2 * k + ((ch >> 2) & 1);
            if (!inside(l - 1, ci, cj, ck)) continue;
            state_[size_t(l - 1)][at(l - 1, ci, cj, ck)] = splits(limits, l - 1, ci, cj, ck) ? kInternal : kLeaf;
          }
        }
  }
}

// Splits the leaf at level m holding `cell` (given at level down_to) until the leaf holding it is
// at level down_to + 1... i.e. its children along the way become leaves.
void LabelOctree::split_towards(int m, std::array<int64_t, 3> cell, int down_to) {
  for (int l = m; l > down_to + 1; --l) {
    const int sh = l - down_to;
    const std::array<int64_t, 3> p{cell[0] >> sh, cell[1] >> sh, cell[2] >> sh};
    state_[size_t(l)][at(l, p[0], p[1], p[2])] = kInternal;
    for (int ch = 0; ch < 8; ++ch) {
      const int64_t ci = 2 * p[0] + (ch & 1), cj = 2 * p[1] + ((ch >> 1) & 1), ck = 2 * p[2] + ((ch >> 2) & 1);
      if (inside(l - 1, ci, cj, ck) && l - 1 >= 1) state_[size_t(l - 1)][at(l - 1, ci, cj, ck)] = kLeaf;
    }
  }
}

// The leaf holding level-l cell n must be at level ≤ l + 1.
void LabelOctree::balance_neighbour(int l, const std::array<int64_t, 3>& n) {
  if (!inside(l, n[0], n[1], n[2])) return;
  if (l == 0 ? leaf(0, n[0], n[1], n[2]) : state(l, n[0], n[1], n[2]) != kCovered) return;
  for (int m = l + 1; m <= top_; ++m) {
    const int sh = m - l;
    const uint8_t s = state(m, n[0] >> sh, n[1] >> sh, n[2] >> sh);
    if (s == kCovered) continue;
    if (s == kLeaf && m >= l + 2) split_towards(m, n, l);
    return;
  }
}

void LabelOctree::balance() {
  static const int kOff[18][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},  {0, -1, 0}, {0, 0, 1},  {0, 0, -1},
                                  {1, 1, 0},  {1, -1, 0}, {-1, 1, 0}, {-1, -1, 0}, {1, 0, 1},  {1, 0, -1},
                                  {-1, 0, 1}, {-1, 0, -1}, {0, 1, 1},  {0, 1, -1}, {0, -1, 1}, {0, -1, -1}};
  for (int l = 0; l + 2 <= top_; ++l) {
    const int pl = l == 0 ? 1 : l;  // level-0 leaves are found through their internal parents
    const auto& c = cells_[size_t(pl)];
    for (int64_t k = 0; k < c[2]; ++k)
      for (int64_t j = 0; j < c[1]; ++j)
        for (int64_t i = 0; i < c[0]; ++i) {
          const uint8_t s = state(pl, i, j, k);
          if (l == 0 ? s != kInternal : s != kLeaf) continue;
          for (int ch = 0; ch < (l == 0 ? 8 : 1); ++ch) {
            const std::array<int64_t, 3> cell = l == 0 ? std::array<int64_t, 3>{2 * i + (ch & 1), 2 * j + ((ch >> 1) & 1), 2 * k + ((ch >> 2) & 1)}
                                                       : std::array<int64_t, 3>{i, j, k};
            if (!inside(l, cell[0], cell[1], cell[2])) continue;
            for (const auto& o : kOff) balance_neighbour(l, {cell[0] + o[0], cell[1] + o[1], cell[2] + o[2]});
          }
        }
  }
}

bool LabelOctree::edge_split(int l, const std::array<int64_t, 3>& c, int axis, int sb, int sc) const {
  const int b = (axis + 1) % 3, d = (axis + 2) % 3;
  for (int db = -1; db <= 0; ++db)
    for (int dd = -1; dd <= 0; ++dd) {
      std::array<int64_t, 3> n = c;
      n[size_t(b)] += sb + db;
      n[size_t(d)] += sc + dd;
      if (n == c || !inside(l, n[0], n[1], n[2])) continue;
      if (state(l, n[0], n[1], n[2]) == kInternal) return true;
    }
  return false;
}

bool LabelOctree::face_split(int l, const std::array<int64_t, 3>& c, int axis, int s) const {
  std::array<int64_t, 3> n = c;
  n[size_t(axis)] += s ? 1 : -1;
  return inside(l, n[0], n[1], n[2]) && state(l, n[0], n[1], n[2]) == kInternal;
}

std::vector<size_t> LabelOctree::leaf_counts() const {
  std::vector<size_t> r(cells_.size(), 0);
  for (int l = 1; l <= top_; ++l)
    for (uint8_t s : state_[size_t(l)]) r[size_t(l)] += s == kLeaf;
  return r;
}

}  // namespace ivmesh
