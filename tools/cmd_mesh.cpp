// ivmesh mesh (stub until its issue lands).
#include "cli.hpp"
#include "core/error.hpp"

namespace ivmesh::cli {

int cmd_mesh(const std::vector<std::string>& argv) {
  Args args("mesh", argv, {}, 0, 16, "mesh");
  throw usage_error("mesh: not implemented yet");
}

}  // namespace ivmesh::cli
