// Early output checks (io/output_path.hpp, in the library since the Python module checks its
// paths the same way).
#pragma once
#include "io/output_path.hpp"

namespace ivmesh::cli {

using ivmesh::check_output_path;

}  // namespace ivmesh::cli
