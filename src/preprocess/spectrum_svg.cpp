#include "preprocess/spectrum_svg.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "core/format.hpp"

namespace ivmesh {

namespace {

constexpr double kWidth = 800, kLeft = 90, kRight = 20, kTop = 40, kPanel = 170, kGap = 30;

std::string num(double v) { return format_number(v, "%.4g"); }

std::string escape(const std::string& t) {
  std::string o;
  for (char c : t) o += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return o;
}

struct Axis {
  double lo, hi;
  double x(double a) const { return kLeft + (a - lo) / (hi - lo) * (kWidth - kLeft - kRight); }
};

void panel(std::ostringstream& o, const Axis& ax, const std::vector<double>& iso, const std::vector<double>& y,
           double top, const char* name, const char* colour) {
  const double ymax = std::max(*std::max_element(y.begin(), y.end()), 1e-300);
  auto py = [&](double v) { return top + kPanel - v / ymax * kPanel; };
  o << "<rect x='" << kLeft << "' y='" << top << "' width='" << kWidth - kLeft - kRight << "' height='" << kPanel
    << "' fill='none' stroke='#888'/>\n";
  o << "<text x='" << kLeft - 6 << "' y='" << top + 10 << "' text-anchor='end' font-size='11'>" << num(ymax) << "</text>\n";
  o << "<text x='" << kLeft - 6 << "' y='" << top + kPanel << "' text-anchor='end' font-size='11'>0</text>\n";
  o << "<text x='" << kLeft + 8 << "' y='" << top + 16 << "' font-size='13' fill='" << colour << "'>" << name << "</text>\n";
  o << "<polyline fill='none' stroke='" << colour << "' stroke-width='1.5' points='";
  for (size_t b = 0; b < iso.size(); ++b) o << num(ax.x(iso[b])) << "," << num(py(y[b])) << " ";
  o << "'/>\n";
}

}  // namespace

std::string spectrum_svg(const Spectrum& s, const std::string& title) {
  std::ostringstream o;
  const double height = kTop + 4 * kPanel + 3 * kGap + 50;
  const Axis ax{s.isovalues.front(), s.isovalues.back()};
  o << "<?xml version='1.0' encoding='UTF-8'?>\n<svg xmlns='http://www.w3.org/2000/svg' width='" << kWidth
    << "' height='" << height << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n";
  o << "<text x='" << kWidth / 2 << "' y='22' text-anchor='middle' font-size='15'>contour spectrum of "
    << escape(title) << "</text>\n";
  // The fourth panel is the curve the suggestions are the peaks of.
  std::vector<double> mean(s.area.size(), 0.0);
  const double amax = *std::max_element(s.area.begin(), s.area.end());
  for (size_t b = 0; b < mean.size(); ++b)
    if (s.area[b] >= kMinAreaShare * amax) mean[b] = s.gradient_integral[b] / s.area[b];
  const char* names[4] = {"isosurface area", "volume of F &gt;= isovalue", "gradient integral over the isosurface",
                          "mean gradient on the isosurface (integral / area): suggestions at its peaks"};
  const char* colours[4] = {"#1f77b4", "#2ca02c", "#d62728", "#9467bd"};
  const std::vector<double>* ys[4] = {&s.area, &s.volume, &s.gradient_integral, &mean};
  for (int i = 0; i < 4; ++i) panel(o, ax, s.isovalues, *ys[i], kTop + i * (kPanel + kGap), names[i], colours[i]);
  const double bottom = kTop + 4 * kPanel + 3 * kGap;
  for (int t = 0; t <= 4; ++t) {
    const double a = ax.lo + (ax.hi - ax.lo) * t / 4;
    o << "<text x='" << num(ax.x(a)) << "' y='" << bottom + 16 << "' text-anchor='middle' font-size='11'>" << num(a)
      << "</text>\n";
  }
  o << "<text x='" << kWidth / 2 << "' y='" << bottom + 36 << "' text-anchor='middle' font-size='12'>isovalue</text>\n";
  for (size_t i = 0; i < s.suggested.size(); ++i) {
    const double x = ax.x(s.suggested[i]);
    o << "<line x1='" << num(x) << "' y1='" << kTop << "' x2='" << num(x) << "' y2='" << bottom
      << "' stroke='#555' stroke-dasharray='5,4'/>\n";
    o << "<text x='" << num(x + 4) << "' y='" << kTop + 30 + 14 * double(i) << "' font-size='12'>suggested "
      << num(s.suggested[i]) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace ivmesh
