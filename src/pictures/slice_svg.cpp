#include "pictures/slice_svg.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "core/format.hpp"
#include "io/base64.hpp"
#include "pictures/png_writer.hpp"

namespace ivmesh {

namespace {

std::string num(double v) { return format_number(v, "%.5g"); }

std::string hex(Rgb c) {
  char b[8];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", c.r, c.g, c.b);
  return b;
}

void grey_image(std::ostringstream& o, const SliceScene& s, const SliceLayout& l) {
  // Rows top down, v up: the plane's last row first.
  std::vector<uint8_t> rows(s.grey.value.size());
  for (int64_t b = 0; b < s.grey.nv; ++b)
    std::copy_n(&s.grey.value[size_t(b * s.grey.nu)], s.grey.nu, &rows[size_t((s.grey.nv - 1 - b) * s.grey.nu)]);
  const std::string png = encode_png(int(s.grey.nu), int(s.grey.nv), 1, rows);
  std::string b64;
  base64_encode_append(b64, png.data(), png.size());
  o << "<image x='0' y='0' width='" << num(double(s.grey.nu) * l.scale_u) << "' height='" << num(double(s.grey.nv) * l.scale_v)
    << "' preserveAspectRatio='none' style='image-rendering:pixelated' href='data:image/png;base64," << b64 << "'/>\n";
}

void cut(std::ostringstream& o, const SliceScene& s, const SliceLayout& l) {
  const bool edges = draw_element_edges(s, l);
  o << "<g fill-opacity='" << (fill_alpha(s)) << "' stroke-width='" << (edges ? 1 : 0) << "'>\n";
  for (const CutPolygon& p : s.cut.polygons) {
    const Rgb c = polygon_colour(s, p);
    o << "<polygon fill='" << hex(c) << "'" << (edges ? " stroke='" + hex(darker(c, 0.5)) + "'" : "") << " points='";
    for (uint32_t i = 0; i < p.count; ++i)
      o << (i ? " " : "") << num(l.x(s.cut.u[p.first + i])) << "," << num(l.y(s.cut.v[p.first + i]));
    o << "'/>\n";
  }
  o << "</g>\n<path fill='none' stroke='black' stroke-width='1' d='";
  for (const auto& g : s.cut.outline)
    o << "M" << num(l.x(g[0])) << " " << num(l.y(g[1])) << "L" << num(l.x(g[2])) << " " << num(l.y(g[3]));
  o << "'/>\n";
}

void legend(std::ostringstream& o, const SliceScene& s, const SliceLayout& l) {
  const int x = l.view_w + 12;
  o << "<rect x='" << l.view_w << "' y='0' width='" << l.legend_w << "' height='" << l.height << "' fill='white'/>\n";
  if (s.colour == SliceColour::region) {
    o << "<text x='" << x << "' y='14' font-size='12'>region</text>\n";
    for (size_t i = 0; i < s.regions.size(); ++i)
      o << "<rect x='" << x << "' y='" << 24 + 22 * i << "' width='16' height='16' fill='" << hex(region_colour(s.regions[i]))
        << "'/><text x='" << x + 24 << "' y='" << 37 + 22 * i << "' font-size='12'>" << s.regions[i] << "</text>\n";
    return;
  }
  const bool hexes = s.has_hexes && !s.has_tets;
  const int bar = std::max(100, l.height - 70);
  o << "<defs><linearGradient id='q' x1='0' y1='1' x2='0' y2='0'>";
  for (int i = 0; i <= 8; ++i) o << "<stop offset='" << num(i / 8.0) << "' stop-color='" << hex(ramp_colour(i / 8.0)) << "'/>";
  o << "</linearGradient></defs>\n<text x='" << x << "' y='14' font-size='12'>"
    << (hexes ? "scaled Jacobian" : "min dihedral (deg)") << "</text>\n";
  o << "<rect x='" << x << "' y='30' width='18' height='" << bar << "' fill='url(#q)'/>\n";
  o << "<text x='" << x + 24 << "' y='40' font-size='12'>" << (hexes ? "1" : num(kTetQualityMax)) << "</text>\n";
  o << "<text x='" << x + 24 << "' y='" << 30 + bar << "' font-size='12'>0</text>\n";
}

}  // namespace

std::string slice_svg(const SliceScene& s) {
  const SliceLayout l = slice_layout(s);
  std::ostringstream o;
  o << "<?xml version='1.0' encoding='UTF-8'?>\n<svg xmlns='http://www.w3.org/2000/svg' width='" << l.width
    << "' height='" << l.height << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n";
  if (!s.grey.value.empty()) grey_image(o, s, l);
  cut(o, s, l);
  legend(o, s, l);
  o << "</svg>\n";
  return o.str();
}

}  // namespace ivmesh
