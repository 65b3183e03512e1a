#include "backend_options.hpp"

#include <string>

namespace ivmesh::cli {

std::vector<OptionSpec> backend_option_specs(const char* default_backend) {
  return {{"backend", true,
           std::string("vulkan|cpu|auto: where the per-cell kernels run (default ") + default_backend +
               "; auto: a hardware GPU, else the CPU)"},
          {"device", true, "Vulkan device index in the loader's order, CPU devices included (default IVMESH_DEVICE, else by type)"}};
}

Backend backend_from(const Args& args, Backend fallback) {
  return args.has("backend") ? parse_backend(args.get("backend")) : fallback;
}

int device_from(const Args& args) { return args.has("device") ? int(args.get_int("device", -1, 0, 1000)) : -1; }

}  // namespace ivmesh::cli
