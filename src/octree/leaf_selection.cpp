#include "octree/leaf_selection.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.hpp"
#include "core/field.hpp"
#include "core/qef.hpp"
#include "octree/disk_test.hpp"
#include "core/parallel.hpp"
#include "octree/ref/morton.hpp"
#include "octree/ref/qef_leaf.hpp"

namespace ivmesh {
namespace {

constexpr uint8_t kBlocked = 0x80;      // in a per-cell state mask: the cell may not merge
constexpr uint8_t kStates = 0x1F;       // bits 1 << PointState
constexpr uint8_t kSafe1 = 1, kSafe2 = 2, kErrOk = 4;  // octree flags per cell

// One state bit set (no kBlocked): every sample of the cell has that state.
inline bool single_state(uint8_t states) { return states != 0 && (states & (states - 1)) == 0; }

// Whether the dual contour of a cube with these in-corners is one disk (Ju's collapse test on 8
// corners, the test LeafSet::needs_split makes on a leaf's boundary).
bool cube_manifold(unsigned in) {
  static const int face_edges[6][4] = {{4, 6, 8, 9}, {5, 7, 10, 11}, {0, 1, 8, 10},
                                       {2, 3, 9, 11}, {0, 2, 4, 5},  {1, 3, 6, 7}};
  return contour_is_disk(
      12, 6, [](int) { return 4; }, [](int f, int i) { return face_edges[f][i]; },
      [&](int e) { return ((in >> ref::kCellEdge[e][0]) & 1) != ((in >> ref::kCellEdge[e][1]) & 1); });
}

const std::array<bool, 256>& manifold_table() {
  static const std::array<bool, 256> t = [] {
    std::array<bool, 256> r{};
    for (unsigned m = 0; m < 256; ++m) r[m] = cube_manifold(m);
    return r;
  }();
  return t;
}

// Dense per-level grids over the volume's cells: level m has ceil(cells / 2^m) per axis.
struct Grid {
  int64_t d[3];
  size_t at(int64_t a, int64_t b, int64_t c) const { return size_t(a + d[0] * (b + d[1] * c)); }
  size_t size() const { return size_t(d[0] * d[1] * d[2]); }
};

class Selector {
 public:
  Selector(const FieldSampler& s, const SelectionParams& p, int out1_surface)
      : s_(s), p_(p), out1_surface_(out1_surface) {
    for (int a = 0; a < 3; ++a) nv_[a] = s.volume().dims[a] - 1;
    top_ = ref::octree_levels(nv_[0], nv_[1], nv_[2]);
    for (int m = 0; m <= top_; ++m) {
      Grid g;
      for (int a = 0; a < 3; ++a) g.d[a] = (nv_[a] + (int64_t(1) << m) - 1) >> m;
      grids_.push_back(g);
    }
  }

  void set_octree_flags(const OctreeResult& o);
  void bottom_up();
  LeafSelection top_down();

 private:
  uint8_t sample_state(int64_t i, int64_t j, int64_t k) const {  // volume sample (i, j, k)
    return s_.sample_states()[size_t((i + 1) + s_.ext(0) * ((j + 1) + s_.ext(1) * (k + 1)))];
  }
  // Voxel cell i of the rows (j, k), (j+1, k), (j, k+1), (j+1, k+1) of extended sample states.
  uint8_t level0(const uint8_t* const row[4], int64_t i) const;
  uint8_t merge(int m, int64_t a, int64_t b, int64_t c) const;
  bool boundary_merges(int m, int64_t a, int64_t b, int64_t c, uint8_t states) const;
  double size_limit(int m, int64_t a, int64_t b, int64_t c) const;
  unsigned corner_in_mask(int m, int64_t a, int64_t b, int64_t c) const;
  double iso_offset(int m, uint32_t key, const double x[3]) const;

