// An RGB picture and the few primitives slice pictures need: even-odd scanline fill of a polygon
// (optionally blended over what is there), 1-pixel lines, rectangles and digits in a 3x5 font.
// Coordinates are pixels, (0, 0) the top-left corner; a pixel is filled when its centre is inside.
// No antialiasing.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "pictures/palette.hpp"

namespace ivmesh {

class Raster {
 public:
  Raster(int width, int height, Rgb background);
  int width() const { return w_; }
  int height() const { return h_; }
  const std::vector<uint8_t>& rgb() const { return rgb_; }  // width * height * 3, rows top down
  Rgb at(int x, int y) const;

  // Pixel (x, y) set to c, or blended: (1 - alpha) * old + alpha * c. Outside the picture: nothing.
  void put(int x, int y, Rgb c, double alpha = 1);
  void fill_rect(int x, int y, int w, int h, Rgb c);
  // The polygon with corners (xs[i], ys[i]), i < n, filled with the even-odd rule.
  void fill_polygon(const double* xs, const double* ys, int n, Rgb c, double alpha = 1);
  // A line from one point to another (Bresenham between the pixels holding them).
  void line(double x0, double y0, double x1, double y1, Rgb c);
  // Digits, '.', '-' and ' ' in a 3x5 font, `scale` pixels per font pixel; other characters are
  // skipped as spaces. Returns the x after the text.
  int text(int x, int y, const std::string& s, Rgb c, int scale = 2);

 private:
  int w_, h_;
  std::vector<uint8_t> rgb_;
};

}  // namespace ivmesh
