#include "quality/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/format.hpp"

namespace ivmesh {
namespace {

constexpr double kW = 720, kH = 430, kLeft = 80, kRight = 700, kTop = 70, kBottom = 370;
constexpr const char* kBeforeColour = "#9a9a9a";
constexpr const char* kAfterColour = "#1f6fb4";

std::string num(double v, const char* f = "%.4g") { return format_number(v, f); }

struct Axis {
  double lo, hi, top;  // x range; y: log10(1 + count) up to `top`
  double x(double v) const { return kLeft + (v - lo) / (hi - lo) * (kRight - kLeft); }
  double y(double count) const { return kBottom - std::log10(1 + count) / top * (kBottom - kTop); }
};

// The bars of one histogram: half of each bin, on the left (before) or the right (after).
void bars(std::ostringstream& s, const Axis& a, const nlohmann::json& h, bool right, const char* colour) {
  const auto counts = h["counts"].get<std::vector<uint64_t>>();
  const double w = (a.hi - a.lo) / double(counts.size());
  for (size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] == 0) continue;
    const double x0 = a.x(a.lo + w * double(i)) + (right ? 0.5 : 0.0) * (a.x(w) - a.x(0));
    const double top = a.y(double(counts[i]));
    s << "<rect x=\"" << num(x0 + 0.5, "%.2f") << "\" y=\"" << num(top, "%.2f") << "\" width=\""
      << num(0.5 * (a.x(w) - a.x(0)) - 1, "%.2f") << "\" height=\"" << num(kBottom - top, "%.2f") << "\" fill=\"" << colour
      << "\"><title>" << counts[i] << "</title></rect>\n";
  }
}

void axes(std::ostringstream& s, const Axis& a, double tick, const std::string& xlabel) {
  s << "<line x1=\"" << kLeft << "\" y1=\"" << kBottom << "\" x2=\"" << kRight << "\" y2=\"" << kBottom
    << "\" stroke=\"black\"/>\n<line x1=\"" << kLeft << "\" y1=\"" << kTop << "\" x2=\"" << kLeft << "\" y2=\"" << kBottom
    << "\" stroke=\"black\"/>\n";
  for (double v = a.lo; v <= a.hi + 1e-9; v += tick)
    s << "<line x1=\"" << num(a.x(v), "%.2f") << "\" y1=\"" << kBottom << "\" x2=\"" << num(a.x(v), "%.2f") << "\" y2=\""
      << kBottom + 5 << "\" stroke=\"black\"/><text x=\"" << num(a.x(v), "%.2f") << "\" y=\"" << kBottom + 20
      << "\" text-anchor=\"middle\">" << num(v, "%g") << "</text>\n";
  for (double c = 1; std::log10(1 + c) <= a.top + 1e-9; c *= 10)
    s << "<line x1=\"" << kLeft - 5 << "\" y1=\"" << num(a.y(c), "%.2f") << "\" x2=\"" << kLeft << "\" y2=\""
      << num(a.y(c), "%.2f") << "\" stroke=\"black\"/><text x=\"" << kLeft - 8 << "\" y=\"" << num(a.y(c) + 4, "%.2f")
      << "\" text-anchor=\"end\">" << num(c, "%g") << "</text>\n";
  s << "<text x=\"" << (kLeft + kRight) / 2 << "\" y=\"" << kBottom + 45 << "\" text-anchor=\"middle\">" << xlabel
    << "</text>\n<text x=\"20\" y=\"" << (kTop + kBottom) / 2 << "\" text-anchor=\"middle\" transform=\"rotate(-90 20 "
    << (kTop + kBottom) / 2 << ")\">tets (log scale)</text>\n";
}

void goal(std::ostringstream& s, const Axis& a, double v) {
  s << "<line x1=\"" << num(a.x(v), "%.2f") << "\" y1=\"" << kTop << "\" x2=\"" << num(a.x(v), "%.2f") << "\" y2=\""
    << kBottom << "\" stroke=\"#c0392b\" stroke-dasharray=\"5,4\"/><text x=\"" << num(a.x(v), "%.2f") << "\" y=\""
    << kTop - 4 << "\" text-anchor=\"middle\" fill=\"#c0392b\">goal " << num(v, "%g") << "</text>\n";
}

// One figure: `metric` is the summaries' key; `range` says min..max of each in the legend.
std::string figure(const nlohmann::json& before, const nlohmann::json& after, const char* metric, const char* title,
                   const std::string& xlabel, double tick, std::vector<double> goals) {
  const nlohmann::json& hb = before["histograms"][metric];
  const nlohmann::json& ha = after["histograms"][metric];
  uint64_t most = 1;
  for (const auto* h : {&hb, &ha})
    for (uint64_t c : (*h)["counts"].get<std::vector<uint64_t>>()) most = std::max(most, c);
  const Axis a{hb["lo"].get<double>(), hb["hi"].get<double>(), std::ceil(std::log10(1 + double(most)))};
  auto range = [&](const nlohmann::json& q) {
    const nlohmann::json& m = q[metric];
    return num(m["min"].get<double>()) + " .. " + num(m["max"].get<double>());
  };
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kW
    << "\" height=\"" << kH << "\" viewBox=\"0 0 " << kW << " " << kH
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << kW / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" << title << "</text>\n";
  bars(s, a, hb, false, kBeforeColour);
  bars(s, a, ha, true, kAfterColour);
  axes(s, a, tick, xlabel);
  for (double g : goals) goal(s, a, g);
  s << "<rect x=\"" << kLeft + 10 << "\" y=\"32\" width=\"12\" height=\"12\" fill=\"" << kBeforeColour << "\"/><text x=\""
    << kLeft + 28 << "\" y=\"43\">before: " << range(before) << "</text>\n<rect x=\"" << kLeft + 300
    << "\" y=\"32\" width=\"12\" height=\"12\" fill=\"" << kAfterColour << "\"/><text x=\"" << kLeft + 318
    << "\" y=\"43\">after: " << range(after) << "</text>\n</svg>\n";
  return s.str();
}

}  // namespace

std::vector<std::pair<std::string, std::string>> quality_plots(const nlohmann::json& before, const nlohmann::json& after) {
  if (!before.contains("histograms") || !after.contains("histograms")) return {};
  return {{"dihedral.svg", figure(before, after, "dihedral_deg", "Dihedral angles (each tet's smallest and largest)",
                                  "dihedral angle (degrees)", 30, {15, 165})},
          {"joe_liu.svg", figure(before, after, "joe_liu", "Joe-Liu quality per tet", "Joe-Liu (1 = regular)", 0.1, {0.16})}};
}

}  // namespace ivmesh
