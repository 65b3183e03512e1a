// Early output checks: before any reading or meshing, each output path must name a file in an
// existing, writable folder (and not a folder itself), so a bad path fails in milliseconds with one
// line instead of after minutes of work. The CLI (tools/output_paths.hpp) and the Python module's
// write() call it.
#pragma once
#include <string>

namespace ivmesh {

// Throws usage Error "<command>: <option> PATH: <why>" when PATH cannot be written.
void check_output_path(const std::string& command, const std::string& option, const std::string& path);

}  // namespace ivmesh
