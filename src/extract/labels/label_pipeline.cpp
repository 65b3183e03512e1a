#include "extract/labels/label_pipeline.hpp"

#include <chrono>

#include "core/error.hpp"
#include "extract/labels/label_mesher.hpp"
#include "quality/summary.hpp"

namespace ivmesh {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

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
  pr.begin("quality");
  t0 = std::chrono::steady_clock::now();
  r.quality_after = quality_summary(r.mesh, volume);  // no improvement stage in labels mode yet
  r.timings_ms["quality"] = ms_since(t0);
  pr.end(r.timings_ms["quality"]);
  return r;
}

}  // namespace ivmesh
