// --plots DIR for `mesh` and `improve` (quality/plots.hpp): the histograms before and after.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli.hpp"

namespace ivmesh::cli {

OptionSpec plots_option_spec();
// Makes DIR if needed: a usage error (exit 2) before any output when it cannot be one.
void prepare_plots_dir(const std::string& dir);
// Writes the figures into DIR (atomically, each); the paths written, none without tets.
std::vector<std::string> write_plots(const std::string& dir, const nlohmann::json& before, const nlohmann::json& after);
// "  plots     DIR/dihedral.svg, DIR/joe_liu.svg" on stdout.
void print_plots(const std::vector<std::string>& paths);

}  // namespace ivmesh::cli
