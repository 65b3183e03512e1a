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
#include "octree/ref/select_merge.hpp"
#include "octree/size_limits.hpp"

namespace ivmesh {
namespace {

// Whether the dual contour of a cube with these in-corners is one disk (Ju's collapse test on 8
// corners, the test LeafSet::needs_split makes on a leaf's boundary).
bool cube_manifold(unsigned in) {
  static const int face_edges[6][4] = {{4, 6, 8, 9}, {5, 7, 10, 11}, {0, 1, 8, 10},
                                       {2, 3, 9, 11}, {0, 2, 4, 5},  {1, 3, 6, 7}};
  return contour_is_disk(
      12, 6, [](int) { return 4; }, [](int f, int i) { return face_edges[f][i]; },
      [&](int e) { return ((in >> ref::kCellEdge[e][0]) & 1) != ((in >> ref::kCellEdge[e][1]) & 1); });
}

// The 256 corner-in masks' manifold bits, as select_merge reads them (both backends).
const std::array<uint32_t, 8>& manifold_bits() {
  static const std::array<uint32_t, 8> t = [] {
    std::array<uint32_t, 8> r{};
    for (unsigned m = 0; m < 256; ++m) r[m >> 5] |= uint32_t(cube_manifold(m)) << (m & 31);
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

// The host's part of selection: the per-cell flags select_merge reads. The error terms (QEF
// residual, iso offset, fine-vertex deviation: double arithmetic over the octree's arrays and the
// trilinear field) and the size limits stay here; the merge rules are ref/select_merge's.
class Selector {
 public:
  Selector(const FieldSampler& s, const SelectionParams& p, int out1_surface)
      : s_(s), p_(p), top_(levels_of(s)), limits_(p, voxel_cells(s), top_) {
    for (int a = 0; a < 3; ++a) nv_[a] = s.volume().dims[a] - 1;
    for (int m = 0; m <= top_; ++m) {
      Grid g;
      for (int a = 0; a < 3; ++a) g.d[a] = (nv_[a] + (int64_t(1) << m) - 1) >> m;
      grids_.push_back(g);
    }
    in_.params.manifold = manifold_bits();
    for (int a = 0; a < 3; ++a) in_.params.nv[a] = uint32_t(nv_[a]);
    in_.params.out1_surface = uint32_t(out1_surface);
    in_.states = {s.sample_states(), size_t(s.ext(0) * s.ext(1) * s.ext(2))};
    in_.top = top_;
    in_.below_min.resize(size_t(top_ + 1));
    for (int m = 0; m <= top_; ++m) in_.below_min[size_t(m)] = double(int64_t(1) << m) <= p.min_size;
  }

  void set_octree_flags(const OctreeResult& o);
  void set_size_flags();
  SelectMergeInput take_input() { return std::move(in_); }

 private:
  static std::array<int64_t, 3> voxel_cells(const FieldSampler& s) {
    return {s.volume().dims[0] - 1, s.volume().dims[1] - 1, s.volume().dims[2] - 1};
  }
  static int levels_of(const FieldSampler& s) {
    const auto c = voxel_cells(s);
    return ref::octree_levels(c[0], c[1], c[2]);
  }
  double iso_offset(int m, uint32_t key, const double x[3]) const;

  const FieldSampler& s_;
  const SelectionParams& p_;
  int64_t nv_[3];
  int top_;
  SizeLimits limits_;
  std::vector<Grid> grids_;
  SelectMergeInput in_;  // in_.flags[m ≥ 1]: flags per cell
};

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

void Selector::set_octree_flags(const OctreeResult& o) {
  in_.flags.assign(size_t(top_ + 1), {});
  const double* sp = s_.volume().spacing.data();
  if (p_.error == ErrorMeasure::qef && !o.levels.empty() && o.levels[0].x.size() != o.levels[0].key.size())
    throw internal_error("leaf selection: the octree's level-0 minimisers are gone");
  std::vector<double> child_err, err;  // QEF E* of the level below and this one, by octree index
  for (int m = 1; m <= top_; ++m) {
    in_.flags[size_t(m)].assign(grids_[size_t(m)].size(), 0);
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
          // The eigen-solve and the walk over the fine cells only where the cheaper terms leave
          // the cell within tolerance.
          if (err[i] <= p_.tol) err[i] = std::max(err[i], fine_vertex_deviation(o.levels[0], L, m, i, sp));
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
      in_.flags[size_t(m)][g.at(a, b, c)] = uint8_t((L.safe[i] & 3u) | (err[i] <= p_.tol ? ref::kSelErrOk : 0u));
    }
    child_err.swap(err);
  }
}

// kSelTooBig where a level-m cell is larger than --max-size, a --refine box or the size field
// allow (after set_octree_flags).
void Selector::set_size_flags() {
  for (int m = 1; m <= top_; ++m) {
    if (!limits_.limits_level(m)) continue;
    const Grid& g = grids_[size_t(m)];
    parallel_slabs(size_t(g.d[2]), thread_count(), [&](int, size_t cb, size_t ce) {
      for (int64_t c = int64_t(cb); c < int64_t(ce); ++c)
        for (int64_t b = 0; b < g.d[1]; ++b)
          for (int64_t a = 0; a < g.d[0]; ++a)
            if (limits_.too_big(m, a, b, c)) in_.flags[size_t(m)][g.at(a, b, c)] |= uint8_t(ref::kSelTooBig);
    });
  }
}

// The leaf level of every extended voxel cell: each voxel cell lies in the largest unblocked cell
// whose parent is blocked (or that is the root).
LeafSelection top_down(const SelectMasks& mask, const FieldSampler& s, int top) {
  LeafSelection r;
  const int64_t ex = s.ext(0) - 1, ey = s.ext(1) - 1, ez = s.ext(2) - 1;  // extended cells
  r.levels.assign(size_t(ex * ey * ez), uint8_t(kDepth));
  r.chosen.assign(size_t(top + 1), 0);
  std::vector<Grid> grids;
  for (int m = 0; m <= top; ++m) {
    Grid g;
    for (int a = 0; a < 3; ++a) g.d[a] = (s.volume().dims[a] - 1 + (int64_t(1) << m) - 1) >> m;
    grids.push_back(g);
  }
  // The chosen cells are disjoint (a chosen cell's parent is blocked, its children are not chosen),
  // so z-slabs of each level fill the voxel levels in parallel; counts add up per slab.
  const int slabs = thread_count();
  for (int m = top; m >= 1; --m) {
    const Grid& g = grids[size_t(m)];
    const int64_t sz = int64_t(1) << m;
    std::vector<size_t> chosen(size_t(slabs), 0);
    parallel_slabs(size_t(g.d[2]), slabs, [&](int t, size_t cb, size_t ce) {
      for (int64_t c = int64_t(cb); c < int64_t(ce); ++c)
        for (int64_t b = 0; b < g.d[1]; ++b)
          for (int64_t a = 0; a < g.d[0]; ++a) {
            if (mask[size_t(m)][g.at(a, b, c)] & ref::kSelBlocked) continue;
            if (m < top && !(mask[size_t(m + 1)][grids[size_t(m + 1)].at(a >> 1, b >> 1, c >> 1)] & ref::kSelBlocked))
              continue;
            ++chosen[size_t(t)];
            for (int64_t k = c * sz + 1; k <= (c + 1) * sz; ++k)
              for (int64_t j = b * sz + 1; j <= (b + 1) * sz; ++j)
                std::fill_n(&r.levels[size_t((a * sz + 1) + ex * (j + ey * k))], sz, uint8_t(kDepth + m));
          }
    });
    for (size_t n : chosen) r.chosen[size_t(m)] += n;
  }
  return r;
}

}  // namespace

double fine_vertex_deviation(const OctreeLevel& fine, const OctreeLevel& L, int m, size_t i, const double spacing[3]) {
  const double* q = &L.qef[i * ref::kQefStride];
  if (!(q[13] > 0)) return 0;
  double w[3], v[3][3];
  eigen_sym3(q, w, v);  // AᵀA of the normals: its top eigenvector is their main direction
  const int t = w[0] >= w[1] ? (w[0] >= w[2] ? 0 : 2) : (w[1] >= w[2] ? 1 : 2);
  const double n[3] = {v[0][t] * spacing[0], v[1][t] * spacing[1], v[2][t] * spacing[2]};  // index → physical
  uint32_t a, b, c;
  ref::morton_decode(L.key[i], a, b, c);
  const double s = double(int64_t(1) << m);
  const double x0[3] = {double(a) * s + L.x[i], double(b) * s + L.y[i], double(c) * s + L.z[i]};
  // The cell's level-0 descendants are the keys [key << 3m, (key + 1) << 3m), contiguous.
  const uint64_t k0 = uint64_t(L.key[i]) << (3 * m), k1 = (uint64_t(L.key[i]) + 1) << (3 * m);
  double worst = 0;
  for (auto it = std::lower_bound(fine.key.begin(), fine.key.end(), uint32_t(k0)); it != fine.key.end() && *it < k1; ++it) {
    const size_t j = size_t(it - fine.key.begin());
    ref::morton_decode(*it, a, b, c);
    const double d = n[0] * (double(a) + fine.x[j] - x0[0]) + n[1] * (double(b) + fine.y[j] - x0[1]) +
                     n[2] * (double(c) + fine.z[j] - x0[2]);
    worst = std::max(worst, std::abs(d));
  }
  return worst / std::cbrt(spacing[0] * spacing[1] * spacing[2]);  // physical → voxels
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

SelectMergeInput select_merge_input(const FieldSampler& sampler, const OctreeResult& octree,
                                    const SelectionParams& params, int out1_surface) {
  check_size_field(params, sampler.volume().dims);
  Selector sel(sampler, params, out1_surface);
  sel.set_octree_flags(octree);
  sel.set_size_flags();
  return sel.take_input();
}

LeafSelection select_leaves(const FieldSampler& sampler, const OctreeResult& octree, const SelectionParams& params,
                            int out1_surface, BackendChoice& backend) {
  const SelectMergeInput in = select_merge_input(sampler, octree, params, out1_surface);
  LeafSelection r = top_down(run_select_merge(in, backend), sampler, in.top);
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
