// --bilateral SIGMA_S,SIGMA_R and --diffusion ITERS,K, shared by `denoise` and `mesh --denoise`,
// parsed into DenoiseParams (preprocess/denoise.hpp) with one set of messages.
#pragma once
#include <vector>

#include "cli.hpp"
#include "preprocess/denoise.hpp"

namespace ivmesh::cli {

std::vector<OptionSpec> denoise_option_specs();
// Neither option: the estimated default. Usage Errors for malformed lists and impossible values.
DenoiseParams denoise_params_from(const Args& args);

}  // namespace ivmesh::cli
