// ivmesh compare INPUT --iso A [mesh options] [--device N] [--json]: runs the octree build (every
// level) and the mesher on the CPU path and on a Vulkan device, and reports per level and per
// array whether they agree: active-cell counts, sign codes, min/max and topology flags must be
// equal; QEF sums are compared by max abs difference (bound 1e-9 relative to the largest |sum|),
// minimisers within 1e-4 voxel, errors by relative difference ≤ 1e-5; and the final meshes must
// be identical. Exit 0 when all agree, 1 on any difference beyond those bounds (2 bad input,
// 3 device failure: no fallback here, comparing needs the device).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "backend_options.hpp"
#include "mesh_options.hpp"
#include "cli.hpp"
#include "core/error.hpp"
#include "extract/mesher.hpp"
#include "io/volume_reader.hpp"
#include "octree/octree.hpp"
#include "volume_options.hpp"

namespace ivmesh::cli {
namespace {

constexpr double k_qef_rel = 1e-9, k_minimizer_vox = 1e-4, k_err_rel = 1e-5;

template <class T>
size_t mismatches(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return std::max(a.size(), b.size());
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) n += std::memcmp(&a[i], &b[i], sizeof(T)) != 0;
  return n;
}

nlohmann::json exact(const char*, size_t bad, bool& ok) {
  ok = ok && bad == 0;
  return {{"equal", bad == 0}, {"mismatches", bad}};
}

double max_abs(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

double max_abs_value(const std::vector<double>& a) {
  double m = 0;
  for (double v : a) m = std::max(m, std::fabs(v));
  return m;
}

double max_rel(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    const double d = std::fabs(a[i] - b[i]), s = std::max(std::fabs(a[i]), std::fabs(b[i]));
    m = std::max(m, s > 0 ? d / s : 0.0);
  }
  return m;
}

}  // namespace

