// ivmesh check (stub until its issue lands).
#include "cli.hpp"
#include "core/error.hpp"

namespace ivmesh::cli {

int cmd_check(const std::vector<std::string>& argv) {
  Args args("check", argv, {}, 0, 16, "check");
  throw usage_error("check: not implemented yet");
}

}  // namespace ivmesh::cli
