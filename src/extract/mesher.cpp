#include "extract/mesher.hpp"

#include <chrono>
#include <ctime>

#include "core/error.hpp"
#include "extract/dual_context.hpp"
#include "extract/hex_untangle.hpp"
#include "extract/hexahedralize.hpp"
#include "extract/regular_minimizers.hpp"
#include "extract/tetrahedralize.hpp"
#include "extract/untangle.hpp"
#include "extract/well_composed.hpp"
#include "octree/leaf_set.hpp"
#include "octree/sampler.hpp"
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

void validate_params(const MeshParams& p) {
  const bool surface_elem = p.element == ElementType::tri || p.element == ElementType::quad;
  if (p.region.mode == MeshMode::surface && !surface_elem)
    throw usage_error("--mode surface makes surface elements: use --element tri or quad, not " + to_string(p.element));
}

namespace {

void improve_stage(MeshResult& r, const Volume& volume, const RegionSpec& region) {
  ImproveOptions o;
  o.iso1 = region.iso1;
  o.iso2 = region.mode == MeshMode::interval ? region.iso2 : region.iso1;
  const ImproveStats is = improve_tets(r.mesh, volume, o);
  const std::pair<const char*, double> counters[] = {
      {"projected", double(is.projected)},         {"smoothed", double(is.smoothed)},
      {"passes", double(is.passes)},               {"budget_spent", double(is.budget_spent)},
      {"evaluations", double(is.evaluations)},     {"fixed_features", double(is.fixed_features)},
      {"bad_before", double(is.bad_before)},       {"bad_after", double(is.bad_after)},
      {"worst_before", is.worst_before},           {"worst_after", is.worst_after}};
  for (const auto& [name, value] : counters) r.counters[std::string("improve_") + name] = value;
}

}  // namespace

MeshResult mesh_volume(const Volume& volume, MeshParams params) {
  validate_params(params);
  params.region = validate_region(params.region, volume);
  MeshResult r;
  using clock = std::chrono::steady_clock;
  auto cpu_now = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
  };
  auto t0 = clock::now();
  double c0 = cpu_now();
  auto lap = [&](const char* name) {
    const auto t1 = clock::now();
    const double c1 = cpu_now();
    r.timings_ms[name] = std::chrono::duration<double, std::milli>(t1 - t0).count();
    r.cpu_ms[name] = c1 - c0;
    t0 = t1;
    c0 = c1;
  };
  const FieldSampler sampler(volume, params.region);
  lap("classify");
  BackendChoice backend;
  backend.requested = params.backend;
  backend.device = params.device;
  const CellMinimizers minimizers = regular_minimizers(volume, params.region, backend);
  r.backend = backend_name(backend.used);
  r.device = backend.device_name;
  r.backend_note = backend.note;
  r.device_ms = backend.device_ms;
  lap("octree");
  const bool hex = params.element == ElementType::hex;
  if (hex && params.topology_subdivision) {
    // Hexes skip the topology subdivision; their boundary is manifold when the in-set is
    // well-composed, so the in-set is repaired instead (extract/well_composed.hpp).
    const WellComposedStats wc = make_well_composed(sampler);
    r.counters["well_composed_flips"] = double(wc.flipped);
    r.counters["well_composed_rounds"] = double(wc.rounds);
    lap("well_composed");
  }
  const LeafSet leaves(sampler, params.topology_subdivision && !hex, params.max_splits);
  r.counters["split_cells"] = double(leaves.split_count());
  r.counters["tie_breaks"] = double(leaves.tie_breaks());
  lap("subdivide");
  DualContext ctx(leaves, r.mesh, &minimizers);
  if (hex) {
    const HexStats hs = hexahedralize(ctx);
    r.counters["hexes"] = double(hs.hexes);
    lap("extract");
    const HexSurface surf = hex_vertex_surfaces(r.mesh, volume, params.region.iso1, params.region.iso2);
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
    lap("untangle");
  } else if (params.element == ElementType::tet) {
    const TetStats ts = tetrahedralize(ctx);
    r.counters["sign_change_edges"] = double(ts.sign_change_edges);
    r.counters["interior_edge_tets"] = double(ts.interior_edges);
    r.counters["interior_faces"] = double(ts.interior_faces);
    r.counters["five_tet_cells"] = double(ts.five_tet_leaves);
    r.counters["steiner_cells"] = double(ts.steiner_leaves);
    lap("extract");
    const UntangleStats us = untangle(r.mesh, ctx.cell_sizes());
    r.counters["inverted_raw"] = double(us.inverted_before);
    r.counters["inverted_after_untangle"] = double(us.inverted_after);
    r.counters["untangled_vertices"] = double(us.vertices_moved);
    r.counters["folds_raw"] = double(us.folds_before);
    r.counters["folds_after_untangle"] = double(us.folds_after);
    lap("untangle");
  } else {
    SurfaceRequest req;
    req.quads = params.element == ElementType::quad;
    if (params.region.mode == MeshMode::surface) req.keep_tag[3] = req.keep_tag[4] = false;
    extract_surface(ctx, req);
    lap("extract");
  }
  if (r.mesh.has_volume_elements()) {
    r.quality_before = quality_summary(r.mesh, volume);
    lap("quality_before");
    if (params.improve && params.element == ElementType::tet) {
      improve_stage(r, volume, params.region);
      lap("improve");
    }
    r.quality_after = quality_summary(r.mesh, volume);
    lap("quality_after");
  }
  if (r.mesh.num_tets() + r.mesh.num_hexes() + r.mesh.num_tris() + r.mesh.num_quads() == 0)
    throw usage_error("nothing to mesh: no cell of the volume lies in the " + to_string(params.region.mode) +
                      " region for these isovalues");
  return r;
}

}  // namespace ivmesh
