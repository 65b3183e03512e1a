#include "extract/labels/label_pipeline.hpp"

#include <chrono>

#include "core/error.hpp"
#include "extract/labels/label_mesher.hpp"
#include "quality/improve.hpp"
#include "quality/summary.hpp"
#include "core/stopwatch.hpp"

namespace ivmesh {

namespace {

// The interface triangles alone, with only the vertices they use.
void keep_interfaces(Mesh& m) {
  std::vector<uint32_t> map(m.num_vertices(), ~0u);
  Mesh s;
  for (uint32_t& v : m.tris) {
    if (map[v] == ~0u) map[v] = s.add_vertex(m.x[v], m.y[v], m.z[v]);
    v = map[v];
  }
  s.tris = std::move(m.tris);
  s.tri_tag = std::move(m.tri_tag);
  s.tri_labels = std::move(m.tri_labels);
  m = std::move(s);
}

nlohmann::json label_summary(const LabelVolume& lv) {
  nlohmann::json j;
  j["meshed"] = nlohmann::json::array();
  for (uint16_t l : lv.present()) {
    j["meshed"].push_back(l);
    j["voxels"][std::to_string(l)] = lv.voxels[l];
  }
  j["dropped"] = lv.dropped;
  if (lv.smoothed.empty()) j["components"] = lv.components, j["biased_components"] = lv.biased_components;
  return j;
}

}  // namespace

MeshResult mesh_label_volume(const Volume& volume, const MeshParams& params, const ProgressFn& progress) {
  MeshResult r;
  Progress pr(&progress);
  pr.begin("labels");
  auto t0 = std::chrono::steady_clock::now();
  const LabelVolume lv = make_label_volume(volume, params.labels);
  r.timings_ms["labels"] = ms_since(t0);
  pr.end(r.timings_ms["labels"], {{"regions", double(lv.present().size())}});
  pr.begin("extract");  // the label octree and the tets (reported apart in timings_ms)
  LabelMeshStats st;
  r.mesh = mesh_labels(lv, &st, &params.selection);
  r.timings_ms["octree"] = st.octree_ms;
  r.timings_ms["extract"] = st.extract_ms;
  r.counters = st.counters;
  pr.end(st.octree_ms + st.extract_ms, {{"tets", double(r.mesh.num_tets())}, {"triangles", double(r.mesh.num_tris())}});
  r.labels = label_summary(lv);
  if (params.element == ElementType::tri) {
    keep_interfaces(r.mesh);
    return r;
  }
  auto stage = [&](const char* name, auto run) {
    pr.begin(name);
    t0 = std::chrono::steady_clock::now();
    run();
    r.timings_ms[name] = ms_since(t0);
    pr.end(r.timings_ms[name]);
  };
  stage("quality_before", [&] { r.quality_before = quality_summary(r.mesh, volume); });
  if (params.improve)
    stage("improve", [&] {
      ImproveOptions o;  // roles from the label pairs (quality/label_roles.hpp)
      o.effort = params.improve_effort;
      o.curved_interfaces = params.labels.smooth > 0;
      o.progress = pr.updater();
      improve_counters(r, improve_tets(r.mesh, volume, o));
    });
  stage("quality_after", [&] { r.quality_after = quality_summary(r.mesh, volume); });
  return r;
}

}  // namespace ivmesh
