// ivmesh convert IN OUT: reads a mesh (.vtu, .msh, .mesh) and writes it in the format of OUT's
// extension (.vtu, .msh, .mesh, .inp, .off, .stl, .ply, .obj), keeping regions and boundary tags.
#include <cstdio>

#include "cli.hpp"
#include "core/error.hpp"
#include "io/mesh_reader.hpp"
#include "io/mesh_writer.hpp"
#include "output_paths.hpp"

namespace ivmesh::cli {

int cmd_convert(const std::vector<std::string>& argv) {
  Args args("convert", argv,
            {{"base64", false, "VTU output: inline base64 (uncompressed) instead of appended binary"},
             {"no-compress", false, "VTU output: appended data without zlib compression"},
             {"ply-ascii", false, "PLY output: ascii with a per-face tag instead of binary little endian (no tags)"}},
            2, 2,
            "convert IN OUT [--base64] [--no-compress] [--ply-ascii]\n"
            "  IN: .vtu, .msh (Gmsh 4.1 ASCII), .mesh (MEDIT ASCII)\n"
            "  OUT: .vtu, .msh, .mesh, .inp, .xdmf (+ .h5), .off, .stl, .ply, .obj (surface formats get the faces)");
  if (args.help_requested()) {
    std::fputs(args.help_text().c_str(), stdout);
    return 0;
  }
  const std::string in = args.positional()[0];
  const std::string out = args.positional()[1];
  if (!is_mesh_read_extension(in)) throw usage_error("convert: cannot read '" + in + "' (readable: .vtu, .msh, .mesh)");
  if (!is_mesh_write_extension(out))
    throw usage_error("convert: cannot write '" + out + "' (use .vtu, .msh, .mesh, .inp, .xdmf, .off, .stl, .ply or .obj)");
  check_output_path("convert", "", out);
  const Mesh mesh = read_mesh(in);
  MeshWriteOptions options;
  options.vtu_base64 = args.has("base64");
  options.ply_ascii = args.has("ply-ascii");
  options.vtu_compress = !args.has("no-compress");
  write_mesh(out, mesh, options);
  return 0;
}

}  // namespace ivmesh::cli
