// NRRD writer: NRRD0004, attached data, float32 samples in little-endian byte order, raw or gzip
// (mtime 0, so the same volume gives the same bytes). Identity directions and a zero origin are
// written as `spacings`; anything else as `space dimension: 3` + `space directions` (the axis
// vectors scaled by the spacing) + `space origin`. Numbers use %.17g so they read back exactly.
#include "io/volume_writer.hpp"

#include <bit>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/error.hpp"
#include "core/format.hpp"
#include "io/atomic_file.hpp"
#include "io/gzip.hpp"

namespace ivmesh {

namespace {
std::string num(double d) { return format_number(d, "%.17g"); }
}  // namespace

void write_nrrd(const std::string& path, const Volume& volume, bool gzip) {
  if (volume.dims[0] <= 0 || volume.dims[1] <= 0 || volume.dims[2] <= 0 || volume.data.size() != volume.size())
    throw internal_error(path + ": cannot write a volume whose data does not match its dims");
  std::string h = "NRRD0004\n# written by ivmesh\ntype: float\ndimension: 3\n";
  h += "sizes: " + std::to_string(volume.dims[0]) + " " + std::to_string(volume.dims[1]) + " " +
       std::to_string(volume.dims[2]) + "\n";
  const bool plain = volume.direction == identity3() && volume.origin == std::array<double, 3>{0, 0, 0};
  if (plain) {
    h += "spacings: " + num(volume.spacing[0]) + " " + num(volume.spacing[1]) + " " + num(volume.spacing[2]) + "\n";
  } else {
    h += "space dimension: 3\nspace directions:";
    for (int c = 0; c < 3; ++c) {
      h += " (";
      for (int r = 0; r < 3; ++r) {
        if (r) h += ",";
        h += num(volume.direction[r][c] * volume.spacing[c]);
      }
      h += ")";
    }
    h += "\nspace origin: (" + num(volume.origin[0]) + "," + num(volume.origin[1]) + "," + num(volume.origin[2]) + ")\n";
  }
  h += "kinds: domain domain domain\nendian: little\n";
  h += std::string("encoding: ") + (gzip ? "gzip" : "raw") + "\n\n";

  AtomicFile file(path);
  file.stream().write(h.data(), std::streamsize(h.size()));
  const float* samples = volume.data.data();
  std::vector<float> swapped;
  if constexpr (std::endian::native == std::endian::big) {
    swapped.resize(volume.data.size());
    for (size_t i = 0; i < swapped.size(); ++i) {
      uint32_t u;
      std::memcpy(&u, &volume.data[i], 4);
      u = __builtin_bswap32(u);
      std::memcpy(&swapped[i], &u, 4);
    }
    samples = swapped.data();
  }
  const size_t bytes = volume.data.size() * sizeof(float);
  if (gzip) deflate_to(file.stream(), samples, bytes, ZFormat::gzip, 6);
  else file.stream().write(reinterpret_cast<const char*>(samples), std::streamsize(bytes));
  file.commit();
}

}  // namespace ivmesh
