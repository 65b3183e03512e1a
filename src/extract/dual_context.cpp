#include "extract/dual_context.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/error.hpp"
#include "core/memory.hpp"
#include "core/parallel.hpp"
#include "core/qef.hpp"
#include "octree/ref/qef_solve.hpp"

namespace ivmesh {

namespace {

// A dense id table of n entries, all "none" (huge pages advised when it is big).
void fill_none(std::vector<uint32_t>& v, size_t n) {
  if (v.size() >= n) return;
  reserve_huge(v, n);
  v.resize(n, ~0u);
}

// Vertex identities for the global-id merge: lattice points (samples included) by their point key,
// leaves' minimisers by their leaf key with the top bit set (pack21 uses 63 bits).
constexpr uint64_t kLeafIdentity = uint64_t(1) << 63;
uint64_t leaf_identity(const Leaf& l) { return leaf_key(l) | kLeafIdentity; }
LPoint sample_point(int64_t i, int64_t j, int64_t k) {
  return {int32_t(i * kVoxel), int32_t(j * kVoxel), int32_t(k * kVoxel)};
}

}  // namespace

DualContext::DualContext(const LeafSet& leaves, Mesh& mesh, const CellMinimizers* pre, const LevelMinimizers* coarse)
    : L_(leaves), mesh_(&mesh), whole_(true), pre_(pre), coarse_(coarse), cell_size_(&own_cell_size_) {
  const FieldSampler& S = sampler();
  for (int a = 0; a < 3; ++a) nc_[a] = L_.cells(a), ns_[a] = S.ext(a);
  nc01_ = size_t(nc_[0] * nc_[1]), ns01_ = size_t(ns_[0] * ns_[1]);
  const size_t ncell = nc01_ * size_t(nc_[2]);
  resize_huge(own_mask_, ncell);
  own_irregular_.assign((ncell + 63) / 64, 0);
  // In-corner masks from the sample states, row by row (slabs of z in parallel).
  const uint8_t* st = S.sample_states();
  const int64_t sx = ns_[0], sxy = ns_[0] * ns_[1];
  parallel_slabs(size_t(nc_[2]), thread_count(), [&](int, size_t kb, size_t ke) {
    for (int64_t k = int64_t(kb); k < int64_t(ke); ++k) {
      for (int64_t j = 0; j < nc_[1]; ++j) {
        const uint8_t* __restrict r00 = st + j * sx + k * sxy;
        const uint8_t *__restrict r10 = r00 + sx, *__restrict r01 = r00 + sxy, *__restrict r11 = r00 + sx + sxy;
        uint8_t* __restrict out = &own_mask_[cell_index(0, j, k)];
        const uint8_t in = st_in;
        const int64_t nx = nc_[0];
        for (int64_t i = 0; i < nx; ++i) {  // byte arithmetic only, so it vectorises
          const uint8_t b0 = r00[i] == in, b1 = r00[i + 1] == in, b2 = r10[i] == in, b3 = r10[i + 1] == in;
          const uint8_t b4 = r01[i] == in, b5 = r01[i + 1] == in, b6 = r11[i] == in, b7 = r11[i + 1] == in;
          out[i] = uint8_t(b0 | (b1 << 1) | (b2 << 2) | (b3 << 3) | (b4 << 4) | (b5 << 5) | (b6 << 6) | (b7 << 7));
        }
      }
    }
  });
  // Overridden sample points (tie-breaks, well-composed flips) change the masks of the cells around them.
  for (const LPoint& p : states().points()) {
    if (((p.x | p.y | p.z) & (kVoxel - 1)) != 0) continue;
    const int64_t i = p.x >> kDepth, j = p.y >> kDepth, k = p.z >> kDepth;
    for (int c = 0; c < 8; ++c) {
      const int64_t ci = i - 1 + (c & 1), cj = j - 1 + ((c >> 1) & 1), ck = k - 1 + ((c >> 2) & 1);
      if (ci < 0 || cj < 0 || ck < 0 || ci >= nc_[0] || cj >= nc_[1] || ck >= nc_[2]) continue;
      const int bit = (1 - (c & 1)) | (1 - ((c >> 1) & 1)) << 1 | (1 - ((c >> 2) & 1)) << 2;
      uint8_t& m = own_mask_[cell_index(ci, cj, ck)];
      m = uint8_t((m & ~(1 << bit)) | ((states().state(p) == st_in) << bit));
    }
  }
  // Cells within one cell of a split voxel are not plain (see plain()).
  if (std::getenv("IVMESH_NO_PLAIN_CELLS")) std::fill(own_irregular_.begin(), own_irregular_.end(), ~uint64_t(0));
  for (const Leaf& l : L_.splits()) {
    if (l.level != kDepth) continue;
    const int64_t i = l.x >> kDepth, j = l.y >> kDepth, k = l.z >> kDepth;
    for (int64_t dk = -1; dk <= 1; ++dk)
      for (int64_t dj = -1; dj <= 1; ++dj)
        for (int64_t di = -1; di <= 1; ++di) {
          const int64_t a = i + di, b = j + dj, c = k + dk;
          if (a < 0 || b < 0 || c < 0 || a >= nc_[0] || b >= nc_[1] || c >= nc_[2]) continue;
          const size_t cell = cell_index(a, b, c);
          own_irregular_[cell >> 6] |= uint64_t(1) << (cell & 63);
        }
  }
  global_ids_ = L_.has_coarse();
  if (global_ids_) mark_beside_coarse();
  mask_ = own_mask_.data();
  irregular_ = own_irregular_.data();
  beside_coarse_ = global_ids_ ? own_beside_coarse_.data() : nullptr;
}

// Voxel leaves with a coarse leaf among their 26 neighbours take the general path (their rings
// hold bigger leaves). A bigger neighbour puts no point on a leaf's boundary, so their kinds and
// minimisers stay those of plain voxel cells.
void DualContext::mark_beside_coarse() {
  own_beside_coarse_.assign(own_irregular_.size(), 0);
  parallel_slabs(size_t(nc_[2]), thread_count(), [&](int, size_t kb, size_t ke) {
    for (int64_t k = int64_t(kb); k < int64_t(ke); ++k)
      for (int64_t j = 0; j < nc_[1]; ++j)
        for (int64_t i = 0; i < nc_[0]; ++i) {
          if (L_.voxel_level(i, j, k) > kDepth) continue;  // the walk reaches it through its leaf
          bool beside = false;
          for (int64_t dk = -1; dk <= 1 && !beside; ++dk)
            for (int64_t dj = -1; dj <= 1 && !beside; ++dj)
              for (int64_t di = -1; di <= 1 && !beside; ++di) {
                const int64_t a = i + di, b = j + dj, c = k + dk;
                if (a < 0 || b < 0 || c < 0 || a >= nc_[0] || b >= nc_[1] || c >= nc_[2]) continue;
                beside = L_.voxel_level(a, b, c) > kDepth;
              }
          if (beside) {
            const size_t cell = cell_index(i, j, k);
            // Slabs of z own whole 64-bit words only where a layer is a multiple of 64 cells.
            __atomic_fetch_or(&own_beside_coarse_[cell >> 6], uint64_t(1) << (cell & 63), __ATOMIC_RELAXED);
          }
        }
  });
}

DualContext::DualContext(const DualContext& whole, SlabWorker)
    : L_(whole.L_), mesh_(nullptr), whole_(false), global_ids_(whole.global_ids_), pre_(whole.pre_),
      coarse_(whole.coarse_), cell_size_(&own_cell_size_),
      nc01_(whole.nc01_), ns01_(whole.ns01_), mask_(whole.mask_), irregular_(whole.irregular_),
      beside_coarse_(whole.beside_coarse_) {
  for (int a = 0; a < 3; ++a) nc_[a] = whole.nc_[a], ns_[a] = whole.ns_[a];
}

void DualContext::set_range(int64_t k0, int64_t k1) {
  slab_k0_ = k0, slab_k1_ = k1;
  sk0_ = k0;
  s_layers_ = size_t(std::min(k1, ns_[2] - 1) - k0 + 1);
  ck0_ = std::max<int64_t>(k0 - 1, 0);
  c_layers_ = size_t(std::min(k1, nc_[2] - 1) - ck0_ + 1);
  fill_none(sample_ids_, s_layers_ * ns01_);
  fill_none(cell_ids_, c_layers_ * nc01_);
}

void DualContext::begin_slab(SlabVertices& out, int64_t k0, int64_t k1) {
  slab_ = &out;
  mesh_ = &out.mesh;
  cell_size_ = &out.cell_size;
  set_range(k0, k1);
  lattice_ids_ = HashMap64();
  leaf_ids_ = HashMap64();
  five_tet_memo_ = HashMap64();
  kind_memo_ = HashMap64();
}

void DualContext::copy_edge_layers(std::vector<uint64_t>& out, int64_t sample_layer, int64_t cell_layer) const {
  out.clear();
  auto scan = [&](const std::vector<uint32_t>& ids, int64_t first, size_t layers, size_t per_layer, int64_t layer,
                  uint64_t slot0) {
    if (layer < first || layer >= first + int64_t(layers)) return;
    const uint32_t* p = ids.data() + per_layer * size_t(layer - first);
    for (size_t i = 0; i < per_layer; ++i)
      if (p[i] != ~0u) out.push_back((slot0 + i) << 32 | p[i]);
  };
  scan(sample_ids_, sk0_, s_layers_, ns01_, sample_layer, 0);
  scan(cell_ids_, ck0_, c_layers_, nc01_, cell_layer, ns01_);
  scan(cell_ids_, ck0_, c_layers_, nc01_, cell_layer + 1, ns01_ + nc01_);
}

void DualContext::end_slab() {
  SlabVertices& out = *slab_;
  if (!global_ids_) {
    copy_edge_layers(out.edge_ids[0], slab_k0_, slab_k0_ - 1);
    copy_edge_layers(out.edge_ids[1], slab_k1_, slab_k1_ - 1);
  }
  for (uint32_t s : touched_samples_) sample_ids_[s] = ~0u;
  for (uint32_t c : touched_cells_) cell_ids_[c] = ~0u;
  touched_samples_.clear();
  touched_cells_.clear();
  out.lattice_ids = std::move(lattice_ids_);
  out.leaf_ids = std::move(leaf_ids_);
  lattice_ids_ = HashMap64();
  leaf_ids_ = HashMap64();
  slab_ = nullptr;
  mesh_ = nullptr;
  cell_size_ = &own_cell_size_;
}

void SlabVertices::clear() {
  for (auto* v : {&mesh.tets, &mesh.hexes, &mesh.tris, &mesh.quads}) v->clear();
  for (auto* v : {&mesh.tet_region, &mesh.hex_region, &mesh.tri_tag, &mesh.quad_tag}) v->clear();
  mesh.x.clear(), mesh.y.clear(), mesh.z.clear();
  cell_size.clear();
  edge_ids[0].clear(), edge_ids[1].clear();
  lattice_ids = HashMap64(), leaf_ids = HashMap64();
  split_key.clear(), split_local.clear(), split_is_leaf.clear();
  identity.clear();
  global.clear();
}

void DualContext::reserve_vertices(size_t n) {
  for (auto* v : {&mesh_->x, &mesh_->y, &mesh_->z}) reserve_huge(*v, v->size() + n);
  reserve_huge(*cell_size_, cell_size_->size() + n);
}

// Coarse leaves reach past the slab below (up to their own size), so each vertex is looked up by
// its identity among all committed ones: the first slab that uses a vertex numbers it, in its
// first-use order, which is again the numbering of one sequential walk.
void DualContext::commit_slab_global(SlabVertices& cur) {
  Mesh& m = *mesh_;
  const size_t n = cur.mesh.num_vertices();
  if (cur.identity.size() != n) throw internal_error("slab extraction: a vertex without identity");
  cur.global.resize(n);
  size_t g = m.num_vertices();
  for (size_t v = 0; v < n; ++v) {
    const auto [id, fresh] = global_map_.insert(cur.identity[v], uint32_t(g));
    cur.global[v] = id;
    if (!fresh) continue;
    if (++g >= size_t(~0u)) throw resource_error("mesh too large: more than 2^32 - 1 vertices");
    m.x.push_back(cur.mesh.x[v]), m.y.push_back(cur.mesh.y[v]), m.z.push_back(cur.mesh.z[v]);
    cell_size_->push_back(cur.cell_size[v]);
  }
}

void DualContext::commit_slab(SlabVertices& cur, const SlabVertices* below) {
  if (global_ids_) return commit_slab_global(cur);
  // (local id, local id in the slab below) of the vertices both use, by local id.
  std::vector<std::pair<uint32_t, uint32_t>> shared;
  if (below) {
    const std::vector<uint64_t>&a = cur.edge_ids[0], &b = below->edge_ids[1];
    for (size_t i = 0, j = 0; i < a.size() && j < b.size();) {
      const uint64_t sa = a[i] >> 32, sb = b[j] >> 32;
      if (sa < sb) ++i;
      else if (sb < sa) ++j;
      else shared.emplace_back(uint32_t(a[i++]), uint32_t(b[j++]));
    }
    for (size_t n = 0; n < cur.split_key.size(); ++n) {
      const uint32_t id = (cur.split_is_leaf[n] ? below->leaf_ids : below->lattice_ids).find(cur.split_key[n]);
      if (id != ~0u) shared.emplace_back(cur.split_local[n], id);
    }
    std::sort(shared.begin(), shared.end());
  }
  Mesh& m = *mesh_;
  const size_t n = cur.mesh.num_vertices(), fresh = n - shared.size();
  size_t g = m.num_vertices();
  if (g + fresh >= size_t(~0u)) throw resource_error("mesh too large: more than 2^32 - 1 vertices");
  for (auto* v : {&m.x, &m.y, &m.z}) grow_huge(*v, fresh);
  grow_huge(*cell_size_, fresh);
  cur.global.resize(n);
  for (size_t v = 0, k = 0; v < n; ++v) {
    if (k < shared.size() && shared[k].first == v) {
      cur.global[v] = below->global[shared[k++].second];
      continue;
    }
    cur.global[v] = uint32_t(g++);
    m.x.push_back(cur.mesh.x[v]), m.y.push_back(cur.mesh.y[v]), m.z.push_back(cur.mesh.z[v]);
    cell_size_->push_back(cur.cell_size[v]);
  }
}

uint32_t DualContext::sample_vertex_slow(size_t index) {
  if (whole_ && s_layers_ == 0) {  // whole grid: the tables are made on first use
    set_range(0, nc_[2]);
    return sample_vertex_at(index);
  }
  if (global_ids_ && slab_) {  // beyond the slab's dense layers (a coarse leaf's reach): by key
    const int64_t k = int64_t(index / ns01_), j = int64_t(index % ns01_) / ns_[0], i = int64_t(index % ns01_) % ns_[0];
    const uint64_t key = point_key(sample_point(i, j, k));
    const uint32_t found = lattice_ids_.find(key);
    if (found != ~0u) return found;
    const Vec3 x(double(i - 1), double(j - 1), double(k - 1));
    const uint32_t id = add_vertex(x, false, x, 0, key);
    lattice_ids_.insert(key, id);
    return id;
  }
  throw internal_error("extraction reached sample layer " + std::to_string(index / ns01_) + " outside its slab");
}

uint32_t DualContext::cell_minimizer_slow(size_t index) {
  if (whole_ && c_layers_ == 0) {
    set_range(0, nc_[2]);
    return cell_minimizer_at(index);
  }
  if (global_ids_ && slab_) {  // beyond the slab's dense layers: by key
    const uint64_t key = leaf_key(voxel_leaf(index));
    const uint32_t found = leaf_ids_.find(key);
    if (found != ~0u) return found;
    const uint32_t id = make_cell_minimizer(index);
    leaf_ids_.insert(key, id);
    return id;
  }
  throw internal_error("extraction reached cell layer " + std::to_string(index / nc01_) + " outside its slab");
}

uint32_t DualContext::new_sample(size_t index, size_t slot) {
  const int64_t k = int64_t(index / ns01_), j = int64_t(index % ns01_) / ns_[0], i = int64_t(index % ns01_) % ns_[0];
  const Vec3 x(double(i - 1), double(j - 1), double(k - 1));
  const uint32_t id = add_vertex(x, false, x, 0, point_key(sample_point(i, j, k)));
  sample_ids_[slot] = id;
  if (slab_) touched_samples_.push_back(uint32_t(slot));
  return id;
}

Leaf DualContext::voxel_leaf(size_t index) const {
  const int64_t k = int64_t(index / nc01_), j = int64_t(index % nc01_) / nc_[0], i = int64_t(index % nc01_) % nc_[0];
  return Leaf{int32_t(i * kVoxel), int32_t(j * kVoxel), int32_t(k * kVoxel), kDepth};
}

uint32_t DualContext::new_cell_minimizer(size_t index, size_t slot) {
  const uint32_t id = make_cell_minimizer(index);
  cell_ids_[slot] = id;
  if (slab_) touched_cells_.push_back(uint32_t(slot));
  return id;
}

uint32_t DualContext::make_cell_minimizer(size_t index) {
  const Leaf l = voxel_leaf(index);
  uint32_t id;
  // The backend's minimiser where the cell has the corners it saw and no midpoints on its edges
  // (then its QEF data are the same 12 edges): the same on every backend and on both paths.
  const int64_t p = pre_ ? pre_->find(index) : -1;
  const bool same = p >= 0 && pre_->mask[size_t(p)] == mask(index);
  auto precomputed = [&] {
    const Vec3 x(pre_->x[size_t(p)], pre_->y[size_t(p)], pre_->z[size_t(p)]);
    return add_vertex(x, true, lattice_to_index(l.corner()) + Vec3(0.5, 0.5, 0.5), 1.0, leaf_identity(l));
  };
  if (regular(index)) {
    id = same ? precomputed() : solve_minimizer(l, nullptr);
  } else {
    const LeafBoundary B = L_.boundary(l);
    id = same && B.npoints == 8 ? precomputed() : solve_minimizer(l, &B);
  }
  return id;
}

// Corners decide unless they all agree and a smaller neighbour puts points (split-edge midpoints,
// split-face centres) on the leaf's boundary: a leaf with out corners and an in point on its face
// (or the reverse) is a boundary leaf, and the rings around that face expect its minimiser.
// Sub-voxel leaves are memoised whatever their kind (their corner states are trilinear values).
LeafKind DualContext::kind_from_boundary(const Leaf& l) const {
  const uint64_t key = leaf_key(l);
  const uint32_t memo = kind_memo_.find(key);
  if (memo != ~0u) return LeafKind(memo);
  if (l.level != kDepth) {
    const int n = L_.in_corners(l);
    if (n != 0 && n != 8) {
      kind_memo_.insert(key, uint32_t(LeafKind::boundary));
      return LeafKind::boundary;
    }
    // A coarse leaf with agreeing corners is uniform (leaf selection merged all its samples'
    // states), and the points finer neighbours put on its boundary are samples of it (2:1
    // balance): only a tie-break override can make one differ.
    if (l.level > kDepth && states().empty()) return n == 8 ? LeafKind::interior : LeafKind::empty;
  }
  const LeafBoundary B = L_.boundary(l);
  bool any_in = false, any_out = false;
  for (int p = 0; p < B.npoints; ++p) (B.state[size_t(p)] == st_in ? any_in : any_out) = true;
  const LeafKind k = any_in && any_out ? LeafKind::boundary : (any_in ? LeafKind::interior : LeafKind::empty);
  kind_memo_.insert(key, uint32_t(k));
  return k;
}

uint32_t DualContext::add_vertex(Vec3 p, bool movable, Vec3 anchor, double cell_size, uint64_t identity) {
  (void)movable, (void)anchor;  // both follow from the cell size (see cell_sizes)
  if (global_ids_ && slab_) slab_->identity.push_back(identity);
  const uint32_t id = mesh_->add_vertex(p.x, p.y, p.z);
  cell_size_->push_back(float(cell_size));
  return id;
}

uint32_t DualContext::split_lattice_vertex(const LPoint& p) {
  const uint64_t key = point_key(p);
  const uint32_t found = lattice_ids_.find(key);
  if (found != ~0u) return found;
  if (slab_ && !global_ids_ && (p.z < (slab_k0_ - 1) * kVoxel || p.z > (slab_k1_ + 1) * kVoxel))
    throw internal_error("extraction reached a lattice point outside its slab");
  const Vec3 x = lattice_to_index(p);
  const uint32_t id = add_vertex(x, false, x, 0, key);
  lattice_ids_.insert(key, id);
  if (slab_ && !global_ids_) slab_->split_key.push_back(key), slab_->split_local.push_back(id), slab_->split_is_leaf.push_back(0);
  return id;
}

uint32_t DualContext::minimizer(const Leaf& l) {
  if (l.level == kDepth) return cell_minimizer(l.x >> kDepth, l.y >> kDepth, l.z >> kDepth);
  const uint64_t key = leaf_key(l);
  const uint32_t found = leaf_ids_.find(key);
  if (found != ~0u) return found;
  if (slab_ && !global_ids_ && ((l.z >> kDepth) < slab_k0_ - 1 || (l.z >> kDepth) > slab_k1_))
    throw internal_error("extraction reached a leaf outside its slab");
  uint32_t id;
  Vec3 x;
  // A coarse leaf takes its octree cell's minimiser: the QEF of all its voxel edges' Hermite data.
  if (l.level > kDepth && coarse_ && coarse_->find(l, x)) {
    const double size = double(l.size()) / kVoxel;
    id = add_vertex(x, true, lattice_to_index(l.corner()) + Vec3(0.5 * size, 0.5 * size, 0.5 * size), size,
                    leaf_identity(l));
  } else {
    const LeafBoundary B = L_.boundary(l);
    id = solve_minimizer(l, &B);
  }
  leaf_ids_.insert(key, id);
  if (slab_ && !global_ids_) slab_->split_key.push_back(key), slab_->split_local.push_back(id), slab_->split_is_leaf.push_back(1);
  return id;
}

// The QEF minimiser over the Hermite data of the leaf's boundary edges: its minimal edges from
// `generic`, or, for a regular voxel cell (nullptr), its own 12 edges.
uint32_t DualContext::solve_minimizer(const Leaf& l, const LeafBoundary* generic) {
  const FieldSampler& S = sampler();
  const Vec3 corner = lattice_to_index(l.corner());
  const double size = double(l.size()) / kVoxel;
  const auto& sp = S.volume().spacing;
  Qef q;
  // A leaf beyond the last sample plane along an axis (in the pad, under the cap) sees the field
  // clamped to that plane, constant along the axis: its isosurface normals lose that component,
  // so the rim where the surface meets the cap lies on the clamped field's isosurface.
  bool beyond[3];
  for (int a = 0; a < 3; ++a)
    beyond[a] = corner[a] + size <= 0 || corner[a] >= double(S.volume().dims[a] - 1);
  const bool any_beyond = beyond[0] || beyond[1] || beyond[2];
  auto add = [&](const LPoint& in, const LPoint& out) {
    Hermite h = S.crossing(in, out, states().state(out));
    if (any_beyond && (h.tag == st_out1 || h.tag == st_out2)) {
      for (int a = 0; a < 3; ++a)
        if (beyond[a]) h.normal[a] = 0;
      const double len = norm(h.normal);
      if (!(len > 1e-6)) return;
      h.normal = (1.0 / len) * h.normal;
    }
    const Vec3 rel = h.pos - corner;
    q.add({rel.x * sp[0], rel.y * sp[1], rel.z * sp[2]}, h.normal);
  };
  if (generic) {
    const LeafBoundary& B = *generic;
    for (int e = 0; e < B.nedges; ++e) {
      const uint8_t a = B.edge[size_t(e)][0], b = B.edge[size_t(e)][1];
      const bool ia = B.state[a] == st_in, ib = B.state[b] == st_in;
      if (ia != ib) ia ? add(B.point[a], B.point[b]) : add(B.point[b], B.point[a]);
    }
  } else {
    // The 12 edges in the order LeafSet::boundary lists them (axis a; then the b, c offsets).
    static constexpr int kEdge[12][2] = {{0, 1}, {4, 5}, {2, 3}, {6, 7}, {0, 2}, {1, 3},
                                         {4, 6}, {5, 7}, {0, 4}, {2, 6}, {1, 5}, {3, 7}};
    const unsigned m = mask_[cell_index(l.x >> kDepth, l.y >> kDepth, l.z >> kDepth)];
    auto corner_point = [&](int c) {
      return LPoint{l.x + (c & 1) * kVoxel, l.y + ((c >> 1) & 1) * kVoxel, l.z + ((c >> 2) & 1) * kVoxel};
    };
    bool in[8];
    for (int c = 0; c < 8; ++c) in[c] = ((m >> c) & 1u) != 0;
    for (int e = 0; e < 12; ++e) {
      const int c0 = kEdge[e][0], c1 = kEdge[e][1];
      if (in[c0] == in[c1]) continue;
      if (in[c0]) add(corner_point(c0), corner_point(c1));
      else add(corner_point(c1), corner_point(c0));
    }
  }
  const double ext[3] = {size * sp[0], size * sp[1], size * sp[2]};
  // Constrained to the cell shrunk by a margin: minimisers of neighbouring cells pressed onto their
  // shared face or edge would make slivers that no move inside the cells repairs.
  const double m = ref::kCellMargin;  // the same margin as the voxel-cell kernels' qef_solve
  Vec3 x = q.solve_in_box({m * ext[0], m * ext[1], m * ext[2]}, {(1 - m) * ext[0], (1 - m) * ext[1], (1 - m) * ext[2]}, 0.1);
  x = {x.x / sp[0], x.y / sp[1], x.z / sp[2]};
  if (!(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z))) {
    const Vec3 mp = q.mass_point();
    x = {mp.x / sp[0], mp.y / sp[1], mp.z / sp[2]};
  }
  // Keep it strictly inside the cell so no element degenerates onto a cell face.
  const double eps = 1e-4 * size;
  for (int a = 0; a < 3; ++a) x[a] = std::clamp(x[a], eps, size - eps);
  const Vec3 centre = corner + Vec3(0.5 * size, 0.5 * size, 0.5 * size);
  return add_vertex(corner + x, true, centre, size, leaf_identity(l));
}

