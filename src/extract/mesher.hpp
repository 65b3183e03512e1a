// The meshing pipeline (DESIGN §1 data flow): region → field sampler → leaf set (topology and
// two-surface subdivision, balance) → extraction (tets, hexes or surface) → untangle → improve
// (tets). The mesh comes back in voxel index space; apply_physical_transform maps it when writing.
#pragma once
#include <array>
#include <map>
#include <memory>
#include <vector>
#include <nlohmann/json.hpp>
#include <string>

#include "core/mesh.hpp"
#include "core/progress.hpp"
#include "core/volume.hpp"
#include "core/region.hpp"
#include "extract/labels/label_volume.hpp"
#include "quality/improve.hpp"
#include "device/backend.hpp"
#include "octree/leaf_selection.hpp"

namespace ivmesh {

enum class ElementType { tet, hex, tri, quad };

struct MeshParams {
  RegionSpec region;
  ElementType element = ElementType::tet;
  bool topology_subdivision = true;  // paper §5 (and the two-surface rule of §4.1)
  size_t max_splits = 0;             // split-cell budget (0: LeafSet's default)
  // Adaptive leaf selection (paper §6; octree/leaf_selection.hpp): tolerance in voxels and size
  // limits. Tets and surfaces are adaptive by default; tol 0 and no size limit give the uniform
  // mesh. Hexes stay uniform: an explicit tol or size limit with them is a usage Error. Labels
  // mode uses tol only when explicit (its two-label cells, label_octree.hpp), else 0.
  SelectionParams selection = default_selection();
  bool tol_explicit = false;  // --tol was given
  // --refine boxes in physical coordinates (x0 y0 z0 x1 y1 z1, largest edge in voxels) and the
  // --size-field volume; mesh_volume maps them into `selection`.
  struct PhysicalBox {
    std::array<double, 3> lo, hi;
    double size = 1;
  };
  std::vector<PhysicalBox> refine;
  std::shared_ptr<const Volume> size_field;
  static SelectionParams default_selection() {
    SelectionParams s;
    s.tol = kDefaultTol;
    return s;
  }
  static constexpr double kDefaultTol = 0.25;
  // Where the voxel cells' QEF minimisers are computed (regular_minimizers.hpp); the mesh is the
  // same on every backend.
  Backend backend = Backend::cpu;
  int device = -1;  // explicit Vulkan device index; −1: IVMESH_DEVICE, else by type
  bool improve = true;  // the quality stage after untangle (quality/improve.hpp, quality/hex_improve.hpp)
  bool pillow = true;   // hexes with improve: a pillow layer first (quality/pillow.hpp)
  ImproveEffort improve_effort = ImproveEffort::normal;
  LabelOptions labels;  // --mode labels: --labels, --min-voxels
};

struct MeshResult {
  Mesh mesh;  // index space
  std::map<std::string, double> timings_ms;
  std::map<std::string, double> cpu_ms;  // process CPU time per stage (all threads together)
  std::map<std::string, double> counters;  // split cells, case-table counts, untangle figures
  std::string backend = "cpu", device = "cpu", backend_note;  // used, its device, auto's fallback reason
  std::map<std::string, double> device_ms;                    // device time per kernel (Vulkan)
  bool adaptive = false;
  // quality/summary.hpp, physical space: the mesh before improvement (after untangle) and as
  // returned; null for surface meshes.
  nlohmann::json quality_before, quality_after;
  nlohmann::json labels;  // labels mode: {meshed: [label...], dropped: [label...], voxels: {label: n}}
};

// The improvement's figures as counters improve_NAME (every tet mode's, labels mode's too).
void improve_counters(MeshResult& r, const ImproveStats& stats);

// Throws usage Error for an impossible parameter combination.
void validate_params(const MeshParams& params);
// `progress` (core/progress.hpp) hears each stage begin and end, named as in timings_ms, with the
// improvement's passes as updates in between.
MeshResult mesh_volume(const Volume& volume, MeshParams params, const ProgressFn& progress = {});
// One mesh per tolerance (params.selection.tol is replaced by each in turn) from one octree build,
// the paper's interactive re-extraction: after the first, each mesh costs only its leaf
// selection, subdivision, extraction and repair. The first result's timings hold the classify and
// octree stages.
std::vector<MeshResult> mesh_volume_tolerances(const Volume& volume, MeshParams params, const std::vector<double>& tols,
                                               const ProgressFn& progress = {});

std::string to_string(ElementType e);

}  // namespace ivmesh
