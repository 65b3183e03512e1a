// ivmesh phantom (stub until its issue lands).
#include "cli.hpp"
#include "core/error.hpp"

namespace ivmesh::cli {

int cmd_phantom(const std::vector<std::string>& argv) {
  Args args("phantom", argv, {}, 0, 16, "phantom");
  throw usage_error("phantom: not implemented yet");
}

}  // namespace ivmesh::cli
