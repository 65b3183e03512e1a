// ivmesh slice MESH [--volume V] [--axis x|y|z] [--at K] --out FILE.png|.svg [--color region|quality]:
// a picture of the mesh's cut through one plane over the image slice (src/pictures). With --volume
// K is the voxel plane (rounded to the nearest), else a physical coordinate; the default is the
// middle. Exit 2 for bad input, before any file is written.
#include <chrono>
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "core/error.hpp"
#include "io/mesh_reader.hpp"
#include "io/volume_reader.hpp"
#include "output_paths.hpp"
#include "pictures/slice_scene.hpp"
#include "progress_printer.hpp"
#include "volume_options.hpp"

namespace ivmesh::cli {

int cmd_slice(const std::vector<std::string>& argv) {
  auto spec = volume_option_specs();
  const std::vector<OptionSpec> own = {
      {"out", true, "the picture: .png or .svg (required)", false, 'o'},
      {"volume", true, "the image under the cut (mesh coordinates are physical, as ivmesh writes them)"},
      {"axis", true, "the plane's normal: x, y or z (default z)"},
      {"at", true, "the plane: a voxel plane of --volume (default its middle), else a physical coordinate"},
      {"color", true, "fill the cut by region (default) or by quality (tets: min dihedral, hexes: scaled Jacobian)"},
      {"quiet", false, "print nothing on success"},
      verbose_option_spec()};
  spec.insert(spec.end(), own.begin(), own.end());
  Args args("slice", argv, spec, 1, 1, "slice MESH [--volume V] [--axis x|y|z] [--at K] --out FILE.png|.svg [--color region|quality]");
  if (args.help_requested()) {
    std::cout << args.help_text()
              << "Draws the cut of every tet and hex through the plane, filled by region (palette tab10: region r in\n"
                 "colour r mod 10) or by quality (viridis), with the boundary's outline in black, over the volume's\n"
                 "plane in grey (window: its 1st..99th percentile). u runs right and v up: (x, y) for --axis z,\n"
                 "(x, z) for y, (y, z) for x.\n";
    return 0;
  }
  if (!args.has("out")) throw usage_error("slice: --out FILE.png|.svg is required");
  const std::string out = args.get("out");
  if (!is_slice_picture_extension(out)) throw usage_error("slice: --out " + out + ": the picture must be .png or .svg");
  const int axis = axis_from_name(args.get_choice("axis", "z", {"x", "y", "z"}));
  const SliceColour colour =
      args.get_choice("color", "region", {"region", "quality"}) == "region" ? SliceColour::region : SliceColour::quality;
  const bool has_at = args.has("at");
  const double at = has_at ? parse_double(args.get("at"), "--at") : 0;
  check_output_path("slice", "--out", out);

  const auto t0 = std::chrono::steady_clock::now();
  const ProgressFn progress = progress_printer(args, "slice");
  CliStage read_stage(progress, "read");
  const Mesh mesh = read_mesh(args.positional()[0]);
  if (!mesh.has_volume_elements())
    throw input_error(args.positional()[0] + ": no tets or hexes to cut (a surface mesh)");
  Volume volume;
  if (args.has("volume")) volume = read_volume(args.get("volume"), volume_options_from(args));
  const Volume* v = args.has("volume") ? &volume : nullptr;
  const double plane = slice_plane(mesh, v, axis, has_at ? at : centre_plane(mesh, v, axis));  // before any line
  read_stage.done({{"tets", double(mesh.num_tets())}, {"hexes", double(mesh.num_hexes())}});
  CliStage cut_stage(progress, "cut");
  const SliceScene scene = make_slice_scene(mesh, v, axis, plane, colour);
  cut_stage.done({{"polygons", double(scene.cut.polygons.size())}});
  CliStage write_stage(progress, "write");
  write_slice_picture(out, scene);
  write_stage.done();
  if (args.has("quiet")) return 0;
  const SliceLayout l = slice_layout(scene);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::string regions;
  for (size_t i = 0; i < scene.regions.size() && i < 12; ++i) regions += (i ? "," : "") + std::to_string(scene.regions[i]);
  if (scene.regions.size() > 12) regions += ",...";
  std::printf("ivmesh slice: %s, plane %c = %g%s -> %s (%d x %d px): %zu tets and %zu hexes cut, regions [%s]; %.0f ms\n",
              args.positional()[0].c_str(), "xyz"[axis], scene.cut.at, v ? " (voxel plane)" : "", out.c_str(), l.width,
              l.height, scene.cut.tets_cut, scene.cut.hexes_cut, regions.c_str(), ms);
  return 0;
}

}  // namespace ivmesh::cli
