#include "pictures/palette.hpp"

#include <algorithm>
#include <cmath>

namespace ivmesh {

Rgb region_colour(int32_t region) { return kRegionPalette[((region % 10) + 10) % 10]; }

Rgb ramp_colour(double t) {
  static constexpr Rgb stops[5] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 4;
  const int i = std::min(3, int(t));
  const double f = t - i;
  auto mix = [&](uint8_t a, uint8_t b) { return uint8_t(std::lround(a + f * (b - a))); };
  return {mix(stops[i].r, stops[i + 1].r), mix(stops[i].g, stops[i + 1].g), mix(stops[i].b, stops[i + 1].b)};
}

double quality_position(double quality, bool hex) { return hex ? quality : quality / kTetQualityMax; }

Rgb darker(Rgb c, double f) {
  auto d = [&](uint8_t x) { return uint8_t(std::lround(x * (1 - f))); };
  return {d(c.r), d(c.g), d(c.b)};
}

}  // namespace ivmesh
