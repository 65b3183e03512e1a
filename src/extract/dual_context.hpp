// Shared state of the dual-contouring extractors: vertex numbering for lattice points and for
// per-leaf points (QEF minimisers, Steiner centres), the minimiser computation (DESIGN §4 QEF), and
// the face rule that makes the tetrahedralization conforming: the triangulation of every minimal
// face is a pure function of that face, so both leaves that share it produce the same triangles.
//
// Numbering is by first use: a vertex gets the next id the first time an extractor asks for it.
// Every vertex is a pure function of its identity (sample, voxel cell, sub-voxel lattice point or
// leaf), so a z-slab of cells can be extracted on its own by a slab context (numbering from 0 in
// its own first-use order, recording identities) and the slabs merged in slab order afterwards:
// a vertex takes its global id in the first slab that uses it, which is the sequential numbering
// exactly (see commit_slab).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/hash_map.hpp"
#include "core/mesh.hpp"
#include "extract/regular_minimizers.hpp"
#include "octree/leaf_selection.hpp"
#include "octree/leaf_set.hpp"

namespace ivmesh {

enum class LeafKind : uint8_t { empty, boundary, interior };

struct Tri3 {
  LPoint p[3];
};

// What a slab context leaves behind for the merge: its vertices (positions in `mesh` and cell
// sizes), the local ids of the samples and cells it shares with its neighbour slabs (the id
// tables of the layers at its low and high end), and its sub-voxel points and leaves by key.
struct SlabVertices {
  Mesh mesh;  // local vertex positions only
  std::vector<float> cell_size;
  // [0] low end, [1] high end: (slot << 32 | local id) of every vertex made for the sample layer
  // and the two cell layers there, by slot (sample layer first, then the two cell layers).
  std::vector<uint64_t> edge_ids[2];
  HashMap64 lattice_ids, leaf_ids;    // key → local id
  std::vector<uint64_t> split_key;    // sub-voxel points and leaves in creation order (not kept with
                                      // coarse leaves: `identity` serves then) ...
  std::vector<uint32_t> split_local;  // ... their local ids ...
  std::vector<uint8_t> split_is_leaf;  // ... and which table they are in
  std::vector<uint64_t> identity;     // with coarse leaves: every vertex's identity, by local id
  std::vector<uint32_t> global;       // local → global id (commit_slab)

  // Empties every array but keeps its memory, for the next slab.
  void clear();
};

class DualContext {
 public:
  // The whole grid: builds the voxel-cell masks; its vertex tables cover every cell (allocated on
  // first use) and its vertices go to `mesh`.
  // `pre`: minimisers of regular voxel cells from the octree backend (regular_minimizers.hpp), used
  // where present so the mesh is the same on every backend; null: solve every cell here.
  // `coarse`: the octree minimisers of coarse leaves (leaf_selection.hpp); a coarse leaf without one
  // is solved here from its boundary edges.
  DualContext(const LeafSet& leaves, Mesh& mesh, const CellMinimizers* pre = nullptr,
              const LevelMinimizers* coarse = nullptr);
  // A slab worker that shares `whole`'s masks (whole must outlive it); start each slab with
  // begin_slab and finish it with end_slab.
  struct SlabWorker {};
  DualContext(const DualContext& whole, SlabWorker);
  DualContext(const DualContext&) = delete;
  DualContext& operator=(const DualContext&) = delete;

  // Starts the slab of cells k0 ≤ k < k1 (z): vertices are numbered from 0 into out.mesh. A slab
  // walk reaches the samples of layers k0..k1 and the cells of layers k0−1..k1; asking for a
  // vertex beyond is an internal Error.
  void begin_slab(SlabVertices& out, int64_t k0, int64_t k1);
  void end_slab();
  // Gives the vertices of a walked slab their global ids and appends the new ones to this
  // whole-grid context's mesh and cell sizes. Call it for the slabs in order, `below`
  // being the slab committed before (nullptr for the first): a vertex the slab shares with it
  // takes the id given there, the others take the next ids in local (first-use) order, which is
  // the numbering of one sequential walk. Slabs other than the first and last must be at least
  // 3 layers thick; then only adjacent slabs share vertices. With coarse leaves every vertex is
  // matched by identity against all committed slabs instead.
  void commit_slab(SlabVertices& cur, const SlabVertices* below);

