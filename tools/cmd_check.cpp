// ivmesh check MESH [--volume V --iso A [--iso2 B]] [--json]: validates a mesh file with the
// independent checker (src/check) and prints a short report or, with --json, DESIGN §5's object.
// Exit 0 when the mesh is valid, 1 when it is not, 2 for bad input or usage.
#include <cstdio>
#include <iostream>

#include "check/checker.hpp"
#include "cli.hpp"
#include "core/error.hpp"
#include "io/mesh_reader.hpp"
#include "io/volume_reader.hpp"
#include "progress_printer.hpp"

namespace ivmesh::cli {

int cmd_check(const std::vector<std::string>& argv) {
  const std::string synopsis = "check MESH [--volume V --iso A [--iso2 B]] [--json]";
  Args args("check", argv,
            {{"json", false, "print the report as one JSON object"},
             {"volume", true, "the volume the mesh came from: report iso_distance_vox"},
             {"iso", true, "isovalue α1 of the tag-1 surface (with --volume)"},
             {"iso2", true, "isovalue α2 of the tag-2 surface (with --volume)"},
             {"nan-as", true, "replace NaN/Inf volume samples with this value"},
             {"quiet", false, "no progress lines on stderr"},
             verbose_option_spec()},
            1, 1, synopsis);
  if (args.help_requested()) {
    std::cout << args.help_text()
              << "Checks conformity, orientation, hanging nodes, duplicates, the boundary's topology\n"
                 "(closed, manifold, components, genus) and quality. Exit 0: valid, 1: invalid, 2: bad input.\n";
    return 0;
  }
  if (args.has("iso") != args.has("volume"))
    throw usage_error("check: --volume and --iso go together");
  if (args.has("iso2") && !args.has("iso")) throw usage_error("check: --iso2 needs --iso and --volume");
  const ProgressFn progress = progress_printer(args, "check");
  CliStage read_stage(progress, "read");
  CheckOptions options;
  Volume volume;
  if (args.has("volume")) {
    options.iso1 = parse_double(args.get("iso"), "--iso");
    if (args.has("iso2")) options.iso2 = parse_double(args.get("iso2"), "--iso2");
    VolumeReadOptions vo;
    if (args.has("nan-as")) vo.nan_as = float(parse_double(args.get("nan-as"), "--nan-as"));
    volume = read_volume(args.get("volume"), vo);
    options.volume = &volume;
  }
  const Mesh mesh = read_mesh(args.positional()[0]);
  read_stage.done({{"vertices", double(mesh.num_vertices())}});
  CliStage check_stage(progress, "check");
  options.progress = check_stage.progress().updater();
  const nlohmann::json report = check_mesh(mesh, options);
  check_stage.done({{"valid", report["valid"].get<bool>() ? 1 : 0}});
  if (args.has("json"))
    std::cout << with_version(report).dump(2) << "\n";
  else
    std::cout << format_check_report(report);
  std::cout.flush();
  return report["valid"].get<bool>() ? 0 : 1;
}

}  // namespace ivmesh::cli
