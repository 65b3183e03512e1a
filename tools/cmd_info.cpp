// ivmesh info (stub until its issue lands).
#include "cli.hpp"
#include "core/error.hpp"

namespace ivmesh::cli {

int cmd_info(const std::vector<std::string>& argv) {
  Args args("info", argv, {}, 0, 16, "info");
  throw usage_error("info: not implemented yet");
}

}  // namespace ivmesh::cli
