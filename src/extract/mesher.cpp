#include "extract/mesher.hpp"

#include <chrono>
#include <cmath>
#include <optional>

#include "core/error.hpp"
#include "core/stopwatch.hpp"
#include "extract/dual_context.hpp"
#include "extract/hex_untangle.hpp"
#include "extract/hexahedralize.hpp"
#include "extract/labels/label_pipeline.hpp"
#include "extract/regular_minimizers.hpp"
#include "extract/tetrahedralize.hpp"
#include "extract/untangle.hpp"
#include "extract/well_composed.hpp"
#include "octree/leaf_set.hpp"
#include "octree/sampler.hpp"
#include "quality/hex_improve.hpp"
#include "quality/improve.hpp"
#include "quality/summary.hpp"

namespace ivmesh {

std::string to_string(ElementType e) {
  switch (e) {
    case ElementType::tet: return "tet";
    case ElementType::hex: return "hex";
    case ElementType::tri: return "tri";
    case ElementType::quad: return "quad";
  }
  return "?";
}

// Whether a size option is set (before mesh_volume maps --refine and --size-field into the selection).
static bool has_size_option(const MeshParams& p) { return p.selection.sized() || !p.refine.empty() || p.size_field; }

void validate_params(const MeshParams& p) {
  const bool surface_elem = p.element == ElementType::tri || p.element == ElementType::quad;
  if (p.region.mode == MeshMode::surface && !surface_elem)
    throw usage_error("--mode surface makes surface elements: use --element tri or quad, not " + to_string(p.element));
  const SelectionParams& s = p.selection;
  if (!(s.tol >= 0) || !std::isfinite(s.tol)) throw usage_error("--tol must be a finite number >= 0 (voxels)");
  if (p.element == ElementType::hex && ((p.tol_explicit && s.tol > 0) || has_size_option(p)))
    throw usage_error("adaptive hexahedral meshes are not supported yet: --element hex takes no --tol or size option");
  if (s.max_size > 0 && s.min_size > s.max_size) throw usage_error("--min-size must not exceed --max-size");
  if (p.region.mode == MeshMode::labels) {
    if (p.element != ElementType::tet && p.element != ElementType::tri)
      throw usage_error("--mode labels makes tets (--element tet) or the interfaces alone (--element tri)");
  }
}

// Whether the mesh is adaptive (leaf selection runs): tets and surfaces with a tolerance or a size
// limit.
static bool is_adaptive(const MeshParams& p) {
  return p.element != ElementType::hex &&
         (p.selection.tol > 0 || has_size_option(p));
}

// A physical box as the index-space box that bounds its 8 corners.
static RefineBox to_index_box(const MeshParams::PhysicalBox& b, const Volume& v) {
  RefineBox r;
  r.size = b.size;
  r.lo = Vec3(1e300, 1e300, 1e300), r.hi = Vec3(-1e300, -1e300, -1e300);
  const Mat3 inv = v.index_matrix();
  for (int c = 0; c < 8; ++c) {
    const auto t = v.to_index(inv, (c & 1) ? b.hi[0] : b.lo[0], (c & 2) ? b.hi[1] : b.lo[1], (c & 4) ? b.hi[2] : b.lo[2]);
    for (int a = 0; a < 3; ++a) r.lo[a] = std::min(r.lo[a], t[size_t(a)]), r.hi[a] = std::max(r.hi[a], t[size_t(a)]);
  }
  return r;
}

namespace {

void improve_stage(MeshResult& r, const Volume& volume, const RegionSpec& region, ImproveEffort effort,
                   Progress& progress) {
  ImproveOptions o;
  o.effort = effort;
  o.progress = progress.updater();
  o.iso1 = region.iso1;
  o.iso2 = region.mode == MeshMode::interval ? region.iso2 : region.iso1;
  improve_counters(r, improve_tets(r.mesh, volume, o));
}

}  // namespace

void improve_counters(MeshResult& r, const ImproveStats& is) {
  const std::pair<const char*, double> counters[] = {
      {"projected", double(is.projected)},         {"smoothed", double(is.smoothed)},
      {"passes", double(is.passes)},               {"flips23", double(is.flips23)},
      {"edge_removals", double(is.edge_removals)}, {"boundary_flips", double(is.boundary_flips)}, {"contracted", double(is.contracted)},
      {"topo_evaluations", double(is.topo_evaluations)},               {"budget_spent", double(is.budget_spent)},
      {"evaluations", double(is.evaluations)},     {"fixed_features", double(is.fixed_features)},
      {"bad_before", double(is.bad_before)},       {"bad_after", double(is.bad_after)},
      {"worst_before", is.worst_before},           {"worst_after", is.worst_after}};
  for (const auto& [name, value] : counters) r.counters[std::string("improve_") + name] = value;
}

namespace {

// Wall and process CPU time per stage, into a MeshResult, and the stage's progress events: begin
// names the stage that the next lap ends (its time runs from the last lap).
class StageClock {
 public:
  StageClock(MeshResult& r, const ProgressFn& progress) : r_(&r), t0_(clock::now()), c0_(process_cpu_ms()), progress_(&progress) {}
  void retarget(MeshResult& r) { r_ = &r; }
  void begin(const char* name) {
    if (progress_.active()) before_ = r_->counters, before_mesh_ = mesh_counts();
    progress_.begin(name);
  }
  Progress& progress() { return progress_; }
  void lap(const char* name) {
    const auto t1 = clock::now();
    const double c1 = process_cpu_ms();
    const double ms = std::chrono::duration<double, std::milli>(t1 - t0_).count();
    r_->timings_ms[name] = ms;
    r_->cpu_ms[name] = c1 - c0_;
    t0_ = t1;
    c0_ = c1;
    if (progress_.active()) progress_.end(ms, stage_counts());
  }