bool DualContext::five_tet(const Leaf& l) {
  if (plain(l)) return true;  // no smaller leaf within one cell
  const uint64_t key = leaf_key(l);
  const uint32_t found = five_tet_memo_.find(key);
  if (found != ~0u) return found != 0;
  bool ok = true;
  for (int n = 0; n < 3 && ok; ++n)
    for (int side = -1; side <= 1 && ok; side += 2) {
      const Leaf nb = L_.face_neighbour(l, n, side);
      if (nb.valid() && nb.level < l.level) ok = false;
    }
  const int32_t s = l.size();
  for (int a = 0; a < 3 && ok; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int ib = 0; ib < 2 && ok; ++ib)
      for (int ic = 0; ic < 2 && ok; ++ic) {
        LPoint p = l.corner();
        p[b] += ib * s;
        p[c] += ic * s;
        if (L_.edge_split(p, a, s)) ok = false;
      }
  }
  five_tet_memo_.insert(key, ok ? 1u : 0u);
  return ok;
}

bool DualContext::apex(const Leaf& l, uint32_t& vertex) {
  switch (kind(l)) {
    case LeafKind::boundary: vertex = minimizer(l); return true;
    case LeafKind::interior:
      if (five_tet(l)) return false;
      {
        const int32_t h = l.size() / 2;
        vertex = lattice_vertex({l.x + h, l.y + h, l.z + h});
      }
      return true;
    case LeafKind::empty: return false;
  }
  return false;
}

