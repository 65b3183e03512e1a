// Output folders of the figure options (--plots, --preview): made before any work, and the files
// written there listed in the summary.
#pragma once
#include <string>
#include <vector>

namespace ivmesh::cli {

// Makes DIR if needed; a usage Error "<command>: <option> DIR: ..." (exit 2) when it cannot be a writable folder.
void prepare_output_dir(const std::string& command, const std::string& option, const std::string& dir);
// "  <label padded to 10>PATH, PATH" on stdout; nothing for no paths.
void print_output_list(const std::string& label, const std::vector<std::string>& paths);

}  // namespace ivmesh::cli
