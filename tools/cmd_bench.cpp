// ivmesh bench (stub until its issue lands).
#include "cli.hpp"
#include "core/error.hpp"

namespace ivmesh::cli {

int cmd_bench(const std::vector<std::string>& argv) {
  Args args("bench", argv, {}, 0, 16, "bench");
  throw usage_error("bench: not implemented yet");
}

}  // namespace ivmesh::cli