// Whether a plain cell lies on either side of the voxel face (normal n, lowest corner f0): then
// no leaf around the face's edges is split, so they have no midpoints.
bool DualContext::beside_plain(int n, const LPoint& f0) const {
  for (int64_t d = -1; d <= 0; ++d) {  // the cell below the face, then the one above
    int64_t q[3] = {f0.x >> kDepth, f0.y >> kDepth, f0.z >> kDepth};
    q[n] += d;
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && q[a] >= 0 && q[a] < nc_[a];
    if (inside && plain(cell_index(q[0], q[1], q[2]))) return true;
  }
  return false;
}

int DualContext::face_triangles(int n, const LPoint& f0, int32_t s, Tri3 out[8]) {
  const int u = (n + 1) % 3, v = (n + 2) % 3;
  auto at = [&](int32_t du, int32_t dv) {
    LPoint p = f0;
    p[u] += du;
    p[v] += dv;
    return p;
  };
  // Boundary cycle, counter-clockwise about +n, with midpoints of split edges.
  const int32_t cu[4] = {0, s, s, 0}, cv[4] = {0, 0, s, s};
  LPoint cyc[8];
  int len = 0;
  bool any_mid = false;
  const bool unsplit = s == kVoxel && beside_plain(n, f0);
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) % 4;
    cyc[len++] = at(cu[i], cv[i]);
    const int axis = cu[i] != cu[j] ? u : v;
    LPoint lo = at(std::min(cu[i], cu[j]), std::min(cv[i], cv[j]));
    if (!unsplit && L_.edge_split(lo, axis, s)) {
      cyc[len++] = at((cu[i] + cu[j]) / 2, (cv[i] + cv[j]) / 2);
      any_mid = true;
    }
  }
  if (any_mid) {
    const LPoint c = at(s / 2, s / 2);
    for (int i = 0; i < len; ++i) out[i] = Tri3{{c, cyc[i], cyc[(i + 1) % len]}};
    return len;
  }
  // Unsplit: choose the diagonal.
  int64_t q[3] = {2 * int64_t(f0.x) + s, 2 * int64_t(f0.y) + s, 2 * int64_t(f0.z) + s};
  q[n] = 2 * int64_t(f0[n]);
  int64_t qlo[3] = {q[0], q[1], q[2]}, qhi[3] = {q[0], q[1], q[2]};
  qlo[n] -= 1;
  qhi[n] += 1;
  const Leaf sides[2] = {L_.locate(qlo[0], qlo[1], qlo[2]), L_.locate(qhi[0], qhi[1], qhi[2])};
  bool parity = false;
  uint32_t apexes[2];
  bool has_apex[2] = {false, false};
  for (int k = 0; k < 2; ++k) {
    if (!sides[k].valid()) continue;
    if (kind(sides[k]) == LeafKind::interior && five_tet(sides[k])) parity = true;
    else has_apex[k] = apex(sides[k], apexes[k]);
  }
  // Diagonal 0: cyc[0]–cyc[2]; diagonal 1: cyc[1]–cyc[3].
  const Tri3 d0[2] = {{{cyc[0], cyc[1], cyc[2]}}, {{cyc[0], cyc[2], cyc[3]}}};
  const Tri3 d1[2] = {{{cyc[0], cyc[1], cyc[3]}}, {{cyc[1], cyc[2], cyc[3]}}};
  bool use1;
  if (parity || (!has_apex[0] && !has_apex[1])) {
    // The diagonal through the corners of even global parity at this face's scale.
    const int64_t par = (int64_t(cyc[0].x) / s + int64_t(cyc[0].y) / s + int64_t(cyc[0].z) / s) & 1;
    use1 = par != 0;
  } else {
    auto worst = [&](const Tri3* t) {
      double w = 1e300;
      for (int k = 0; k < 2; ++k) {
        if (!has_apex[k]) continue;
        const Vec3 a = position(apexes[k]);
        for (int i = 0; i < 2; ++i) {
          const Vec3 p0 = lattice_to_index(t[i].p[0]), p1 = lattice_to_index(t[i].p[1]), p2 = lattice_to_index(t[i].p[2]);
          // Low side cones see the face from below (+n outward): (a, p0, p1, p2); high side reversed.
          w = std::min(w, k == 0 ? joe_liu_cubed(a, p0, p1, p2) : joe_liu_cubed(a, p0, p2, p1));
        }
      }
      return w;
    };
    use1 = worst(d1) > worst(d0);
  }
  out[0] = use1 ? d1[0] : d0[0];
  out[1] = use1 ? d1[1] : d0[1];
  return 2;
}

}  // namespace ivmesh