  const LeafSet& leaves() const { return L_; }
  const FieldSampler& sampler() const { return L_.sampler(); }
  const PointStates& states() const { return L_.states(); }
  Mesh& mesh() { return *mesh_; }

  // By the mask for a voxel leaf unless a smaller neighbour may put points on its boundary (inline:
  // the walk asks it of every cell); otherwise from the points on its boundary (memoised).
  LeafKind kind(const Leaf& l) const {
    if (l.level == kDepth) {
      const size_t c = cell_index(l.x >> kDepth, l.y >> kDepth, l.z >> kDepth);
      const uint8_t m = mask_[c];
      if (m != 0 && m != 255) return LeafKind::boundary;
      if (regular(c)) return m == 0 ? LeafKind::empty : LeafKind::interior;
    }
    return kind_from_boundary(l);
  }
  // Voxel cells of the extended grid: in-corner mask (bit c = corner dx | dy<<1 | dz<<2), and
  // whether no split cell lies in its 3×3×3 neighbourhood (then no smaller leaf puts points on its
  // boundary).
  size_t cell_index(int64_t i, int64_t j, int64_t k) const { return size_t(i + nc_[0] * (j + nc_[1] * k)); }
  uint8_t mask(size_t cell) const { return mask_[cell]; }
  bool regular(size_t cell) const { return ((irregular_[cell >> 6] >> (cell & 63)) & 1) == 0; }
  // A plain cell: a voxel leaf, regular, with no coarse leaf among its 26 neighbours, so its
  // neighbourhood is the uniform grid's. The case table reads such a cell's rings, owned edges and
  // faces, unsplit faces and 5-tet split off that fact instead of looking leaves up; the elements
  // are the same (IVMESH_NO_PLAIN_CELLS=1 treats no cell as plain, for comparing the two).
  bool plain(size_t cell) const {
    return regular(cell) && L_.voxel_level_at(cell) == kDepth &&
           (!beside_coarse_ || ((beside_coarse_[cell >> 6] >> (cell & 63)) & 1) == 0);
  }
  bool plain(const Leaf& l) const {
    return l.level == kDepth && plain(cell_index(l.x >> kDepth, l.y >> kDepth, l.z >> kDepth));
  }
  int64_t cells(int a) const { return nc_[a]; }
  // Vertex of the extended sample (i, j, k) (dense table).
  uint32_t sample_vertex(int64_t i, int64_t j, int64_t k) { return sample_vertex_at(size_t(i + ns_[0] * j) + ns01_ * size_t(k)); }
  // Minimiser of an unsplit voxel cell (dense table).
  uint32_t cell_minimizer(int64_t i, int64_t j, int64_t k) { return cell_minimizer_at(cell_index(i, j, k)); }
  // The same by flat index: sample i + ext(0)·(j + ext(1)·k), cell cell_index(i, j, k).
  uint32_t sample_vertex_at(size_t index) {
    const size_t s = index - size_t(sk0_) * ns01_;
    if (s >= s_layers_ * ns01_) return sample_vertex_slow(index);
    const uint32_t id = sample_ids_[s];
    return id != ~0u ? id : new_sample(index, s);
  }
  uint32_t cell_minimizer_at(size_t index) {
    const size_t c = index - size_t(ck0_) * nc01_;
    if (c >= c_layers_ * nc01_) return cell_minimizer_slow(index);
    const uint32_t id = cell_ids_[c];
    return id != ~0u ? id : new_cell_minimizer(index, c);
  }
  // The vertex of a lattice point (created on first use).
  uint32_t lattice_vertex(const LPoint& p) {
    if (((p.x | p.y | p.z) & (kVoxel - 1)) == 0) return sample_vertex(p.x >> kDepth, p.y >> kDepth, p.z >> kDepth);
    return split_lattice_vertex(p);
  }
  // The QEF minimiser of a boundary leaf (created on first use).
  uint32_t minimizer(const Leaf& l);
  // Whether an interior leaf is split into 5 tets (no smaller leaf touches it) or coned to its centre.
  bool five_tet(const Leaf& l);
  // The apex a leaf cones its faces to: minimiser (boundary), centre (Steiner interior), or none.
  bool apex(const Leaf& l, uint32_t& vertex);
  Vec3 position(uint32_t v) const { return {mesh_->x[v], mesh_->y[v], mesh_->z[v]}; }

