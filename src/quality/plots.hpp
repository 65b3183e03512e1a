// The --plots figures (issue 18, like the paper's Fig. 15): SVG histograms of the dihedral angles
// (each tet's smallest and largest) and of Joe-Liu, before and after improvement side by side, on a
// log scale (the few worst tets matter most), with the goals marked. Hand-written SVG from
// two quality summaries (quality/summary.hpp, their "histograms"); pure: the caller writes them.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace ivmesh {

// {file name, SVG text}: "dihedral.svg" and "joe_liu.svg"; empty when the summaries hold no tets.
std::vector<std::pair<std::string, std::string>> quality_plots(const nlohmann::json& before, const nlohmann::json& after);

}  // namespace ivmesh
