#include "mesh_options.hpp"

#include "core/error.hpp"

namespace ivmesh::cli {

std::vector<OptionSpec> mesh_option_specs() {
  return {
      {"mode", true, "interior|exterior|interval|surface (default interior)"},
      {"iso", true, "isovalue α (the lower one in interval mode)"},
      {"iso2", true, "upper isovalue (interval mode)"},
      {"below", false, "interior is F <= iso instead of F >= iso"},
      {"element", true, "tet|hex|tri|quad (default tet; surface mode: tri or quad)"},
      {"outer", true, "exterior mode's outer boundary: sphere|box (default sphere)"},
      {"radius", true, "outer sphere radius, physical units (default: just inside the volume)"},
      {"no-topology", false, "skip the topology subdivision of ambiguous cells (paper §5)"},
      {"max-splits", true, "most cells the subdivision may split (default 2 per voxel, at least 200000)"},
      {"no-improve", false, "tets: skip the quality improvement (the raw, untangled mesh)"},
  };
}

MeshParams mesh_params_from(const Args& args, const std::string& command, std::optional<double> default_iso) {
  MeshParams p;
  const std::string mode = args.get_choice("mode", "interior", {"interior", "exterior", "interval", "surface"});
  p.region.mode = mode == "interior"   ? MeshMode::interior
                  : mode == "exterior" ? MeshMode::exterior
                  : mode == "interval" ? MeshMode::interval
                                       : MeshMode::surface;
  if (!args.has("iso") && !default_iso) throw usage_error(command + ": --iso is required");
  p.region.iso1 = args.has("iso") ? parse_double(args.get("iso"), "--iso") : *default_iso;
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
  if (args.has("no-improve") && p.element != ElementType::tet)
    throw usage_error(command + ": --no-improve is only for --element tet (hexes and surfaces have no improvement stage)");
  if (args.has("max-splits")) p.max_splits = size_t(args.get_double("max-splits", 0, 1, 1e15));
  return p;
}

}  // namespace ivmesh::cli
