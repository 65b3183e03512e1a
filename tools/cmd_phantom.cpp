// ivmesh phantom: writes the bundled test phantom (src/synth/phantom.hpp) as NRRD, and prints its
// analytic truth so a mesh of it can be checked by hand.
#include <array>
#include <cstdio>

#include "cli.hpp"
#include "core/error.hpp"
#include "io/volume_writer.hpp"
#include "output_paths.hpp"
#include "synth/phantom.hpp"

namespace ivmesh::cli {

int cmd_phantom(const std::vector<std::string>& argv) {
  Args args("phantom", argv,
            {{"size", true, "samples per axis, 9..1025 (default 65)"},
             {"out", true, "output file (.nrrd), required", false, 'o'},
             {"spacing", true, "physical sample spacing a,b,c (default 1,1,1)"},
             {"raw", false, "write uncompressed data (default gzip)"}},
            0, 0, "phantom --out FILE.nrrd [--size N] [--spacing a,b,c] [--raw]");
  if (args.help_requested()) {
    std::fputs(args.help_text().c_str(), stdout);
    std::fputs(
        "The phantom: a sharp-edged block with a cylindrical through-hole, a spherical cavity and a thin\n"
        "fin, sampled as a signed distance in voxels (positive inside). Truth at iso 0: 2 boundary\n"
        "components (outer genus 1, cavity genus 0).\n",
        stdout);
    return 0;
  }
  if (!args.has("out")) throw usage_error("phantom: --out FILE.nrrd is required");
  const std::string out = args.get("out");
  if (out.size() < 5 || out.compare(out.size() - 5, 5, ".nrrd") != 0)
    throw usage_error("phantom: --out '" + out + "' must end in .nrrd");
  const int n = int(args.get_int("size", kPhantomDefaultSize, kPhantomMinSize, kPhantomMaxSize));
  std::array<double, 3> spacing{1, 1, 1};
  if (args.has("spacing")) {
    const auto s = parse_number_list(args.get("spacing"), "--spacing", 3);
    for (int a = 0; a < 3; ++a) {
      if (!(s[size_t(a)] > 0)) throw usage_error("--spacing: values must be positive, got '" + args.get("spacing") + "'");
      spacing[size_t(a)] = s[size_t(a)];
    }
  }
  check_output_path("phantom", "--out", out);
  Volume v = make_phantom(n);
  v.spacing = spacing;
  write_nrrd(out, v, !args.has("raw"));
  const PhantomTruth t = phantom_truth(n);
  std::printf("phantom: %dx%dx%d samples written to %s; truth at iso 0: %d boundary components "
              "(genus %d and %d), volume %.3f voxels^3, fin %.2f voxels thick\n",
              n, n, n, out.c_str(), t.components, t.genus[0], t.genus[1], t.volume, t.fin_thickness);
  return 0;
}

}  // namespace ivmesh::cli
