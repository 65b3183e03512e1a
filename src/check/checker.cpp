// check_mesh: runs the topology, element, hanging-node and boundary checks (src/check/*.cpp) and
// assembles DESIGN §5's JSON (field list in checker.hpp).
#include "check/checker.hpp"

#include <cstdio>
#include <sstream>

#include "check/check_internal.hpp"

namespace ivmesh {

using namespace check_detail;
using nlohmann::json;

json check_mesh(const Mesh& mesh, const CheckOptions& options) {
  if (mesh.y.size() != mesh.x.size() || mesh.z.size() != mesh.x.size())
    throw input_error("mesh: coordinate arrays differ in length");
  const bool surface_only = !mesh.has_volume_elements();
  auto report = [&](double f) {
    if (options.progress) options.progress(f);
  };
  TopologyResult topo = analyze_topology(mesh);
  report(0.3);
  const ElementResult el = analyze_elements(mesh);
  report(0.5);
  const HangingResult hang = find_hanging_nodes(mesh, topo.boundary);
  report(0.6);
  const BoundaryResult bnd = analyze_boundary(mesh, topo.boundary, surface_only);
  report(0.75);
  const bool regions = has_regions(mesh);
  RegionsResult reg;
  if (regions) reg = analyze_regions(mesh, topo.boundary);

  json j;
  j["counts"] = {{"vertices", mesh.num_vertices()}, {"tets", mesh.num_tets()}, {"hexes", mesh.num_hexes()},
                 {"triangles", mesh.num_tris()},    {"quads", mesh.num_quads()}};
  j["inverted"] = el.inverted;
  j["zero_volume"] = el.zero_volume;
  j["nonconforming_faces"] = topo.nonconforming_faces;
  j["nonconforming_detail"] = {{"shared_3plus", topo.shared_3plus},
                               {"same_side", topo.same_side},
                               {"quad_vs_triangles", topo.quad_vs_tris}};
  j["duplicate_elements"] = topo.duplicate_elements;
  j["unused_vertices"] = topo.unused_vertices;
  j["nonfinite_vertices"] = el.nonfinite_vertices;
  j["hanging_nodes"] = hang.count;
  j["boundary"] = bnd.json;
  j["volume"] = surface_only ? bnd.enclosed_volume : el.volume;
  j["quality"] = el.quality;
  j["histograms"] = el.histograms;
  json ex = topo.examples;
  for (auto& [k, v] : el.examples.items()) ex[k] = v;
  add_examples(ex, "hanging_nodes", hang.examples);
  for (auto& [k, v] : reg.examples.items()) ex[k] = v;
  if (regions) {
    j["regions"] = reg.regions;
    j["interfaces"] = reg.interfaces;
    j["interface_check"] = reg.interface_check;
  }
  j["examples"] = ex;
  if (options.volume && options.iso1)
    j["iso_distance_vox"] =
        iso_distance(mesh, topo.boundary, bnd.face_tag, *options.volume, *options.iso1, options.iso2);

  json problems = json::array();
  auto need = [&](bool ok, const char* what) {
    if (!ok) problems.push_back(what);
  };
  need(mesh.num_tets() + mesh.num_hexes() + mesh.num_tris() + mesh.num_quads() > 0, "empty");
  need(el.nonfinite_vertices == 0, "nonfinite_vertices");
  need(el.inverted == 0, "inverted");
  need(el.zero_volume == 0, "zero_volume");
  need(topo.nonconforming_faces == 0, "nonconforming_faces");
  need(topo.duplicate_elements == 0, "duplicate_elements");
  need(topo.unused_vertices == 0, "unused_vertices");
  need(hang.count == 0, "hanging_nodes");
  if (surface_only && mesh.has_label_pairs()) {
    // Interfaces alone: the union is non-manifold where three labels meet, so each region's
    // surface must be closed, manifold and oriented instead.
    bool closed = true, manifold = true, oriented = true;
    for (const auto& r : reg.regions) {
      closed = closed && r["boundary"]["closed"].get<bool>();
      manifold = manifold && r["boundary"]["manifold"].get<bool>();
      oriented = oriented && r["boundary"]["oriented"].get<bool>();
    }
    need(closed, "region_boundary_open");
    need(manifold, "region_boundary_nonmanifold");
    need(oriented, "region_boundary_misoriented");
  } else {
    need(bnd.closed, "boundary_open");
    need(bnd.manifold, "boundary_nonmanifold");
    need(bnd.oriented, "boundary_misoriented");
  }
  need(bnd.folds == 0, "boundary_folds");
  need(!bnd.stored_present || bnd.stored_match, "stored_faces_mismatch");
  need(bnd.stored_flipped == 0, "stored_faces_flipped");
  need(reg.cracked_faces == 0, "interface_cracks");
  need(!reg.stored_present || reg.stored_match, "interface_faces_mismatch");
  need(reg.stored_flipped == 0, "interface_faces_flipped");
  j["valid"] = problems.empty();
  j["problems"] = problems;
  return j;
}

namespace {

// The regions and interfaces of a labels mesh, one line each (at most 12 of each).
template <class Num>
void format_regions(std::ostringstream& o, const json& r, Num num) {
  o << "  regions: " << r["regions"].size() << ", interfaces: " << r["interfaces"].size();
  const json& ic = r["interface_check"];
  if (ic["cracked_faces"].get<size_t>() > 0) o << ", " << ic["cracked_faces"] << " CRACKED faces";
  if (!ic["stored_faces_match"].is_null())
    o << ", stored interfaces " << (ic["stored_faces_match"].get<bool>() ? "match" : "do NOT match");
  o << "\n";
  size_t shown = 0;
  for (const auto& g : r["regions"]) {
    if (++shown > 12) {
      o << "    ...\n";
      break;
    }
    const json& b = g["boundary"];
    o << "    label " << g["label"] << ": " << g["tets"] << " tets, volume " << num(g["volume"]) << ", "
      << b["faces"] << " faces, " << (b["closed"].get<bool>() ? "closed" : "open")
      << (b["manifold"].get<bool>() ? "" : " non-manifold") << ", genus";
    for (const auto& c : b["components"]) o << " " << (c["genus"].is_null() ? "-" : c["genus"].dump());
    o << "\n";
  }
  shown = 0;
  for (const auto& f : r["interfaces"]) {
    if (++shown > 12) {
      o << "    ...\n";
      break;
    }
    o << "    interface " << f["labels"][0] << "|" << f["labels"][1] << ": " << f["faces"] << " faces, area "
      << num(f["area"]) << "\n";
  }
}

}  // namespace

std::string format_check_report(const json& r) {
  std::ostringstream o;
  auto num = [](const json& v) -> std::string {
    if (v.is_null()) return "-";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4g", v.get<double>());
    return buf;
  };
  const json& c = r["counts"];
  o << (r["valid"].get<bool>() ? "valid" : "INVALID") << " mesh: " << c["vertices"] << " vertices, "
    << c["tets"] << " tets, " << c["hexes"] << " hexes, " << c["triangles"] << " triangles, " << c["quads"]
    << " quads\n";
  if (!r["problems"].empty()) {
    o << "  problems:";
    for (const auto& p : r["problems"]) o << " " << p.get<std::string>();
    o << "\n";
  }
  o << "  inverted " << r["inverted"] << ", zero volume " << r["zero_volume"] << ", nonconforming faces "
    << r["nonconforming_faces"] << ", duplicates " << r["duplicate_elements"] << ", unused vertices "
    << r["unused_vertices"] << ", hanging nodes " << r["hanging_nodes"] << "\n";
  const json& b = r["boundary"];
  o << "  boundary: " << b["faces"] << " faces, " << (b["closed"].get<bool>() ? "closed" : "open") << ", "
    << (b["manifold"].get<bool>() ? "manifold" : "non-manifold") << ", " << b["components"].size()
    << " component(s)";
  if (b.contains("stored_faces_match") && !b["stored_faces_match"].is_null())
    o << ", stored faces " << (b["stored_faces_match"].get<bool>() ? "match" : "do NOT match");
  o << "\n";
  size_t shown = 0;
  for (const auto& comp : b["components"]) {
    if (++shown > 8) {
      o << "    ...\n";
      break;
    }
    o << "    tag " << (comp["tag"].is_null() ? std::string("-") : comp["tag"].dump()) << ": " << comp["faces"]
      << " faces, euler " << comp["euler"] << ", genus " << (comp["genus"].is_null() ? "-" : comp["genus"].dump())
      << "\n";
  }
  o << "  volume " << num(r["volume"]) << "\n";
  if (r.contains("regions")) format_regions(o, r, num);
  const json& q = r["quality"];
  for (const char* k : {"edge_ratio", "joe_liu", "dihedral_deg", "radius_ratio", "scaled_jacobian"}) {
    const json& s = q[k];
    if (s["count"].get<size_t>() == 0) continue;
    o << "  " << k << ": min " << num(s["min"]) << ", mean " << num(s["mean"]) << ", max " << num(s["max"])
      << "\n";
  }
  if (r.contains("iso_distance_vox")) {
    const json& d = r["iso_distance_vox"];
    o << "  iso distance (voxels): max " << num(d["max"]) << ", mean " << num(d["mean"]) << " over "
      << d["count"] << " vertices";
    if (d.value("unbracketed", size_t(0)) > 0) o << " (" << d["unbracketed"] << " by first-order estimate)";
    o << "\n";
  }
  return o.str();
}

}  // namespace ivmesh
