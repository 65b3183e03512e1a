// PNG encoding through libpng (Debian libpng-dev): 8-bit grey or RGB, no interlace, default zlib
// level, row filters None, Sub and Up only. Only this file sees libpng's headers.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace ivmesh {

// The PNG file bytes of a width x height picture with `channels` (1 grey, 3 RGB) bytes per pixel,
// rows top down. Throws an internal Error if libpng fails.
std::string encode_png(int width, int height, int channels, const std::vector<uint8_t>& pixels);

// encode_png written to `path` through AtomicFile (no partial file on failure).
void write_png(const std::string& path, int width, int height, int channels, const std::vector<uint8_t>& pixels);

}  // namespace ivmesh
