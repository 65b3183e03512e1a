#include "plots_option.hpp"

#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "quality/plots.hpp"

namespace ivmesh::cli {

OptionSpec plots_option_spec() {
  return {"plots", true, "tets: write SVG histograms of dihedral angle and Joe-Liu, before and after improvement, into DIR"};
}

void prepare_plots_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir, ec)) throw usage_error("--plots " + dir + ": cannot make that folder");
}

std::vector<std::string> write_plots(const std::string& dir, const nlohmann::json& before, const nlohmann::json& after) {
  std::vector<std::string> paths;
  for (const auto& [name, svg] : quality_plots(before, after)) {
    const std::string path = (std::filesystem::path(dir) / name).string();
    AtomicFile f(path, false);
    f.stream() << svg;
    f.commit();
    paths.push_back(path);
  }
  return paths;
}

void print_plots(const std::vector<std::string>& paths) {
  if (paths.empty()) return;
  std::string list;
  for (const std::string& p : paths) list += (list.empty() ? "" : ", ") + p;
  std::printf("  plots     %s\n", list.c_str());
}

}  // namespace ivmesh::cli
