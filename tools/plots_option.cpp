#include "plots_option.hpp"

#include <filesystem>

#include "io/atomic_file.hpp"
#include "quality/plots.hpp"

namespace ivmesh::cli {

OptionSpec plots_option_spec() {
  return {"plots", true, "tets: write SVG histograms of dihedral angle and Joe-Liu, before and after improvement, into DIR"};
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

}  // namespace ivmesh::cli
