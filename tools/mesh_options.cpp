#include "mesh_options.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "core/error.hpp"
#include "io/volume_reader.hpp"

namespace ivmesh::cli {

std::vector<OptionSpec> mesh_option_specs() {
  return {
      {"mode", true, "interior|exterior|interval|surface|labels (default interior; labels: an integer image, a region per label)"},
      {"iso", true, "isovalue α (the lower one in interval mode); mesh: auto picks the contour spectrum's strongest suggestion"},
      {"iso2", true, "upper isovalue (interval mode)"},
      {"below", false, "interior is F <= iso instead of F >= iso"},
      {"element", true, "tet|hex|tri|quad (default tet; surface mode: tri or quad)"},
      {"outer", true, "exterior mode's outer boundary: sphere|box (default sphere)"},
      {"radius", true, "outer sphere radius, physical units (default: just inside the volume)"},
      {"no-topology", false, "skip the topology subdivision of ambiguous cells (paper §5)"},
      {"max-splits", true, "most cells the subdivision may split (default 1 per 16 voxels, at least 200000)"},
      {"tol", true, "adaptive error tolerance, voxels, of the --error measure (default 0.25; 0: uniform); mesh: a list a,b,c makes one mesh each from one octree"},
      {"error", true, "qef|eq5: the geometric error (QEF residual, iso offset, chord; voxels) or the paper's Eq. 5 (default qef)"},
      {"max-size", true, "largest cell edge, voxels (default: no limit)"},
      {"min-size", true, "no boundary leaf smaller than this, voxels, where the topology allows"},
      {"refine", true, "X0,Y0,Z0,X1,Y1,Z1[:S] physical box meshed at most S voxels fine (default 1); repeatable"},
      {"size-field", true, "volume on the same grid: the largest cell edge, voxels, at each sample"},
      {"no-improve", false, "tets and hexes: skip the quality improvement (the raw, untangled mesh)"},
      {"no-pillow", false, "hexes: improve without the pillow layer along the boundary"},
      {"labels", true, "labels mode: mesh only these labels, e.g. 1,3,7 (default: every nonzero label)"},
      {"min-voxels", true, "labels mode: drop regions of fewer samples, and say which (default 1: keep all)"},
      {"smooth-labels", true, "labels mode: smooth each label's indicator with a Gaussian of S voxels, so interfaces are smooth, not voxel steps"},
      {"improve-effort", true, "tets and hexes: normal (default) or high (4x the improvement's work budgets, passes and rounds)"},
  };
}

std::vector<std::string> tol_list_from(const Args& args) {
  if (!args.has("tol")) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", MeshParams::kDefaultTol);
    return {b};
  }
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(args.get("tol"));
  while (std::getline(in, item, ',')) out.push_back(item);
  if (out.empty() || args.get("tol").back() == ',') throw usage_error("--tol: expected T or a list T1,T2,... of voxels");
  return out;
}

std::shared_ptr<const Volume> checked_size_field(Volume field) {
  for (float x : field.data)
    if (!(x > 0) || !std::isfinite(x)) throw input_error("--size-field: every value must be a positive size in voxels");
  return std::make_shared<const Volume>(std::move(field));
}

namespace {

// --max-size, --min-size, --refine, --size-field.
void parse_sizes(const Args& args, MeshParams& p) {
  SelectionParams& s = p.selection;
  s.max_size = args.get_double("max-size", 0, 1, 1e6);
  s.min_size = args.get_double("min-size", 0, 1, 1e6);
  for (const std::string& r : args.get_all("refine")) {
    const size_t colon = r.find(':');
    const std::vector<double> v = parse_number_list(r.substr(0, colon), "--refine", 6);
    MeshParams::PhysicalBox b;
    for (int a = 0; a < 3; ++a) b.lo[a] = std::min(v[a], v[a + 3]), b.hi[a] = std::max(v[a], v[a + 3]);
    if (colon != std::string::npos) b.size = parse_double(r.substr(colon + 1), "--refine size");
    if (!(b.size >= 1)) throw usage_error("--refine: the size after ':' must be at least 1 voxel");
    p.refine.push_back(b);
  }
  if (args.has("size-field")) p.size_field = checked_size_field(read_volume(args.get("size-field")));
}

void parse_selection(const Args& args, MeshParams& p) {
  SelectionParams& s = p.selection;
  p.tol_explicit = args.has("tol");
  const std::vector<std::string> tols = tol_list_from(args);
  s.tol = parse_double(tols[0], "--tol");
  for (const std::string& t : tols) {
    const double v = parse_double(t, "--tol");
    if (v < 0) throw usage_error("--tol: " + t + " is negative; give a tolerance >= 0 in voxels (0: uniform)");
  }
  s.error = args.get_choice("error", "qef", {"eq5", "qef"}) == "eq5" ? ErrorMeasure::eq5 : ErrorMeasure::qef;
  parse_sizes(args, p);
}

// --mode labels: no isovalue; tets or the interfaces alone; the label selection.
MeshParams label_params_from(const Args& args, const std::string& command, MeshParams p) {
  for (const char* o : {"iso", "iso2", "below", "outer", "radius", "no-topology", "max-splits", "improve-effort", "error",
                        "no-pillow"})
    if (args.has(o)) throw usage_error(command + ": --" + o + " is not for --mode labels");
  const std::string el = args.get_choice("element", "tet", {"tet", "tri"});
  p.element = el == "tri" ? ElementType::tri : ElementType::tet;
  p.improve = !args.has("no-improve");
  if (!p.improve && p.element != ElementType::tet)
    throw usage_error(command + ": --no-improve is only for --element tet (surfaces have no improvement stage)");
  p.tol_explicit = args.has("tol");
  if (args.has("labels")) {
    std::string item;
    std::istringstream in(args.get("labels"));
    while (std::getline(in, item, ',')) {
      const double l = parse_double(item, "--labels");
      if (l != std::floor(l) || l < 1) throw usage_error("--labels: " + args.get("labels") + ": labels are positive integers");
      p.labels.keep.push_back(int64_t(l));
    }
    if (p.labels.keep.empty() || args.get("labels").back() == ',') throw usage_error("--labels: expected L1,L2,...");
  }
  parse_sizes(args, p);  // max-size, refine, size-field: the coarse cells of uniform regions
  p.labels.min_voxels = args.get_int("min-voxels", 1, 1, int64_t(1) << 50);
  p.labels.smooth = args.get_double("smooth-labels", 0, 1e-3, 100);
  return p;
}

}  // namespace

