// --plots DIR for `mesh` and `improve` (quality/plots.hpp): the histograms before and after. The
// folder is made early and the files listed by output_dir.hpp.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli.hpp"

namespace ivmesh::cli {

OptionSpec plots_option_spec();
// Writes the figures into DIR (atomically, each); the paths written, none without tets.
std::vector<std::string> write_plots(const std::string& dir, const nlohmann::json& before, const nlohmann::json& after);

}  // namespace ivmesh::cli