  // Triangles of the minimal face with normal axis n, lowest corner f0 and size s, oriented with
  // normal +n. The diagonal of an unsplit face follows the global parity when a 5-tet leaf touches
  // it and otherwise the better worst Joe-Liu of the cones on both sides; faces with midpoints on
  // their edges are fanned from the face centre.
  int face_triangles(int n, const LPoint& f0, int32_t s, Tri3 out[8]);
  bool beside_plain(int n, const LPoint& f0) const;  // a plain cell on a side of this voxel face

  // Per vertex: the edge of the leaf whose minimiser it is (index units, a power of two), 0 for
  // lattice points. Minimisers lie strictly inside their leaf, so the leaf (and its centre, the
  // anchor untangling moves them toward) follows from the position and this size.
  const std::vector<float>& cell_sizes() const { return *cell_size_; }
  // Room for n more vertices in this context's mesh and cell sizes.
  void reserve_vertices(size_t n);

 private:
  // `movable` and `anchor` are implied by cell_size (see cell_sizes) and not stored.
  LeafKind kind_from_boundary(const Leaf& l) const;
  uint32_t add_vertex(Vec3 p, bool movable, Vec3 anchor, double cell_size, uint64_t identity);
  uint32_t new_sample(size_t index, size_t slot);
  uint32_t new_cell_minimizer(size_t index, size_t slot);
  uint32_t make_cell_minimizer(size_t index);
  Leaf voxel_leaf(size_t cell_index) const;
  void commit_slab_global(SlabVertices& cur);
  uint32_t sample_vertex_slow(size_t index);
  uint32_t split_lattice_vertex(const LPoint& p);  // a lattice point off the samples
  uint32_t cell_minimizer_slow(size_t index);
  void set_range(int64_t k0, int64_t k1);
  void mark_beside_coarse();
  void copy_edge_layers(std::vector<uint64_t>& out, int64_t sample_layer, int64_t cell_layer) const;

 public:
  uint32_t solve_minimizer(const Leaf& l, const LeafBoundary* generic);

 private:
  const LeafSet& L_;
  Mesh* mesh_;
  const bool whole_;
  // With coarse leaves (which reach past the adjacent slab) slabs are merged by vertex identity
  // through global_map_ (identity → global id) instead of the shared dense layers.
  bool global_ids_ = false;
  HashMap64 global_map_;
  SlabVertices* slab_ = nullptr;
  const CellMinimizers* pre_ = nullptr;
  const LevelMinimizers* coarse_ = nullptr;
  HashMap64 lattice_ids_, leaf_ids_, five_tet_memo_;
  mutable HashMap64 kind_memo_;
  std::vector<float> own_cell_size_;
  std::vector<float>* cell_size_;
  int64_t nc_[3], ns_[3];
  size_t nc01_, ns01_;
  std::vector<uint8_t> own_mask_;
  std::vector<uint64_t> own_irregular_;  // bit per cell: a split cell within one cell (or no plain cells)
  const uint8_t* mask_;
  const uint64_t* irregular_;
  std::vector<uint64_t> own_beside_coarse_;  // bit per cell: a coarse leaf among its 26 neighbours
  const uint64_t* beside_coarse_ = nullptr;
  // Dense id tables over sample layers sk0_ .. sk0_ + s_layers_ − 1 and cell layers ck0_ .. .
  int64_t sk0_ = 0, ck0_ = 0, slab_k0_ = 0, slab_k1_ = 0;
  size_t s_layers_ = 0, c_layers_ = 0;
  std::vector<uint32_t> sample_ids_, cell_ids_;
  std::vector<uint32_t> touched_samples_, touched_cells_;  // slots to reset after a slab
};

// The cube of the tet's Joe-Liu quality, signed like its volume: monotone in Joe-Liu with no cube
// root, for diagonal choices and untangling in hot loops (quality/metrics.hpp has the full metrics).
inline double joe_liu_cubed(Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  const double v6 = orient6(a, b, c, d);
  const double l2 = norm2(b - a) + norm2(c - a) + norm2(d - a) + norm2(c - b) + norm2(d - b) + norm2(d - c);
  // (12 (3V)^{2/3} / Σl²)³ = 1728 · (v6/2)² / (Σl²)³, signed like V.
  const double q = 432.0 * v6 * v6 / (l2 * l2 * l2);
  return v6 > 0 ? q : -q;
}

}  // namespace ivmesh