MeshParams mesh_params_from(const Args& args, const std::string& command, std::optional<double> default_iso) {
  MeshParams p;
  const std::string mode = args.get_choice("mode", "interior", {"interior", "exterior", "interval", "surface", "labels"});
  p.region.mode = mode == "interior"   ? MeshMode::interior
                  : mode == "exterior" ? MeshMode::exterior
                  : mode == "interval" ? MeshMode::interval
                  : mode == "labels"   ? MeshMode::labels
                                       : MeshMode::surface;
  if (p.region.mode == MeshMode::labels) return label_params_from(args, command, p);
  for (const char* o : {"labels", "min-voxels", "smooth-labels"})
    if (args.has(o)) throw usage_error(command + ": --" + o + " is for --mode labels");
  if (!args.has("iso") && !default_iso) throw usage_error(command + ": --iso is required");
  if (args.get("iso") == "auto") {  // mesh: chosen from the volume's contour spectrum once it is read
    if (command != "mesh") throw usage_error(command + ": --iso auto is for ivmesh mesh only");
    if (mode == "interval") throw usage_error("mesh: --iso auto is not for interval mode; give --iso and --iso2");
    p.region.iso1 = 0;
  } else {
    p.region.iso1 = args.has("iso") ? parse_double(args.get("iso"), "--iso") : *default_iso;
  }
  if (p.region.mode == MeshMode::interval) {
    if (!args.has("iso2")) throw usage_error(command + ": interval mode needs --iso2");
    p.region.iso2 = parse_double(args.get("iso2"), "--iso2");
  } else if (args.has("iso2")) {
    throw usage_error(command + ": --iso2 is only for --mode interval");
  }
  p.region.below = args.has("below");
  const std::string el =
      args.get_choice("element", p.region.mode == MeshMode::surface ? "tri" : "tet", {"tet", "hex", "tri", "quad"});
  p.element = el == "tet" ? ElementType::tet : el == "hex" ? ElementType::hex : el == "tri" ? ElementType::tri : ElementType::quad;
  p.region.outer = args.get_choice("outer", "sphere", {"sphere", "box"}) == "box" ? OuterKind::box : OuterKind::sphere;
  if (args.has("outer") && p.region.mode != MeshMode::exterior)
    throw usage_error(command + ": --outer is only for --mode exterior");
  if (args.has("radius")) {
    p.region.sphere_radius = args.get_double("radius", 0, 1e-300, 1e300);
    if (p.region.mode != MeshMode::exterior || p.region.outer != OuterKind::sphere)
      throw usage_error(command + ": --radius is only for --mode exterior --outer sphere");
  }
  p.topology_subdivision = !args.has("no-topology");
  p.improve = !args.has("no-improve");
  const bool volume_elements = p.element == ElementType::tet || p.element == ElementType::hex;
  if (args.has("no-improve") && !volume_elements)
    throw usage_error(command + ": --no-improve is only for --element tet or hex (surfaces have no improvement stage)");
  p.pillow = !args.has("no-pillow");
  if (args.has("no-pillow") && (p.element != ElementType::hex || !p.improve))
    throw usage_error(command + ": --no-pillow is only for --element hex with the improvement on");
  p.improve_effort = args.get_choice("improve-effort", "normal", {"normal", "high"}) == "high" ? ImproveEffort::high
                                                                                            : ImproveEffort::normal;
  if (args.has("improve-effort") && (!volume_elements || !p.improve))
    throw usage_error(command + ": --improve-effort is only for --element tet or hex with the improvement on");
  if (args.has("max-splits")) p.max_splits = size_t(args.get_double("max-splits", 0, 1, 1e15));
  parse_selection(args, p);
  return p;
}

}  // namespace ivmesh::cli
