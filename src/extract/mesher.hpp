// The meshing pipeline (DESIGN §1 data flow): region → field sampler → leaf set (topology and
// two-surface subdivision, balance) → extraction (tets, hexes or surface) → untangle → improve
// (tets). The mesh comes back in voxel index space; apply_physical_transform maps it when writing.
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "core/mesh.hpp"
#include "core/volume.hpp"
#include "extract/region.hpp"
#include "octree/backend.hpp"

namespace ivmesh {

enum class ElementType { tet, hex, tri, quad };

struct MeshParams {
  RegionSpec region;
  ElementType element = ElementType::tet;
  bool topology_subdivision = true;  // paper §5 (and the two-surface rule of §4.1)
  size_t max_splits = 0;             // split-cell budget (0: LeafSet's default)
  // Where the voxel cells' QEF minimisers are computed (regular_minimizers.hpp); the mesh is the
  // same on every backend.
  Backend backend = Backend::cpu;
  int device = -1;  // explicit Vulkan device index; −1: IVMESH_DEVICE, else by type
  bool improve = true;  // tets: the quality stage after untangle (quality/improve.hpp)
};

struct MeshResult {
  Mesh mesh;  // index space
  std::map<std::string, double> timings_ms;
  std::map<std::string, double> cpu_ms;  // process CPU time per stage (all threads together)
  std::map<std::string, double> counters;  // split cells, case-table counts, untangle figures
  std::string backend = "cpu", device = "cpu", backend_note;  // used, its device, auto's fallback reason
  std::map<std::string, double> device_ms;                    // device time per kernel (Vulkan)
  // quality/summary.hpp, physical space: the mesh before improvement (after untangle) and as
  // returned; null for surface meshes.
  nlohmann::json quality_before, quality_after;
};

// Throws usage Error for an impossible parameter combination.
void validate_params(const MeshParams& params);
MeshResult mesh_volume(const Volume& volume, MeshParams params);

std::string to_string(ElementType e);

}  // namespace ivmesh