int cmd_compare(const std::vector<std::string>& argv) {
  auto spec = volume_option_specs();
  const auto region_specs = mesh_option_specs();
  spec.insert(spec.end(), region_specs.begin(), region_specs.end());
  const std::vector<OptionSpec> own = {
      {"device", true, "Vulkan device index in the loader's order (default IVMESH_DEVICE, else by type)"},
      {"json", false, "print one JSON object"},
  };
  spec.insert(spec.end(), own.begin(), own.end());
  Args args("compare", argv, spec, 1, 1, "compare INPUT --iso A [mesh options] [--device N] [--json]");
  if (args.help_requested()) {
    std::printf("%s", args.help_text().c_str());
    return 0;
  }
  const std::string input = args.positional()[0];
  MeshParams p = mesh_params_from(args, "compare");
  p.device = device_from(args);
  validate_params(p);
  const Volume volume = read_volume(input, volume_options_from(args));
  p.region = validate_region(p.region, volume);

  // The octree over every level, on both backends. Interval mode compares both surfaces.
  OctreeRequest req;
  req.keep_classify = true;
  req.field.alpha1 = float(p.region.iso1);
  req.field.alpha2 = float(p.region.iso2);
  req.field.interval = p.region.mode == MeshMode::interval;
  for (int a = 0; a < 3; ++a) req.field.spacing[a] = volume.spacing[a];
  BackendChoice cpu, vk;
  cpu.requested = Backend::cpu;
  vk.requested = Backend::vulkan;
  vk.device = p.device;
  const OctreeResult C = run_octree(volume, req, cpu);
  const OctreeResult G = run_octree(volume, req, vk);

  bool ok = true;
  nlohmann::json j;
  j["input"] = {{"file", input}, {"dims", volume.dims}};
  j["device"] = vk.device_name;
  j["bounds"] = {{"qef_rel", k_qef_rel}, {"minimizer_vox", k_minimizer_vox}, {"err_rel", k_err_rel}};
  j["classify"] = {{"code1", exact("code1", mismatches(C.classify.code1, G.classify.code1), ok)},
                   {"code2", exact("code2", mismatches(C.classify.code2, G.classify.code2), ok)},
                   {"fmin", exact("fmin", mismatches(C.classify.fmin, G.classify.fmin), ok)},
                   {"fmax", exact("fmax", mismatches(C.classify.fmax, G.classify.fmax), ok)},
                   {"active", exact("active", mismatches(C.classify.active, G.classify.active), ok)}};
  const auto& HC = C.hermite;
  const auto& HG = G.hermite;
  const bool slots_equal = HC.px.size() == HG.px.size();
  ok = ok && slots_equal;
  j["hermite"] = {{"slots", {{"cpu", HC.px.size()}, {"vulkan", HG.px.size()}, {"equal", slots_equal}}},
                  {"ecount", exact("ecount", mismatches(HC.ecount, HG.ecount), ok)},
                  {"position_max_abs_diff", std::max({max_abs(HC.px, HG.px), max_abs(HC.py, HG.py), max_abs(HC.pz, HG.pz)})},
                  {"normal_max_abs_diff", std::max({max_abs(HC.qx, HG.qx), max_abs(HC.qy, HG.qy), max_abs(HC.qz, HG.qz)})}};
  const size_t nl = std::max(C.levels.size(), G.levels.size());
  if (C.levels.size() != G.levels.size()) ok = false;
  for (size_t l = 0; l < std::min(C.levels.size(), G.levels.size()); ++l) {
    const OctreeLevel &a = C.levels[l], &b = G.levels[l];
    nlohmann::json L;
    L["level"] = l;
    const bool counts = a.key.size() == b.key.size();
    ok = ok && counts;
    L["cells"] = {{"cpu", a.key.size()}, {"vulkan", b.key.size()}, {"equal", counts}};
    L["key"] = exact("key", mismatches(a.key, b.key), ok);
    L["code1"] = exact("code1", mismatches(a.code1, b.code1), ok);
    L["code2"] = exact("code2", mismatches(a.code2, b.code2), ok);
    L["mid1"] = exact("mid1", mismatches(a.mid1, b.mid1), ok);
    L["mid2"] = exact("mid2", mismatches(a.mid2, b.mid2), ok);
    L["safe"] = exact("safe", mismatches(a.safe, b.safe), ok);
    L["fmin"] = exact("fmin", mismatches(a.fmin, b.fmin), ok);
    L["fmax"] = exact("fmax", mismatches(a.fmax, b.fmax), ok);
    const double qd = max_abs(a.qef, b.qef), qs = std::max(1.0, max_abs_value(a.qef));
    const bool qok = counts && qd <= k_qef_rel * qs;
    const double md = std::max({max_abs(a.x, b.x), max_abs(a.y, b.y), max_abs(a.z, b.z)});
    const bool mok = counts && md <= k_minimizer_vox;
    const double ed = max_rel(a.err, b.err);
    const bool eok = counts && ed <= k_err_rel;
    ok = ok && qok && mok && eok;
    L["qef"] = {{"max_abs_diff", qd}, {"ok", qok}};
    L["minimizer"] = {{"max_abs_diff_vox", md}, {"ok", mok}};
    L["err"] = {{"max_rel_diff", ed}, {"ok", eok}};
    j["levels"].push_back(L);
  }
  j["octree_levels"] = nl;

  // The meshes, each backend placing the voxel cells' minimisers.
  MeshParams pc = p, pg = p;
  pc.backend = Backend::cpu;
  pg.backend = Backend::vulkan;
  const MeshResult mc = mesh_volume(volume, pc), mg = mesh_volume(volume, pg);
  const Mesh &A = mc.mesh, &B = mg.mesh;
  const bool identical = mismatches(A.x, B.x) == 0 && mismatches(A.y, B.y) == 0 && mismatches(A.z, B.z) == 0 &&
                         A.tets == B.tets && A.hexes == B.hexes && A.tris == B.tris && A.quads == B.quads &&
                         A.tet_region == B.tet_region && A.hex_region == B.hex_region && A.tri_tag == B.tri_tag &&
                         A.quad_tag == B.quad_tag;
  ok = ok && identical;
  j["mesh"] = {{"identical", identical},
               {"vertices", {{"cpu", A.num_vertices()}, {"vulkan", B.num_vertices()}}},
               {"elements", {{"cpu", A.num_tets() + A.num_hexes() + A.num_tris() + A.num_quads()},
                             {"vulkan", B.num_tets() + B.num_hexes() + B.num_tris() + B.num_quads()}}},
               {"vulkan_backend_used", mg.backend}};
  j["agree"] = ok;

  if (args.has("json")) {
    std::printf("%s\n", with_version(j).dump(2).c_str());
    return ok ? 0 : 1;
  }
  std::printf("ivmesh compare: %s (%lld x %lld x %lld), cpu vs %s\n", input.c_str(), (long long)volume.dims[0],
              (long long)volume.dims[1], (long long)volume.dims[2], vk.device_name.c_str());
  auto yn = [](const nlohmann::json& e) { return e["equal"].get<bool>() ? "=" : "DIFF"; };
  std::printf("  classify   code1 %s code2 %s fmin %s fmax %s active %s\n", yn(j["classify"]["code1"]),
              yn(j["classify"]["code2"]), yn(j["classify"]["fmin"]), yn(j["classify"]["fmax"]), yn(j["classify"]["active"]));
  std::printf("  hermite    slots %zu / %zu, position diff %.3g, normal diff %.3g\n", HC.px.size(), HG.px.size(),
              j["hermite"]["position_max_abs_diff"].get<double>(), j["hermite"]["normal_max_abs_diff"].get<double>());
  std::printf("  %5s %9s %9s %5s %5s %5s %5s %5s %11s %11s %11s\n", "level", "cpu", "vulkan", "keys", "codes", "mids",
              "safe", "minmx", "qef diff", "minim diff", "err rel");
  for (const auto& L : j["levels"]) {
    const bool codes = L["code1"]["equal"].get<bool>() && L["code2"]["equal"].get<bool>();
    const bool mids = L["mid1"]["equal"].get<bool>() && L["mid2"]["equal"].get<bool>();
    const bool mm = L["fmin"]["equal"].get<bool>() && L["fmax"]["equal"].get<bool>();
    std::printf("  %5d %9zu %9zu %5s %5s %5s %5s %5s %11.3g %11.3g %11.3g\n", L["level"].get<int>(),
                L["cells"]["cpu"].get<size_t>(), L["cells"]["vulkan"].get<size_t>(), yn(L["key"]), codes ? "=" : "DIFF",
                mids ? "=" : "DIFF", yn(L["safe"]), mm ? "=" : "DIFF", L["qef"]["max_abs_diff"].get<double>(),
                L["minimizer"]["max_abs_diff_vox"].get<double>(), L["err"]["max_rel_diff"].get<double>());
  }
  std::printf("  mesh       %s (%zu / %zu vertices)\n", identical ? "identical" : "DIFFERENT", A.num_vertices(),
              B.num_vertices());
  std::printf("  %s\n", ok ? "all agree" : "MISMATCH beyond the bounds");
  return ok ? 0 : 1;
}

}  // namespace ivmesh::cli
