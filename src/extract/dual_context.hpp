// Shared state of the dual-contouring extractors: vertex numbering for lattice points and for
// per-leaf points (QEF minimisers, Steiner centres), the minimiser computation (DESIGN §4 QEF), and
// the face rule that makes the tetrahedralization conforming: the triangulation of every minimal
// face is a pure function of that face, so both leaves that share it produce the same triangles.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/hash_map.hpp"
#include "core/mesh.hpp"
#include "extract/regular_minimizers.hpp"
#include "octree/leaf_set.hpp"

namespace ivmesh {

enum class LeafKind : uint8_t { empty, boundary, interior };

struct Tri3 {
  LPoint p[3];
};

class DualContext {
 public:
  // `pre`: minimisers of regular voxel cells from the octree backend (regular_minimizers.hpp), used
  // where present so the mesh is the same on every backend; null: solve every cell here.
  DualContext(const LeafSet& leaves, Mesh& mesh, const CellMinimizers* pre = nullptr);

  const LeafSet& leaves() const { return L_; }
  const FieldSampler& sampler() const { return L_.sampler(); }
  Mesh& mesh() { return mesh_; }

  LeafKind kind(const Leaf& l) const;
  // Voxel cells of the extended grid: in-corner mask (bit c = corner dx | dy<<1 | dz<<2), and
  // whether no split cell lies in its 3×3×3 neighbourhood (then the uniform fast path applies).
  size_t cell_index(int64_t i, int64_t j, int64_t k) const { return size_t(i + nc_[0] * (j + nc_[1] * k)); }
  uint8_t mask(size_t cell) const { return mask_[cell]; }
  bool regular(size_t cell) const { return regular_[cell] != 0; }
  int64_t cells(int a) const { return nc_[a]; }
  // Vertex of the extended sample (i, j, k) (dense table).
  uint32_t sample_vertex(int64_t i, int64_t j, int64_t k);
  // Minimiser of an unsplit voxel cell (dense table).
  uint32_t cell_minimizer(int64_t i, int64_t j, int64_t k);
  // The vertex of a lattice point (created on first use).
  uint32_t lattice_vertex(const LPoint& p);
  // The QEF minimiser of a boundary leaf (created on first use).
  uint32_t minimizer(const Leaf& l);
  // Whether an interior leaf is split into 5 tets (no smaller leaf touches it) or coned to its centre.
  bool five_tet(const Leaf& l);
  // The apex a leaf cones its faces to: minimiser (boundary), centre (Steiner interior), or none.
  bool apex(const Leaf& l, uint32_t& vertex);
  Vec3 position(uint32_t v) const { return {mesh_.x[v], mesh_.y[v], mesh_.z[v]}; }

  // Triangles of the minimal face with normal axis n, lowest corner f0 and size s, oriented with
  // normal +n. The diagonal of an unsplit face follows the global parity when a 5-tet leaf touches
  // it and otherwise the better worst Joe-Liu of the cones on both sides; faces with midpoints on
  // their edges are fanned from the face centre.
  int face_triangles(int n, const LPoint& f0, int32_t s, Tri3 out[8]);

  // Vertices that may be moved toward their anchor (leaf centre) to untangle inverted elements.
  const std::vector<Vec3>& anchors() const { return anchor_; }
  const std::vector<uint8_t>& movable() const { return movable_; }
  const std::vector<double>& cell_sizes() const { return cell_size_; }  // index units; 0: fixed

 private:
  uint32_t add_vertex(Vec3 p, bool movable, Vec3 anchor, double cell_size = 0);
 public:
  uint32_t solve_minimizer(const Leaf& l, const LeafBoundary* generic);
 private:
  const LeafSet& L_;
  Mesh& mesh_;
  const CellMinimizers* pre_;
  HashMap64 lattice_ids_, leaf_ids_, five_tet_memo_;
  mutable HashMap64 kind_memo_;
  std::vector<Vec3> anchor_;
  std::vector<uint8_t> movable_;
  std::vector<double> cell_size_;
  int64_t nc_[3], ns_[3];
  std::vector<uint8_t> mask_, regular_;
  std::vector<uint32_t> sample_ids_, cell_ids_;
};

// The cube of the tet's Joe-Liu quality, signed like its volume: monotone in Joe-Liu with no cube
// root, for diagonal choices and untangling in hot loops (quality/metrics.hpp has the full metrics).
double joe_liu_cubed(Vec3 a, Vec3 b, Vec3 c, Vec3 d);

}  // namespace ivmesh
