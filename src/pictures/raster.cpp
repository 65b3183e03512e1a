#include "pictures/raster.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace ivmesh {

Raster::Raster(int width, int height, Rgb background) : w_(width), h_(height), rgb_(size_t(width) * size_t(height) * 3) {
  for (size_t i = 0; i < rgb_.size(); i += 3) rgb_[i] = background.r, rgb_[i + 1] = background.g, rgb_[i + 2] = background.b;
}

Rgb Raster::at(int x, int y) const {
  const size_t i = 3 * (size_t(y) * size_t(w_) + size_t(x));
  return {rgb_[i], rgb_[i + 1], rgb_[i + 2]};
}

void Raster::put(int x, int y, Rgb c, double alpha) {
  if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
  uint8_t* p = &rgb_[3 * (size_t(y) * size_t(w_) + size_t(x))];
  if (alpha >= 1) {
    p[0] = c.r, p[1] = c.g, p[2] = c.b;
    return;
  }
  auto mix = [&](uint8_t o, uint8_t n) { return uint8_t(std::lround((1 - alpha) * o + alpha * n)); };
  p[0] = mix(p[0], c.r), p[1] = mix(p[1], c.g), p[2] = mix(p[2], c.b);
}

void Raster::fill_rect(int x, int y, int w, int h, Rgb c) {
  for (int j = std::max(0, y); j < std::min(h_, y + h); ++j)
    for (int i = std::max(0, x); i < std::min(w_, x + w); ++i) put(i, j, c);
}

void Raster::fill_polygon(const double* xs, const double* ys, int n, Rgb c, double alpha) {
  if (n < 3) return;
  const double ylo = *std::min_element(ys, ys + n), yhi = *std::max_element(ys, ys + n);
  const int j0 = std::max(0, int(std::ceil(ylo - 0.5))), j1 = std::min(h_ - 1, int(std::floor(yhi - 0.5)));
  std::vector<double> cross;
  for (int j = j0; j <= j1; ++j) {
    const double yc = j + 0.5;
    cross.clear();
    for (int a = 0, b = n - 1; a < n; b = a++)
      if ((ys[a] > yc) != (ys[b] > yc)) cross.push_back(xs[a] + (yc - ys[a]) * (xs[b] - xs[a]) / (ys[b] - ys[a]));
    std::sort(cross.begin(), cross.end());
    for (size_t k = 0; k + 1 < cross.size(); k += 2) {
      const int i0 = std::max(0, int(std::ceil(cross[k] - 0.5))), i1 = std::min(w_ - 1, int(std::ceil(cross[k + 1] - 0.5)) - 1);
      for (int i = i0; i <= i1; ++i) put(i, j, c, alpha);
    }
  }
}

void Raster::line(double x0, double y0, double x1, double y1, Rgb c) {
  int ax = int(std::floor(x0)), ay = int(std::floor(y0));
  const int bx = int(std::floor(x1)), by = int(std::floor(y1));
  const int dx = std::abs(bx - ax), dy = -std::abs(by - ay), sx = ax < bx ? 1 : -1, sy = ay < by ? 1 : -1;
  for (int err = dx + dy;;) {
    put(ax, ay, c);
    if (ax == bx && ay == by) return;
    const int e2 = 2 * err;
    if (e2 >= dy) err += dy, ax += sx;
    if (e2 <= dx) err += dx, ay += sy;
  }
}

int Raster::text(int x, int y, const std::string& s, Rgb c, int scale) {
  // 3x5 glyphs, one row per 3 bits (top row first), for "0123456789.-".
  static constexpr uint16_t kGlyphs[12] = {0x7B6F, 0x2C97, 0x73E7, 0x72CF, 0x5BC9, 0x79CF,
                                           0x79EF, 0x7292, 0x7BEF, 0x7BCF, 0x0002, 0x01C0};
  static constexpr char kChars[] = "0123456789.-";
  for (char ch : s) {
    const char* f = std::find(kChars, kChars + 12, ch);
    if (f != kChars + 12) {
      const uint16_t g = kGlyphs[f - kChars];
      for (int row = 0; row < 5; ++row)
        for (int col = 0; col < 3; ++col)
          if (g & (1u << (14 - 3 * row - col))) fill_rect(x + col * scale, y + row * scale, scale, scale, c);
    }
    x += 4 * scale;
  }
  return x;
}

}  // namespace ivmesh
