// Tetrahedralization of the in-region over the balanced leaf set by the paper's case table
// (§4.1.2, §4.2.2), on minimal edges and faces:
//   (a) sign-change edge: the polygon of the minimisers around it, coned to the edge's in end;
//   (b) interior edge: the edge with each pair of consecutive boundary leaves around it whose shared
//       face is not an interior face;
//   (c) interior face: its triangles coned to the minimiser of each boundary leaf beside it
//       (two such cones form the paper's diamond);
//   (d) interior leaf: 5 tets with alternating parity, or, when a smaller leaf touches it, its face
//       triangles coned to a Steiner point at its centre.
// Boundary triangles come out of (a) with the tag of the surface crossed, oriented outward.
#pragma once
#include "core/mesh.hpp"
#include "extract/dual_context.hpp"

namespace ivmesh {

struct TetStats {
  size_t sign_change_edges = 0, interior_edges = 0, interior_faces = 0, five_tet_leaves = 0, steiner_leaves = 0;
};

// Surface-only mode emits just the polygons of (a) (quads or triangles), skipping tags listed false.
struct SurfaceRequest {
  bool quads = false;
  bool keep_tag[5] = {false, true, true, true, true};
};

// Extraction runs over fixed z-slabs of cells, in parallel, and merges them in slab order: the
// output (vertex numbering, element order, diagonals) is byte-identical for every thread count
// and slab thickness, and equal to one sequential walk over all cells.
constexpr int kDefaultSlabLayers = 8;
struct ExtractOptions {
  int threads = 0;      // 0: thread_count() (IVMESH_THREADS)
  int slab_layers = 0;  // cell layers per slab, at least 3; 0: kDefaultSlabLayers
};

// `ctx` must be a fresh whole-grid context (no vertices yet).
TetStats tetrahedralize(DualContext& ctx, const ExtractOptions& options = {});
void extract_surface(DualContext& ctx, const SurfaceRequest& request, const ExtractOptions& options = {});

}  // namespace ivmesh
