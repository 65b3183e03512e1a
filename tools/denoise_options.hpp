// --bilateral SIGMA_S,SIGMA_R and --diffusion ITERS,K, shared by `denoise` and `mesh --denoise`,
// parsed into DenoiseParams (preprocess/denoise.hpp) with one set of messages.
#pragma once
#include <optional>
#include <vector>

#include "cli.hpp"
#include "extract/mesher.hpp"
#include "preprocess/denoise.hpp"

namespace ivmesh::cli {

std::vector<OptionSpec> denoise_option_specs();
// Neither option: the estimated default. Usage Errors for malformed lists and impossible values.
DenoiseParams denoise_params_from(const Args& args);
// mesh --denoise [--bilateral ..] [--diffusion ..]: the parameters (the default estimated when
// neither is given), or none; --bilateral or --diffusion alone, or labels mode, is a usage Error.
std::optional<DenoiseParams> denoise_from(const Args& args, const MeshParams& p);

}  // namespace ivmesh::cli