  const FieldSampler& s_;
  const SelectionParams& p_;
  int out1_surface_;
  int64_t nv_[3];
  int top_;
  std::vector<Grid> grids_;
  std::vector<std::vector<uint8_t>> mask_;   // [m]: state bits | kBlocked per cell
  std::vector<std::vector<uint8_t>> flags_;  // [m ≥ 1]: octree flags per cell
  std::vector<std::vector<float>> field_min_;  // [m]: least size-field value over the cell's samples
};

uint8_t Selector::level0(const uint8_t* const row[4], int64_t i) const {
  uint8_t states = 0;
  unsigned in = 0;
  for (int c = 0; c < 8; ++c) {
    const uint8_t st = row[c >> 1][i + (c & 1)];
    states |= uint8_t(1u << st);
    in |= unsigned(st == st_in) << c;
  }
  if (single_state(states)) return states;
  const uint8_t outs = states & uint8_t(~(1u << st_in));
  const bool one_surface = outs == (1u << st_out1) || outs == (1u << st_out2);
  return one_surface && manifold_table()[in] ? states : uint8_t(states | kBlocked);
}

unsigned Selector::corner_in_mask(int m, int64_t a, int64_t b, int64_t c) const {
  const int64_t s = int64_t(1) << m;
  unsigned in = 0;
  for (int q = 0; q < 8; ++q)
    in |= unsigned(sample_state((a + (q & 1)) * s, (b + ((q >> 1) & 1)) * s, (c + ((q >> 2) & 1)) * s) == st_in) << q;
  return in;
}

// First-order distance (voxels) of a cell's minimiser from the nearest of the region's isosurfaces.
// Tangent planes can all pass near a point that is off the surface (a saddle), which the QEF
// residual alone does not see.
double Selector::iso_offset(int m, uint32_t key, const double x[3]) const {
  uint32_t a, b, c;
  ref::morton_decode(key, a, b, c);
  const double s = double(int64_t(1) << m);
  const Vec3 p(double(a) * s + x[0], double(b) * s + x[1], double(c) * s + x[2]);
  const Volume& v = s_.volume();
  const double f = trilinear_value(v, p);
  const Vec3 gp = trilinear_gradient(v, p);
  const double g = norm(Vec3(gp.x * v.spacing[0], gp.y * v.spacing[1], gp.z * v.spacing[2]));
  const RegionSpec& r = s_.region();
  double d = std::abs(f - r.iso1);
  if (r.mode == MeshMode::interval) d = std::min(d, std::abs(f - r.iso2));
  return d / std::max(g, 1e-12);
}

double Selector::size_limit(int m, int64_t a, int64_t b, int64_t c) const {
  double limit = p_.max_size > 0 ? p_.max_size : 1e300;
  const double s = double(int64_t(1) << m);
  const Vec3 lo(double(a) * s, double(b) * s, double(c) * s), hi = lo + Vec3(s, s, s);
  for (const RefineBox& r : p_.refine)
    if (lo.x < r.hi.x && r.lo.x < hi.x && lo.y < r.hi.y && r.lo.y < hi.y && lo.z < r.hi.z && r.lo.z < hi.z)
      limit = std::min(limit, r.size);
  if (!field_min_.empty()) limit = std::min(limit, double(field_min_[size_t(m)][grids_[size_t(m)].at(a, b, c)]));
  return limit;
}

bool Selector::boundary_merges(int m, int64_t a, int64_t b, int64_t c, uint8_t states) const {
  const uint8_t outs = states & uint8_t(~(1u << st_in));
  int surface;
  if (outs == (1u << st_out1)) surface = out1_surface_;
  else if (outs == (1u << st_out2)) surface = 2;
  else return false;  // both surfaces, or an outer or volume-edge boundary
  const uint8_t f = flags_[size_t(m)][grids_[size_t(m)].at(a, b, c)];
  if (!(f & (surface == 1 ? kSafe1 : kSafe2))) return false;
  if (!manifold_table()[corner_in_mask(m, a, b, c)]) return false;
  const double s = double(int64_t(1) << m);
  return (f & kErrOk) || s <= p_.min_size;
}

uint8_t Selector::merge(int m, int64_t a, int64_t b, int64_t c) const {
  const int64_t s = int64_t(1) << m;
  if ((a + 1) * s > nv_[0] || (b + 1) * s > nv_[1] || (c + 1) * s > nv_[2]) return kBlocked;
  const Grid& g = grids_[size_t(m - 1)];
  const std::vector<uint8_t>& child = mask_[size_t(m - 1)];
  uint8_t states = 0;
  for (int q = 0; q < 8; ++q) states |= child[g.at(2 * a + (q & 1), 2 * b + ((q >> 1) & 1), 2 * c + ((q >> 2) & 1))];
  if (states & kBlocked) return kBlocked;
  const bool uniform = single_state(states);
  if (uniform && !(states & (1u << st_in))) return states;  // empty: no elements, no limit
  if (double(s) > size_limit(m, a, b, c)) return uint8_t(states | kBlocked);
  if (uniform) return states;
  // Boundary cells on the volume's outer cell layer stay small: there the surface meets the cap
  // (tag 4) and the voxel cells' minimisers keep the rim on the clamped field's isosurface.
  if (a == 0 || b == 0 || c == 0 || (a + 1) * s == nv_[0] || (b + 1) * s == nv_[1] || (c + 1) * s == nv_[2])
    return uint8_t(states | kBlocked);
  return boundary_merges(m, a, b, c, states) ? states : uint8_t(states | kBlocked);
}

void Selector::set_octree_flags(const OctreeResult& o) {
  flags_.assign(size_t(top_ + 1), {});
  const double* sp = s_.volume().spacing.data();
  std::vector<double> child_err, err;  // QEF E* of the level below and this one, by octree index
  for (int m = 1; m <= top_; ++m) {
    flags_[size_t(m)].assign(grids_[size_t(m)].size(), 0);
    if (size_t(m) >= o.levels.size()) continue;
    const OctreeLevel& L = o.levels[size_t(m)];
    const size_t n = L.key.size();
    err.assign(n, 0.0);
    if (p_.error == ErrorMeasure::qef) {
      parallel_slabs(n, thread_count(), [&](int, size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
          const double x[3] = {L.x[i], L.y[i], L.z[i]};
          const double* q = &L.qef[i * ref::kQefStride];
          err[i] = std::max(qef_rms_voxels(q, x, sp), iso_offset(m, L.key[i], x));
          // The eigen-solve only where the cheaper terms leave the cell within tolerance.
          if (err[i] <= p_.tol) err[i] = std::max(err[i], chord_estimate(q, double(int64_t(1) << m)));
        }
      });
      if (m >= 2) {  // monotone: E* = max(E, the children's E*); children are contiguous by key
        const std::vector<uint32_t>& ck = o.levels[size_t(m - 1)].key;
        size_t p = 0;
        for (size_t i = 0; i < ck.size(); ++i) {
          while (p < n && L.key[p] < (ck[i] >> 3)) ++p;
          if (p < n && L.key[p] == (ck[i] >> 3)) err[p] = std::max(err[p], child_err[i]);
        }
      }
    } else {
      for (size_t i = 0; i < n; ++i) err[i] = L.err[i];
    }
    const Grid& g = grids_[size_t(m)];
    for (size_t i = 0; i < n; ++i) {
      uint32_t a, b, c;
      ref::morton_decode(L.key[i], a, b, c);
      if (int64_t(a) >= g.d[0] || int64_t(b) >= g.d[1] || int64_t(c) >= g.d[2]) continue;
      flags_[size_t(m)][g.at(a, b, c)] = uint8_t((L.safe[i] & 3u) | (err[i] <= p_.tol ? kErrOk : 0));
    }
    child_err.swap(err);
  }
}

void Selector::bottom_up() {
  mask_.assign(size_t(top_ + 1), {});
  const Grid& g0 = grids_[0];
  mask_[0].resize(g0.size());
  parallel_slabs(size_t(g0.d[2]), thread_count(), [&](int, size_t kb, size_t ke) {
    const int64_t sx = s_.ext(0), sxy = s_.ext(0) * s_.ext(1);
    for (int64_t k = int64_t(kb); k < int64_t(ke); ++k)
      for (int64_t j = 0; j < g0.d[1]; ++j) {
        const uint8_t* r0 = s_.sample_states() + (1 + (j + 1) * sx + (k + 1) * sxy);  // volume sample (0, j, k)
        const uint8_t* const row[4] = {r0, r0 + sx, r0 + sxy, r0 + sx + sxy};
        uint8_t* out = &mask_[0][g0.at(0, j, k)];
        for (int64_t i = 0; i < g0.d[0]; ++i) out[i] = level0(row, i);
      }
  });
  if (p_.size_field) {  // least size-field value per cell, level by level
    const Volume& f = *p_.size_field;
    field_min_.assign(size_t(top_ + 1), {});
    field_min_[0].resize(g0.size());
    for (int64_t k = 0; k < g0.d[2]; ++k)
      for (int64_t j = 0; j < g0.d[1]; ++j)
        for (int64_t i = 0; i < g0.d[0]; ++i) {
          float v = 1e30f;
          for (int q = 0; q < 8; ++q)
            v = std::min(v, f.data[size_t((i + (q & 1)) + f.dims[0] * ((j + ((q >> 1) & 1)) + f.dims[1] * (k + (q >> 2))))]);
          field_min_[0][g0.at(i, j, k)] = v;
        }
    for (int m = 1; m <= top_; ++m) {
      const Grid &g = grids_[size_t(m)], &gc = grids_[size_t(m - 1)];
      field_min_[size_t(m)].assign(g.size(), 1e30f);
      for (int64_t c = 0; c < gc.d[2]; ++c)
        for (int64_t b = 0; b < gc.d[1]; ++b)
          for (int64_t a = 0; a < gc.d[0]; ++a) {
            float& v = field_min_[size_t(m)][g.at(a >> 1, b >> 1, c >> 1)];
            v = std::min(v, field_min_[size_t(m - 1)][gc.at(a, b, c)]);
          }
    }
  }
  for (int m = 1; m <= top_; ++m) {
    const Grid& g = grids_[size_t(m)];
    mask_[size_t(m)].resize(g.size());
    parallel_slabs(size_t(g.d[2]), thread_count(), [&](int, size_t cb, size_t ce) {
      for (int64_t c = int64_t(cb); c < int64_t(ce); ++c)
        for (int64_t b = 0; b < g.d[1]; ++b)
          for (int64_t a = 0; a < g.d[0]; ++a) mask_[size_t(m)][g.at(a, b, c)] = merge(m, a, b, c);
    });
  }
}

LeafSelection Selector::top_down() {
  LeafSelection r;
  const int64_t ex = s_.ext(0) - 1, ey = s_.ext(1) - 1, ez = s_.ext(2) - 1;  // extended cells
  r.levels.assign(size_t(ex * ey * ez), uint8_t(kDepth));
  r.chosen.assign(size_t(top_ + 1), 0);
  for (int m = top_; m >= 1; --m) {
    const Grid& g = grids_[size_t(m)];
    const int64_t s = int64_t(1) << m;
    for (int64_t c = 0; c < g.d[2]; ++c)
      for (int64_t b = 0; b < g.d[1]; ++b)
        for (int64_t a = 0; a < g.d[0]; ++a) {
          if (mask_[size_t(m)][g.at(a, b, c)] & kBlocked) continue;
          if (m < top_ && !(mask_[size_t(m + 1)][grids_[size_t(m + 1)].at(a >> 1, b >> 1, c >> 1)] & kBlocked)) continue;
          ++r.chosen[size_t(m)];
          for (int64_t k = c * s + 1; k <= (c + 1) * s; ++k)
            for (int64_t j = b * s + 1; j <= (b + 1) * s; ++j)
              std::fill_n(&r.levels[size_t((a * s + 1) + ex * (j + ey * k))], s, uint8_t(kDepth + m));
        }
  }
  return r;
}

}  // namespace

