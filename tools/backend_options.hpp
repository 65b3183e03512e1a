// --backend vulkan|cpu|auto and --device N, shared by mesh, bench and compare.
#pragma once
#include <vector>

#include "cli.hpp"
#include "device/backend.hpp"

namespace ivmesh::cli {

std::vector<OptionSpec> backend_option_specs(const char* default_backend);
// The requested backend (default `fallback`) and device (−1 when not given).
Backend backend_from(const Args& args, Backend fallback);
int device_from(const Args& args);

}  // namespace ivmesh::cli
