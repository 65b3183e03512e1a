// ivmesh: the command-line shell over libivmesh. Every failure ends as one line
// "ivmesh: <message>" and an exit code (2 usage/input, 3 resource/device/internal).
#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "cli.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "interrupt.hpp"
#include "suggest.hpp"

namespace {

struct Subcommand {
  const char* name;
  int (*run)(const std::vector<std::string>&);
  const char* summary;
};

const Subcommand kSubcommands[] = {
    {"info", ivmesh::cli::cmd_info, "print a volume's header, value range and histogram"},
    {"phantom", ivmesh::cli::cmd_phantom, "write the bundled test phantom volume"},
    {"mesh", ivmesh::cli::cmd_mesh, "mesh a volume into tets, hexes or a surface"},
    {"check", ivmesh::cli::cmd_check, "validate a mesh file and report its quality"},
    {"bench", ivmesh::cli::cmd_bench, "time each stage and report rates"},
    {"improve", ivmesh::cli::cmd_improve, "improve an existing tet mesh (.vtu .msh .mesh) against a volume"},
    {"convert", ivmesh::cli::cmd_convert, "convert a mesh between formats (.vtu .msh .mesh -> any)"},
    {"spectrum", ivmesh::cli::cmd_spectrum, "area, volume and gradient integral per isovalue; suggested isovalues"},
    {"denoise", ivmesh::cli::cmd_denoise, "bilateral filter and Perona-Malik diffusion of a volume (default: estimated)"},
    {"slice", ivmesh::cli::cmd_slice, "draw a mesh's cut through one plane over the image, as PNG or SVG"},
    {"compare", ivmesh::cli::cmd_compare, "run the CPU and Vulkan backends on one input and compare every array"},
};

void print_usage(std::FILE* to) {
  std::fprintf(to, "usage: ivmesh <subcommand> [options]   (ivmesh <subcommand> --help; ivmesh --version)\n"
                  "subcommands:\n");
  for (const auto& s : kSubcommands) std::fprintf(to, "  %-10s %s\n", s.name, s.summary);
}

}  // namespace

int main(int argc, char** argv) {
  ivmesh::cli::install_interrupt_handlers();
  if (argc < 2) {
    print_usage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(stdout);
    return 0;
  }
  if (name == "--version" || name == "-V" || name == "version") {
    std::printf("ivmesh %s\n", ivmesh::version());
    return 0;
  }
  std::vector<std::string> rest(argv + 2, argv + argc);
  try {
    for (const auto& s : kSubcommands)
      if (name == s.name) return s.run(rest);
    std::vector<std::string> names;
    for (const auto& s : kSubcommands) names.push_back(s.name);
    const std::string near = ivmesh::cli::closest_word(name, names);
    throw ivmesh::usage_error("unknown subcommand '" + name + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                              " (see 'ivmesh --help')");
  } catch (const ivmesh::Error& e) {
    std::fprintf(stderr, "ivmesh: %s\n", e.what());
    return ivmesh::exit_code_for(e.kind());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "ivmesh: out of memory\n");
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ivmesh: internal error: %s\n", e.what());
    return 3;
  }
}