 private:
  using clock = std::chrono::steady_clock;
  std::array<size_t, 5> mesh_counts() const {
    const Mesh& m = r_->mesh;
    return {m.num_vertices(), m.num_tets(), m.num_hexes(), m.num_tris(), m.num_quads()};
  }
  // The counters the stage set or changed, then the mesh's element counts when the stage changed them.
  std::vector<std::pair<std::string, double>> stage_counts() const {
    std::vector<std::pair<std::string, double>> c;
    for (const auto& [k, v] : r_->counters) {
      const auto it = before_.find(k);
      if (it == before_.end() || it->second != v) c.push_back({k, v});
    }
    const std::array<size_t, 5> n = mesh_counts();
    if (n != before_mesh_) {
      const char* names[] = {"vertices", "tets", "hexes", "triangles", "quads"};
      for (size_t i = 0; i < n.size(); ++i)
        if (n[i] > 0) c.push_back({names[i], double(n[i])});
    }
    return c;
  }
  MeshResult* r_;
  clock::time_point t0_;
  double c0_;
  Progress progress_;
  std::map<std::string, double> before_;
  std::array<size_t, 5> before_mesh_{};
};

// What every tolerance shares: the field's point states (later decisions are each mesh's own
// PointStates), the octree (all levels when any mesh is adaptive) and level 0's minimisers, with
// the backend that computed them.
struct OctreeStage {
  const FieldSampler& sampler;
  RegionOctree octree;
  CellMinimizers minimizers;
  BackendChoice backend;
};

void hex_stage(MeshResult& r, DualContext& ctx, const Volume& volume, const RegionSpec& region, StageClock& clk) {
  clk.begin("extract");
  const HexStats hs = hexahedralize(ctx);
  r.counters["hexes"] = double(hs.hexes);
  clk.lap("extract");
  clk.begin("untangle");
  const HexSurface surf = hex_vertex_surfaces(r.mesh, volume, region.iso1, region.iso2);
  const std::vector<double> sizes(ctx.cell_sizes().begin(), ctx.cell_sizes().end());
  const HexUntangleStats us = untangle_hexes(r.mesh, cell_anchors(r.mesh, ctx.cell_sizes()), sizes, &surf);
  r.counters["inverted_raw"] = double(us.inverted_before);
  r.counters["inverted_after_untangle"] = double(us.inverted_after);
  r.counters["hex_bad_raw"] = double(us.bad_before);
  r.counters["hex_bad_after_untangle"] = double(us.bad_after);
  r.counters["hex_min_scaled_jacobian_raw"] = us.min_quality_before;
  r.counters["hex_min_scaled_jacobian"] = us.min_quality_after;
  r.counters["untangled_vertices"] = double(us.vertices_moved);
  r.counters["hex_group_pulls"] = double(us.group_pulls);
  clk.lap("untangle");
}

// Hexes: the pillow layer (unless turned off), then smoothing for the scaled Jacobian.
void hex_improve_stage(MeshResult& r, const Volume& volume, const MeshParams& params, StageClock& clk) {
  ImproveOptions o;
  o.effort = params.improve_effort;
  o.iso1 = params.region.iso1;
  o.iso2 = params.region.mode == MeshMode::interval ? params.region.iso2 : params.region.iso1;
  const HexQualityStats st = pillow_and_improve_hexes(r.mesh, volume, o, params.pillow);
  const HexImproveStats& hs = st.improve;
  const std::pair<const char*, double> counters[] = {
      {"pillow_done", double(st.pillow.done && !st.pillow_undone)},
      {"pillow_undone", double(st.pillow_undone)},
      {"pillow_undone_inverted", double(st.undone_inverted)},
      {"pillow_undone_worst", st.undone_worst},
      {"pillow_quads_smoothed", double(st.quads_smoothed)},
      {"pillow_hexes", double(st.pillow.layer_hexes)},
      {"pillow_shallower", double(st.pillow.shallower)},
      {"improve_projected", double(hs.projected)},
      {"improve_smoothed", double(hs.smoothed)},
      {"improve_passes", double(hs.passes)},
      {"improve_fixed_features", double(hs.fixed_features)},
      {"improve_bad_before", double(hs.bad_before)},
      {"improve_bad_after", double(hs.bad_after)},
      {"improve_worst_before", hs.worst_before},
      {"improve_worst_after", hs.worst_after}};
  for (const auto& [name, value] : counters) r.counters[name] = value;
  clk.lap("improve");
  // The stage's two parts, as timed inside (the clock saw them as one).
  if (params.pillow) r.timings_ms["pillow"] = st.pillow_ms;
  r.timings_ms["improve"] = st.improve_ms;
}

void tet_stage(MeshResult& r, DualContext& ctx, StageClock& clk) {
  clk.begin("extract");
  const TetStats ts = tetrahedralize(ctx);
  r.counters["sign_change_edges"] = double(ts.sign_change_edges);
  r.counters["interior_edge_tets"] = double(ts.interior_edges);
  r.counters["interior_faces"] = double(ts.interior_faces);
  r.counters["five_tet_cells"] = double(ts.five_tet_leaves);
  r.counters["steiner_cells"] = double(ts.steiner_leaves);
  clk.lap("extract");
  clk.begin("untangle");
  const UntangleStats us = untangle(r.mesh, ctx.cell_sizes());
  r.counters["inverted_raw"] = double(us.inverted_before);
  r.counters["inverted_after_untangle"] = double(us.inverted_after);
  r.counters["untangled_vertices"] = double(us.vertices_moved);
  r.counters["folds_raw"] = double(us.folds_before);
  r.counters["folds_after_untangle"] = double(us.folds_after);
  clk.lap("untangle");
}

// One raw mesh from the shared states and octree: leaf selection at `tol`, subdivision,
// extraction and untangling. The selection, leaf set and dual context end with it, before the
// quality stage (they stayed resident through the improvement, beside its own arrays).
// `last`: no later tolerance reads the octree, so its levels go once the selection has read them.
void extract_one(MeshResult& r, const Volume& volume, const MeshParams& params, OctreeStage& o, bool last,
                 StageClock& clk) {
  const FieldSampler& sampler = o.sampler;
  r.adaptive = is_adaptive(params) && o.octree.ran;
  LeafSelection selection;
  if (r.adaptive) {
    // The backend the octree used (so --backend vulkan merges on the device); a fallback there
    // means the CPU here too. A copy: each stage's run resets its choice's timings and note.
    clk.begin("select");
    BackendChoice backend = o.backend;
    if (o.backend.used == Backend::cpu) backend.requested = Backend::cpu;
    selection = select_leaves(sampler, o.octree.octree, params.selection, o.octree.out1_surface, backend);
    for (const auto& [k, v] : backend.device_ms) r.device_ms[k] += v;
    if (!backend.note.empty()) r.backend_note += (r.backend_note.empty() ? "" : "; ") + backend.note;
    for (size_t m = 1; m < selection.chosen.size(); ++m)
      if (selection.chosen[m]) r.counters["selected_level" + std::to_string(m)] = double(selection.chosen[m]);
    clk.lap("select");
  }
  if (last) o.octree = RegionOctree{};
  const bool hex = params.element == ElementType::hex;
  std::optional<PointStates> repaired;
  if (hex && params.topology_subdivision) {
    // Hexes skip the topology subdivision; their boundary is manifold when the in-set is
    // well-composed, so the in-set is repaired instead (extract/well_composed.hpp).
    clk.begin("well_composed");
    WellComposedStats wc;
    repaired = make_well_composed(sampler, &wc);
    r.counters["well_composed_flips"] = double(wc.flipped);
    r.counters["well_composed_rounds"] = double(wc.rounds);
    clk.lap("well_composed");
  }
  clk.begin("subdivide");
  const LeafSet leaves(sampler, params.topology_subdivision && !hex, params.max_splits,
                       r.adaptive ? &selection.levels : nullptr, repaired ? &*repaired : nullptr);
  r.counters["split_cells"] = double(leaves.split_count());
  r.counters["tie_breaks"] = double(leaves.tie_breaks());
  r.counters["coarse_leaves"] = double(leaves.coarse_leaves());
  clk.lap("subdivide");
  DualContext ctx(leaves, r.mesh, &o.minimizers, r.adaptive ? &selection.minimizers : nullptr);
  if (hex) {
    hex_stage(r, ctx, volume, params.region, clk);
  } else if (params.element == ElementType::tet) {
    tet_stage(r, ctx, clk);
  } else {
    clk.begin("extract");
    SurfaceRequest req;
    req.quads = params.element == ElementType::quad;
    if (params.region.mode == MeshMode::surface) req.keep_tag[3] = req.keep_tag[4] = false;
    extract_surface(ctx, req);
    clk.lap("extract");
  }
}

// The quality stage of a raw mesh: measured, improved (tets, hexes), measured again.
void improve_one(MeshResult& r, const Volume& volume, const MeshParams& params, StageClock& clk) {
  const bool hex = params.element == ElementType::hex;
  if (r.mesh.has_volume_elements()) {
    clk.begin("quality_before");
    r.quality_before = quality_summary(r.mesh, volume);
    clk.lap("quality_before");
    if (params.improve && params.element == ElementType::tet) {
      clk.begin("improve");
      improve_stage(r, volume, params.region, params.improve_effort, clk.progress());
      clk.lap("improve");
    }
    if (params.improve && hex) {
      clk.begin("improve");
      hex_improve_stage(r, volume, params, clk);
    }
    clk.begin("quality_after");
    r.quality_after = quality_summary(r.mesh, volume);
    clk.lap("quality_after");
  }
  if (r.mesh.num_tets() + r.mesh.num_hexes() + r.mesh.num_tris() + r.mesh.num_quads() == 0)
    throw usage_error("nothing to mesh: no cell of the volume lies in the " + to_string(params.region.mode) +
                      " region for these isovalues");
}

}  // namespace

std::vector<MeshResult> mesh_volume_tolerances(const Volume& volume, MeshParams params, const std::vector<double>& tols,
                                               const ProgressFn& progress) {
  if (tols.empty()) throw usage_error("--tol: no tolerance given");
  if (params.region.mode == MeshMode::labels) {
    if (tols.size() > 1) throw usage_error("--mode labels takes no --tol list");
    // Without --tol the interfaces stay at voxel cells (the other modes' default tolerance is theirs).
    params.selection.tol = params.tol_explicit ? tols[0] : 0;
    validate_params(params);
    for (const auto& b : params.refine) params.selection.refine.push_back(to_index_box(b, volume));
    params.selection.size_field = params.size_field.get();
    std::vector<MeshResult> out;
    out.push_back(mesh_label_volume(volume, params, progress));
    return out;
  }
  bool adaptive = false;
  for (double t : tols) {
    params.selection.tol = t;
    validate_params(params);
    adaptive = adaptive || is_adaptive(params);
  }
  for (const auto& b : params.refine) params.selection.refine.push_back(to_index_box(b, volume));
  params.selection.size_field = params.size_field.get();
  params.region = validate_region(params.region, volume);
  std::vector<MeshResult> out(tols.size());
  StageClock clk(out[0], progress);
  clk.begin("classify");
  const FieldSampler sampler(volume, params.region);
  clk.lap("classify");
  clk.begin("octree");
  OctreeStage o{sampler, {}, {}, {}};
  o.backend.requested = params.backend;
  o.backend.device = params.device;
  o.octree = region_octree(volume, params.region, adaptive, o.backend);
  o.minimizers = level0_minimizers(volume, o.octree);
  // Leaf selection reads the levels above the voxel and level 0's minimisers only: the Hermite
  // slots, the dense classify arrays and the rest of level 0 go now (a third of the peak memory on
  // the 257³ phantom).
  o.octree.octree.hermite = OctreeHermite{};
  o.octree.octree.classify = ClassifyResult{};
  if (!o.octree.octree.levels.empty()) {
    OctreeLevel& l0 = o.octree.octree.levels[0];
    OctreeLevel kept;
    if (adaptive) kept.key = std::move(l0.key), kept.x = std::move(l0.x), kept.y = std::move(l0.y), kept.z = std::move(l0.z);
    l0 = std::move(kept);
  }
  clk.lap("octree");
  for (size_t i = 0; i < tols.size(); ++i) {
    MeshResult& r = out[i];
    r.backend = backend_name(o.backend.used);
    r.device = o.backend.device_name;
    r.backend_note = o.backend.note;
    r.device_ms = o.backend.device_ms;
    clk.retarget(r);
    params.selection.tol = tols[i];
    const bool last = i + 1 == tols.size();
    extract_one(r, volume, params, o, last, clk);
    if (last) o.minimizers = CellMinimizers{};
    improve_one(r, volume, params, clk);
  }
  return out;
}

MeshResult mesh_volume(const Volume& volume, MeshParams params, const ProgressFn& progress) {
  const double tol = params.selection.tol;
  return std::move(mesh_volume_tolerances(volume, std::move(params), {tol}, progress)[0]);
}

}  // namespace ivmesh