double chord_estimate(const double* q, double size) {
  const double count = q[13];
  if (!(count > 0)) return 0;
  double w[3], v[3][3];
  eigen_sym3(q, w, v);
  const double top = std::max({w[0], w[1], w[2]});
  const double spread2 = std::max(0.0, 1.0 - top / (w[0] + w[1] + w[2]));
  return kChordFactor * size * std::sqrt(spread2);
}

double qef_rms_voxels(const double* q, const double x[3], const double spacing[3]) {
  const double count = q[13];
  if (!(count > 0)) return 0;
  const double v[3] = {x[0] * spacing[0], x[1] * spacing[1], x[2] * spacing[2]};
  // xᵀ AᵀA x − 2 xᵀ Aᵀb + bᵀb, AᵀA packed xx xy xz yy yz zz.
  const double ax[3] = {q[0] * v[0] + q[1] * v[1] + q[2] * v[2], q[1] * v[0] + q[3] * v[1] + q[4] * v[2],
                        q[2] * v[0] + q[4] * v[1] + q[5] * v[2]};
  const double r = v[0] * ax[0] + v[1] * ax[1] + v[2] * ax[2] - 2 * (v[0] * q[6] + v[1] * q[7] + v[2] * q[8]) + q[9];
  const double unit = std::cbrt(spacing[0] * spacing[1] * spacing[2]);  // physical → voxels
  return std::sqrt(std::max(r, 0.0) / count) / unit;
}

