// ivmesh improve IN OUT --volume V --iso A [--iso2 B]: improves an existing tet mesh (ivmesh's own
// or another tool's, .vtu .msh .mesh, in the volume's physical space, boundary faces stored with
// tags 1-4) with the tet improvement stage (quality/improve.hpp), checks it and writes it. A hex
// mesh (boundary quads tagged) gets what `mesh --element hex` does: a pillow layer
// (quality/pillow.hpp; --no-pillow for a mesh that has one) and hex smoothing (quality/hex_improve.hpp).
#include <cstdio>

#include "check/checker.hpp"
#include "cli.hpp"
#include "core/error.hpp"
#include "io/mesh_reader.hpp"
#include "io/mesh_writer.hpp"
#include "io/volume_reader.hpp"
#include "output_paths.hpp"
#include "output_dir.hpp"
#include "plots_option.hpp"
#include "progress_printer.hpp"
#include "quality/hex_improve.hpp"
#include "quality/improve.hpp"
#include "quality/summary.hpp"
#include "volume_options.hpp"

namespace ivmesh::cli {

int cmd_improve(const std::vector<std::string>& argv) {
  auto spec = volume_option_specs();
  spec.push_back({"volume", true, "the volume the mesh came from (required)"});
  spec.push_back({"iso", true, "isovalue α1 of the tag-1 surface (required)"});
  spec.push_back({"iso2", true, "isovalue α2 of the tag-2 surface"});
  spec.push_back({"quiet", false, "print nothing on success (no summary, no progress lines)"});
  spec.push_back(verbose_option_spec());
  spec.push_back(plots_option_spec());
  spec.push_back({"improve-effort", true, "normal (default) or high (4x the work budgets, passes and rounds)"});
  spec.push_back({"no-pillow", false, "hex meshes: no pillow layer (for a mesh that has one)"});
  Args args("improve", argv, spec, 2, 2, "improve IN OUT --volume V --iso A [--iso2 B] [--plots DIR]");
  if (args.help_requested()) {
    std::printf("%s", args.help_text().c_str());
    return 0;
  }
  const std::string in = args.positional()[0], out = args.positional()[1];
  if (!is_mesh_read_extension(in)) throw usage_error("improve: cannot read '" + in + "' (readable: .vtu, .msh, .mesh)");
  if (!is_mesh_write_extension(out)) throw usage_error("improve: cannot write '" + out + "' (use .vtu, .msh, .mesh, .inp or .xdmf)");
  const std::string ext = out.substr(out.find_last_of('.') + 1);
  if (ext == "off" || ext == "stl" || ext == "ply" || ext == "obj")
    throw usage_error("improve: " + out + " is a surface format; tets and hexes need .vtu .msh .mesh or .inp");
  if (!args.has("volume") || !args.has("iso")) throw usage_error("improve: --volume V and --iso A are required");
  check_output_path("improve", "", out);
  ImproveOptions o;
  o.iso1 = parse_double(args.get("iso"), "--iso");
  o.effort = args.get_choice("improve-effort", "normal", {"normal", "high"}) == "high" ? ImproveEffort::high
                                                                                     : ImproveEffort::normal;
  o.iso2 = args.has("iso2") ? parse_double(args.get("iso2"), "--iso2") : o.iso1;
  if (args.has("plots")) prepare_output_dir("improve", "--plots", args.get("plots"));
  const ProgressFn progress = progress_printer(args, "improve");
  CliStage read_stage(progress, "read");
  Mesh mesh = read_mesh(in);
  const bool hex = mesh.num_tets() == 0 && mesh.num_hexes() > 0;
  if (!hex && mesh.num_tets() == 0) throw input_error("improve: " + in + " has no tets or hexes");
  if (hex ? mesh.num_quads() == 0 : mesh.num_tris() == 0)
    throw input_error("improve: " + in + " stores no boundary " + (hex ? "quads" : "triangles") + " (their tags say which vertices may slide)");
  if (args.has("no-pillow") && !hex) throw usage_error("improve: --no-pillow is only for hex meshes");
  const Volume volume = read_volume(args.get("volume"), volume_options_from(args));
  read_stage.done({{"vertices", double(mesh.num_vertices())}, {"tets", double(mesh.num_tets())}});
  apply_index_transform(mesh, volume);
  CliStage improve_stage(progress, "improve");
  o.progress = improve_stage.progress().updater();
  const nlohmann::json before = quality_summary(mesh, volume);
  size_t moved = 0;
  HexQualityStats hq;
  ImproveStats st{};
  if (hex) {
    hq = pillow_and_improve_hexes(mesh, volume, o, !args.has("no-pillow"));
    moved = hq.improve.projected + hq.improve.smoothed;
  } else {
    st = improve_tets(mesh, volume, o);
    moved = st.projected + st.smoothed;
  }
  const nlohmann::json after = quality_summary(mesh, volume);
  apply_physical_transform(mesh, volume);
  improve_stage.done({{"projected", double(hex ? hq.improve.projected : st.projected)},
                      {"smoothed", double(hex ? hq.improve.smoothed : st.smoothed)},
                      {"contracted", double(st.contracted)}, {"flips23", double(st.flips23)},
                      {"edge_removals", double(st.edge_removals)}, {"boundary_flips", double(st.boundary_flips)}});
  CliStage check_stage(progress, "check");
  CheckOptions co;
  co.volume = &volume;
  co.iso1 = o.iso1;
  if (args.has("iso2")) co.iso2 = o.iso2;
  co.progress = check_stage.progress().updater();
  const nlohmann::json check = check_mesh(mesh, co);
  check_stage.done({{"valid", check["valid"].get<bool>() ? 1 : 0}});
  CliStage write_stage(progress, "write");
  write_mesh(out, mesh, MeshWriteOptions{});
  write_stage.done();
  const std::vector<std::string> plots = args.has("plots") ? write_plots(args.get("plots"), before, after) : std::vector<std::string>{};
  if (!args.has("quiet")) {
    std::printf("ivmesh improve: %s -> %s (%zu vertices moved)\n", in.c_str(), out.c_str(), moved);
    if (hex) {
      std::printf("  scaled Jacobian min %.4g -> %.4g; pillow %zu hexes%s (%.0f ms), improve %.0f ms; check %s\n",
                  before["scaled_jacobian"]["min"].get<double>(), after["scaled_jacobian"]["min"].get<double>(),
                  hq.pillow_undone ? size_t(0) : hq.pillow.layer_hexes, hq.pillow_undone ? " (taken out again)" : "",
                  hq.pillow_ms, hq.improve_ms, check["valid"].get<bool>() ? "valid" : "INVALID");
    } else {
      std::printf("  dihedral %.2f..%.2f -> %.2f..%.2f deg; Joe-Liu min %.4g -> %.4g; check %s\n",
                  before["dihedral_deg"]["min"].get<double>(), before["dihedral_deg"]["max"].get<double>(),
                  after["dihedral_deg"]["min"].get<double>(), after["dihedral_deg"]["max"].get<double>(),
                  before["joe_liu"]["min"].get<double>(), after["joe_liu"]["min"].get<double>(),
                  check["valid"].get<bool>() ? "valid" : "INVALID");
    }
    print_output_list("plots", plots);
  }
  if (!check["valid"].get<bool>()) {
    std::fprintf(stderr, "ivmesh: warning: the mesh written to %s failed the checker\n", out.c_str());
    return 1;
  }
  return 0;
}

}  // namespace ivmesh::cli
