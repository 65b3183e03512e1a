#include "pictures/slice_raster.hpp"

#include <cmath>
#include <cstdio>

#include "core/format.hpp"

namespace ivmesh {

namespace {

constexpr Rgb kWhite{255, 255, 255}, kBlack{0, 0, 0};

void draw_grey(Raster& r, const SliceScene& s, const SliceLayout& l) {
  // Voxel (a, b) covers u in [a - 0.5, a + 0.5], v likewise; block edges rounded to whole pixels.
  auto px = [](double x) { return int(std::lround(x)); };
  for (int64_t b = 0; b < s.grey.nv; ++b) {
    const int y0 = px(l.y(double(b) + 0.5)), y1 = px(l.y(double(b) - 0.5));
    for (int64_t a = 0; a < s.grey.nu; ++a) {
      const uint8_t g = s.grey.value[size_t(a + s.grey.nu * b)];
      const int x0 = px(l.x(double(a) - 0.5)), x1 = px(l.x(double(a) + 0.5));
      r.fill_rect(x0, y0, x1 - x0, y1 - y0, Rgb{g, g, g});
    }
  }
}

void draw_cut(Raster& r, const SliceScene& s, const SliceLayout& l) {
  const bool edges = draw_element_edges(s, l);
  std::vector<double> xs, ys;
  for (const CutPolygon& p : s.cut.polygons) {
    xs.resize(p.count), ys.resize(p.count);
    for (uint32_t i = 0; i < p.count; ++i) xs[i] = l.x(s.cut.u[p.first + i]), ys[i] = l.y(s.cut.v[p.first + i]);
    const Rgb c = polygon_colour(s, p);
    r.fill_polygon(xs.data(), ys.data(), int(p.count), c, fill_alpha(s));
    if (!edges) continue;
    for (uint32_t i = 0; i < p.count; ++i) r.line(xs[i], ys[i], xs[(i + 1) % p.count], ys[(i + 1) % p.count], darker(c, 0.5));
  }
  for (const auto& seg : s.cut.outline) r.line(l.x(seg[0]), l.y(seg[1]), l.x(seg[2]), l.y(seg[3]), kBlack);
}

void draw_legend(Raster& r, const SliceScene& s, const SliceLayout& l) {
  const int x = l.view_w + 16;
  r.fill_rect(l.view_w, 0, l.legend_w, l.height, kWhite);
  if (s.colour == SliceColour::region) {
    int y = 16;
    for (size_t i = 0; i < s.regions.size() && y + 20 < l.height; ++i, y += 24) {
      r.fill_rect(x, y, 18, 18, region_colour(s.regions[i]));
      r.text(x + 28, y + 4, std::to_string(s.regions[i]), kBlack);
    }
    return;
  }
  // Quality: one bar per element kind present (tets: 0..70.5 deg; hexes: scaled Jacobian 0..1).
  const int top = 28, bar = std::max(100, l.height - 60);
  int bx = x;
  for (int kind = 0; kind < 2; ++kind) {
    if (kind == 0 ? !s.has_tets && s.has_hexes : !s.has_hexes) continue;
    for (int j = 0; j < bar; ++j) r.fill_rect(bx, top + j, 18, 1, ramp_colour(1.0 - double(j) / (bar - 1)));
    r.text(bx, top - 14, kind == 0 ? format_number(kTetQualityMax, "%.1f") : "1", kBlack);
    r.text(bx, top + bar + 6, "0", kBlack);
    bx += 60;
  }
}

}  // namespace

Raster render_slice(const SliceScene& s) {
  const SliceLayout l = slice_layout(s);
  Raster r(l.width, l.height, kWhite);
  if (!s.grey.value.empty()) draw_grey(r, s, l);
  draw_cut(r, s, l);
  draw_legend(r, s, l);
  return r;
}

}  // namespace ivmesh
