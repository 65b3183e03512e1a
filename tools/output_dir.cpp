#include "output_dir.hpp"

#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "output_paths.hpp"

namespace ivmesh::cli {

void prepare_output_dir(const std::string& command, const std::string& option, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir, ec)) throw usage_error(command + ": " + option + " " + dir + ": cannot make that folder");
  check_output_path(command, option, (std::filesystem::path(dir) / "probe").string());  // writable?
}

void print_output_list(const std::string& label, const std::vector<std::string>& paths) {
  if (paths.empty()) return;
  std::string list;
  for (const std::string& p : paths) list += (list.empty() ? "" : ", ") + p;
  std::printf("  %-9s %s\n", label.c_str(), list.c_str());
}

}  // namespace ivmesh::cli
