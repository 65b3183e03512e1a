#include "extract/labels/component_bias.hpp"

#include <algorithm>
#include <cmath>

#include "extract/labels/kuhn_cut.hpp"

namespace ivmesh {

namespace {

constexpr double kLeftAlone = 0.02;  // relative volume error a component may keep unbiased
constexpr double kSolved = 5e-3;     // relative error the rounds stop at
constexpr int kRounds = 12;
// Beyond these the crossing sits at kCrossingClamp whatever the neighbour's bias.
constexpr double kMinBias = -0.8, kMaxBias = 4.5;
constexpr uint32_t kNone = LabelVolume::kNoComponent;

// The forward Kuhn edges from a sample: every offset in {0, 1}³ but 0.
constexpr int kForward[7][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};

uint32_t root(std::vector<uint32_t>& parent, uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

// Per sample its component, numbered in the order of their first samples; returns the count.
size_t find_components(const LabelVolume& v, std::vector<uint32_t>& id) {
  const size_t n = v.label.size();
  std::vector<uint32_t> parent(n);
  for (size_t x = 0; x < n; ++x) parent[x] = uint32_t(x);
  for (int64_t k = 0; k < v.dims[2]; ++k)
    for (int64_t j = 0; j < v.dims[1]; ++j)
      for (int64_t i = 0; i < v.dims[0]; ++i) {
        const size_t x = v.index(i, j, k);
        if (v.label[x] == 0) continue;
        for (const auto& d : kForward) {
          if (i + d[0] >= v.dims[0] || j + d[1] >= v.dims[1] || k + d[2] >= v.dims[2]) continue;
          const size_t y = v.index(i + d[0], j + d[1], k + d[2]);
          if (v.label[y] != v.label[x]) continue;
          const uint32_t a = root(parent, uint32_t(x)), b = root(parent, uint32_t(y));
          parent[std::max(a, b)] = std::min(a, b);  // a component's root is its first sample
        }
      }
  id.assign(n, kNone);
  size_t count = 0;
  for (size_t x = 0; x < n; ++x) {
    if (v.label[x] == 0) continue;
    const uint32_t r = root(parent, uint32_t(x));
    id[x] = r == x ? uint32_t(count++) : id[r];
  }
  return count;
}

// The part of each sample's voxel inside the box [0, dims − 1]³, summed per component.
std::vector<double> targets(const LabelVolume& v, const std::vector<uint32_t>& id, size_t count) {
  std::vector<double> t(count, 0);
  for (int64_t k = 0; k < v.dims[2]; ++k)
    for (int64_t j = 0; j < v.dims[1]; ++j)
      for (int64_t i = 0; i < v.dims[0]; ++i) {
        const uint32_t c = id[v.index(i, j, k)];
        if (c == kNone) continue;
        double w = 1;
        const int64_t at[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) w *= at[a] == 0 || at[a] == v.dims[size_t(a)] - 1 ? 0.5 : 1;
        t[c] += w;
      }
  return t;
}

// Axis edges from each component to another label: its voxel-face area, for the first step.
std::vector<double> face_areas(const LabelVolume& v, const std::vector<uint32_t>& id, size_t count) {
  std::vector<double> a(count, 0);
  v.for_each_axis_edge([&](size_t x, size_t y) {
    if (v.label[x] == v.label[y]) return;
    if (id[x] != kNone) a[id[x]] += 1;
    if (id[y] != kNone) a[id[y]] += 1;
  });
  return a;
}

bool uniform_cell(const LabelVolume& v, const Sample3& c) {
  const uint16_t l = v.at(c[0], c[1], c[2]);
  for (int d = 1; d < 8; ++d)
    if (v.at(c[0] + (d & 1), c[1] + (d >> 1 & 1), c[2] + (d >> 2)) != l) return false;
  return true;
}

// A mixed Kuhn tet as its cell's lowest sample times 8 plus its number in the cell.
std::array<Sample3, 4> tet_of(const LabelVolume& v, uint64_t code) {
  const int64_t x = int64_t(code / 8), nx = v.dims[0], ny = v.dims[1];
  return kuhn_tet({x % nx, (x / nx) % ny, x / (nx * ny)}, int(code % 8));
}

// The component of the piece's label at one of its corners (every piece holds a corner of its label).
uint32_t piece_component(const LabelVolume& v, const std::vector<uint32_t>& id, const PlacedCut& cut, const SplitPiece& pc,
                         const std::array<Sample3, 4>& q) {
  for (uint8_t p : pc.p) {
    const SplitPoint& s = cut.split.points[p];
    if (s.kind == SplitPoint::corner && cut.label[s.v[0]] == pc.label) return id[v.index(q[s.v[0]][0], q[s.v[0]][1], q[s.v[0]][2])];
  }
  return kNone;
}

// Adds the meshed volume of tet q's pieces to their components' entries of `volume` (slot maps a
// component to its entry, or kNone to skip it).
void add_tet_volumes(const LabelVolume& v, const std::vector<uint32_t>& slot, const std::array<Sample3, 4>& q, std::vector<double>& volume) {
  const PlacedCut cut = cut_kuhn_tet(v, q);
  for (const auto& pc : cut.split.pieces) {
    if (pc.label == 0) continue;
    const uint32_t comp = piece_component(v, v.component, cut, pc, q);
    if (comp == kNone || slot[comp] == kNone) continue;
    const auto& x = cut.pos;
    volume[slot[comp]] += abs_volume6(x[pc.p[0]], x[pc.p[1]], x[pc.p[2]], x[pc.p[3]]) / 6;
  }
}

// Unbiased, each label's share of a Kuhn tet depends only on which corners share labels (the cut
// points are midpoints and centroids, affine invariants): per pattern, each corner's share of the
// tet's volume (1/6), for the first corner of each label; learnt from the first tet of the pattern.
class UnbiasedShares {
 public:
  const std::array<double, 4>& operator()(const LabelVolume& v, const std::array<Sample3, 4>& q, const std::array<uint16_t, 4>& lab) {
    std::array<int, 4> first{0, 0, 0, 0};
    for (int i = 1; i < 4; ++i)
      while (lab[size_t(first[size_t(i)])] != lab[size_t(i)]) ++first[size_t(i)];
    const int code = first[1] + 4 * first[2] + 16 * first[3];
    if (!known_[size_t(code)]) learn(v, q, first, share_[size_t(code)]), known_[size_t(code)] = true;
    return share_[size_t(code)];
  }

 private:
  static void learn(const LabelVolume& v, const std::array<Sample3, 4>& q, const std::array<int, 4>& first, std::array<double, 4>& share) {
    const PlacedCut cut = cut_kuhn_tet(v, q);
    const auto& x = cut.pos;
    share.fill(0);
    for (const auto& pc : cut.split.pieces) {
      int corner = 0;
      for (uint8_t p : pc.p) {
        const SplitPoint& s = cut.split.points[p];
        if (s.kind == SplitPoint::corner && cut.label[s.v[0]] == pc.label) corner = first[s.v[0]];
      }
      share[size_t(corner)] += abs_volume6(x[pc.p[0]], x[pc.p[1]], x[pc.p[2]], x[pc.p[3]]) / 6;
    }
  }
  std::array<std::array<double, 4>, 64> share_{};
  std::array<bool, 64> known_{};
};

std::array<uint16_t, 4> labels_of(const LabelVolume& v, const std::array<Sample3, 4>& q) {
  std::array<uint16_t, 4> lab;
  for (size_t c = 0; c < 4; ++c) lab[c] = v.at(q[c][0], q[c][1], q[c][2]);
  return lab;
}

// Tet q's unbiased volume per label, as add(component, volume) at the first corner of each label.
template <class Add>
void add_unbiased(const LabelVolume& v, const std::vector<uint32_t>& id, UnbiasedShares& shares, const std::array<Sample3, 4>& q,
                  const std::array<uint16_t, 4>& lab, Add add) {
  const auto& share = shares(v, q, lab);
  for (size_t c = 0; c < 4; ++c)
    if (share[c] > 0 && lab[c] != 0) add(id[v.index(q[c][0], q[c][1], q[c][2])], share[c]);
}

// The unbiased meshed volume of every component, and the Kuhn tets with several labels.
std::vector<double> unbiased_volumes(const LabelVolume& v, const std::vector<uint32_t>& id, size_t count, std::vector<uint64_t>& mixed) {
  std::vector<double> vol(count, 0);
  UnbiasedShares shares;
  const auto add = [&](uint32_t comp, double x) { vol[comp] += x; };
  for (int64_t k = 0; k + 1 < v.dims[2]; ++k)
    for (int64_t j = 0; j + 1 < v.dims[1]; ++j)
      for (int64_t i = 0; i + 1 < v.dims[0]; ++i) {
        const size_t x = v.index(i, j, k);
        if (uniform_cell(v, {i, j, k})) {
          if (id[x] != kNone) vol[id[x]] += 1;
          continue;
        }
        for (int t = 0; t < 6; ++t) {
          const auto q = kuhn_tet({i, j, k}, t);
          const auto lab = labels_of(v, q);
          if (lab[0] != lab[1] || lab[0] != lab[2] || lab[0] != lab[3]) mixed.push_back(uint64_t(x) * 8 + uint64_t(t));
          add_unbiased(v, id, shares, q, lab, add);
        }
      }
  return vol;
}

// Safeguarded secant rounds on the components in `solve`, all at once (neighbours couple weakly),
// on the exact meshed volume of the mixed tets they touch.
class Solver {
 public:
  Solver(LabelVolume& v, std::vector<uint32_t> solve, std::vector<double> target, std::vector<double> area)
      : v_(v), solve_(std::move(solve)), target_(std::move(target)), area_(std::move(area)) {}
  void run(const std::vector<uint64_t>& mixed, const std::vector<double>& unbiased);
  double worst() const { return worst_; }

 private:
  std::vector<double> volumes() const;

  LabelVolume& v_;
  std::vector<uint32_t> solve_, slot_;
  std::vector<double> target_, area_;
  std::vector<uint64_t> tets_;  // the mixed Kuhn tets with a sample of a solved component
  std::vector<double> fixed_;  // a solved component's volume outside those cells
  double worst_ = 0;
};

std::vector<double> Solver::volumes() const {
  std::vector<double> vol = fixed_;
  for (uint64_t t : tets_) add_tet_volumes(v_, slot_, tet_of(v_, t), vol);
  return vol;
}

void Solver::run(const std::vector<uint64_t>& mixed, const std::vector<double>& unbiased) {
  const size_t n = solve_.size();
  slot_.assign(v_.component_bias.size(), kNone);
  for (size_t s = 0; s < n; ++s) slot_[solve_[s]] = uint32_t(s);
  for (uint64_t t : mixed) {
    bool touches = false;
    for (const Sample3& p : tet_of(v_, t)) {
      const uint32_t comp = v_.component[v_.index(p[0], p[1], p[2])];
      touches = touches || (comp != kNone && slot_[comp] != kNone);
    }
    if (touches) tets_.push_back(t);
  }
  // Outside those tets a solved component's volume stays what it was unbiased.
  std::vector<double> vol(n);
  for (size_t s = 0; s < n; ++s) vol[s] = unbiased[solve_[s]];
  fixed_ = vol;
  UnbiasedShares shares;
  for (uint64_t t : tets_) {
    const auto q = tet_of(v_, t);
    add_unbiased(v_, v_.component, shares, q, labels_of(v_, q), [&](uint32_t comp, double x) {
      if (slot_[comp] != kNone) fixed_[slot_[comp]] -= x;
    });
  }
  std::vector<double> bias(n, 0), lo(n, kMinBias), hi(n, kMaxBias), last_b(n, 0), last_v = vol;
  // First step: the interface moves by about db / 4 voxel (dt/db at b = 0) over its area.
  for (size_t s = 0; s < n; ++s) bias[s] = std::clamp((target_[s] - vol[s]) * 4 / std::max(area_[s], 1.0), kMinBias, kMaxBias);
  for (int round = 0;; ++round) {
    for (size_t s = 0; s < n; ++s) v_.component_bias[solve_[s]] = bias[s];
    vol = volumes();
    worst_ = 0;
    for (size_t s = 0; s < n; ++s) worst_ = std::max(worst_, std::abs(vol[s] - target_[s]) / target_[s]);
    if (worst_ <= kSolved || round + 1 == kRounds) return;
    for (size_t s = 0; s < n; ++s) {
      if (std::abs(vol[s] - target_[s]) <= kSolved * target_[s]) continue;
      (vol[s] < target_[s] ? lo[s] : hi[s]) = bias[s];
      const double slope = (vol[s] - last_v[s]) / (bias[s] - last_b[s]);
      double next = bias[s] + (target_[s] - vol[s]) / (slope > 0 && std::isfinite(slope) ? slope : std::max(area_[s], 1.0) / 4);
      if (!(next > lo[s] && next < hi[s])) next = 0.5 * (lo[s] + hi[s]);
      last_b[s] = bias[s], last_v[s] = vol[s], bias[s] = next;
    }
  }
}

}  // namespace

ComponentBiasStats balance_components(LabelVolume& v) {
  ComponentBiasStats st;
  if (v.dims[0] < 2 || v.dims[1] < 2 || v.dims[2] < 2) return st;
  std::vector<uint32_t> id;
  st.components = find_components(v, id);
  std::vector<uint64_t> mixed;
  const std::vector<double> target = targets(v, id, st.components);
  const std::vector<double> unbiased = unbiased_volumes(v, id, st.components, mixed);
  std::vector<uint32_t> solve;
  std::vector<double> solve_target, solve_area;
  for (size_t c = 0; c < st.components; ++c) {
    const double err = std::abs(unbiased[c] - target[c]) / target[c];
    st.worst_before = std::max(st.worst_before, err);
    if (err > kLeftAlone) solve.push_back(uint32_t(c));
    else st.worst_after = std::max(st.worst_after, err);
  }
  if (solve.empty()) return st;
  const std::vector<double> area = face_areas(v, id, st.components);
  for (uint32_t c : solve) solve_target.push_back(target[c]), solve_area.push_back(area[c]);
  st.biased = solve.size();
  v.component = std::move(id);
  v.component_bias.assign(st.components, 0.0);
  Solver s(v, std::move(solve), std::move(solve_target), std::move(solve_area));
  s.run(mixed, unbiased);
  st.worst_after = std::max(st.worst_after, s.worst());
  return st;
}

}  // namespace ivmesh