bool LevelMinimizers::find(const Leaf& l, Vec3& x) const {
  const int m = l.level - kDepth;
  if (m < 1 || size_t(m) >= levels.size()) return false;
  const Level& L = levels[size_t(m)];
  const int64_t s = int64_t(1) << m;
  const int64_t a = (l.x / kVoxel - 1) >> m, b = (l.y / kVoxel - 1) >> m, c = (l.z / kVoxel - 1) >> m;
  const uint32_t key = ref::morton_key(uint32_t(a), uint32_t(b), uint32_t(c));
  const auto it = std::lower_bound(L.key.begin(), L.key.end(), key);
  if (it == L.key.end() || *it != key) return false;
  const size_t i = size_t(it - L.key.begin());
  x = Vec3(double(a * s) + L.x[i], double(b * s) + L.y[i], double(c * s) + L.z[i]);
  return true;
}

LeafSelection select_leaves(const FieldSampler& sampler, const OctreeResult& octree, const SelectionParams& params,
                            int out1_surface) {
  if (params.size_field) {
    for (int a = 0; a < 3; ++a)
      if (params.size_field->dims[a] != sampler.volume().dims[a])
        throw usage_error("--size-field: its grid must match the volume's dims");
  }
  Selector sel(sampler, params, out1_surface);
  sel.set_octree_flags(octree);
  sel.bottom_up();
  LeafSelection r = sel.top_down();
  r.minimizers.levels.resize(octree.levels.size());
  for (size_t m = 1; m < octree.levels.size(); ++m) {
    const OctreeLevel& L = octree.levels[m];
    auto& M = r.minimizers.levels[m];
    M.key = L.key, M.x = L.x, M.y = L.y, M.z = L.z;
  }
  return r;
}

std::string to_string(ErrorMeasure e) { return e == ErrorMeasure::eq5 ? "eq5" : "qef"; }

}  // namespace ivmesh
