// The labels mesher (issue 19, DESIGN §4 "Labels"): one conforming tet mesh of every nonzero label
// of a labelled image. Uniform cells of the label octree (label_octree.hpp) are leaves of any size,
// coned to their centre from faces triangulated by a pure function of each face and the points on
// its boundary (coarse_cell.hpp); voxel cells with several labels are cut on their Kuhn tets
// (kuhn_split.hpp), and with a tolerance, two-label cells that stay coarse cut those coned tets
// by the same rule. Every
// tet's region is its label; every interface triangle carries its label pair (0: outside, also
// where a region meets the edge of the volume). The mesh is in voxel index space.
#pragma once
#include <cstdint>
#include <map>
#include <string>

#include "core/mesh.hpp"
#include "extract/labels/label_volume.hpp"
#include "octree/leaf_selection.hpp"

namespace ivmesh {

struct LabelMeshStats {
  std::map<std::string, double> counters;  // leaves, mixed voxel cells, split tets, interfaces
  double octree_ms = 0, extract_ms = 0;
};

// limits: the size options in index space (SelectionParams' max_size, refine, size_field) and the
// two-label cells' tolerance (tol, voxels; 0: interfaces at voxel cells), or none.
Mesh mesh_labels(const LabelVolume& labels, LabelMeshStats* stats = nullptr, const SelectionParams* limits = nullptr);

}  // namespace ivmesh
