#include "denoise_options.hpp"

#include <optional>

namespace ivmesh::cli {

std::vector<OptionSpec> denoise_option_specs() {
  return {{"bilateral", true, "SIGMA_S,SIGMA_R: bilateral filter, spatial sigma in voxels (radius 2 SIGMA_S), range sigma in data units"},
          {"diffusion", true, "ITERS,K: Perona-Malik diffusion steps and edge threshold K in data units (after --bilateral)"}};
}

DenoiseParams denoise_params_from(const Args& args) {
  DenoiseParams p;
  if (args.has("bilateral")) {
    const auto v = parse_number_list(args.get("bilateral"), "--bilateral SIGMA_S,SIGMA_R", 2);
    p.bilateral = BilateralParams{v[0], v[1]};
  }
  if (args.has("diffusion")) {
    const auto v = parse_number_list(args.get("diffusion"), "--diffusion ITERS,K", 2);
    p.diffusion = diffusion_params(v[0], v[1]);
  }
  validate_denoise(p);
  return p;
}

// --denoise [--bilateral ..] [--diffusion ..]: the parameters (the default estimated when neither
// is given), or none; --bilateral or --diffusion alone is a usage Error.
std::optional<DenoiseParams> denoise_from(const Args& args, const MeshParams& p) {
  if (!args.has("denoise")) {
    for (const char* o : {"bilateral", "diffusion"})
      if (args.has(o)) throw usage_error(std::string("mesh: --") + o + " needs --denoise");
    return std::nullopt;
  }
  if (p.region.mode == MeshMode::labels) throw usage_error("mesh: --denoise is not for --mode labels (it would blur the labels)");
  return denoise_params_from(args);
}

}  // namespace ivmesh::cli
