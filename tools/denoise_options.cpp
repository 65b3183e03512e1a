#include "denoise_options.hpp"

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

}  // namespace ivmesh::cli
