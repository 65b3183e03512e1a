// ivmesh denoise IN OUT [--bilateral SIGMA_S,SIGMA_R] [--diffusion ITERS,K] [--backend B]: the
// denoising filters (preprocess/denoise.hpp), bilateral first; with neither, the default
// estimated from the data. OUT is NRRD (gzip unless --no-compress). The parameters used go to
// stderr, the output is written atomically and only when the filters succeed.
#include <cstdio>

#include "backend_options.hpp"
#include "cli.hpp"
#include "core/error.hpp"
#include "denoise_options.hpp"
#include "io/volume_reader.hpp"
#include "io/volume_writer.hpp"
#include "output_paths.hpp"
#include "volume_options.hpp"

namespace ivmesh::cli {

int cmd_denoise(const std::vector<std::string>& argv) {
  auto spec = volume_option_specs();
  for (auto v : {denoise_option_specs(), backend_option_specs("auto")}) spec.insert(spec.end(), v.begin(), v.end());
  spec.push_back({"no-compress", false, "write the NRRD raw instead of gzip"});
  spec.push_back({"quiet", false, "do not print the parameters used"});
  Args args("denoise", argv, spec, 2, 2, "denoise IN OUT.nrrd [--bilateral SIGMA_S,SIGMA_R] [--diffusion ITERS,K]");
  if (args.help_requested()) {
    std::fputs(args.help_text().c_str(), stdout);
    return 0;
  }
  const std::string in = args.positional()[0], out = args.positional()[1];
  const DenoiseParams p = denoise_params_from(args);
  if (out.size() < 5 || out.compare(out.size() - 5, 5, ".nrrd") != 0)
    throw usage_error("denoise: OUT " + out + ": the denoised volume is written as NRRD; name it .nrrd");
  check_output_path("denoise", "OUT", out);
  BackendChoice choice;
  choice.requested = backend_from(args, Backend::automatic);
  choice.device = device_from(args);
  const Volume v = read_volume(in, volume_options_from(args));
  DenoiseReport rep;
  const Volume d = denoise(v, p, choice, &rep);
  write_nrrd(out, d, !args.has("no-compress"));
  if (!args.has("quiet")) {
    if (!rep.note.empty() && args.has("backend")) std::fprintf(stderr, "ivmesh: %s\n", rep.note.c_str());
    std::fprintf(stderr, "ivmesh: %s\n", denoise_summary(rep).c_str());
  }
  return 0;
}

}  // namespace ivmesh::cli
