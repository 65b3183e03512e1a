// write_slice_picture (pictures/slice_scene.hpp): the writer by extension.
#include <string>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "pictures/png_writer.hpp"
#include "pictures/slice_raster.hpp"
#include "pictures/slice_svg.hpp"

namespace ivmesh {

void write_slice_picture(const std::string& path, const SliceScene& scene) {
  if (!is_slice_picture_extension(path)) throw usage_error(path + ": a slice picture is .png or .svg");
  if (path.compare(path.size() - 4, 4, ".png") == 0) {
    const Raster r = render_slice(scene);
    write_png(path, r.width(), r.height(), 3, r.rgb());
    return;
  }
  const std::string svg = slice_svg(scene);
  AtomicFile f(path, false);
  f.stream() << svg;
  f.commit();
}

}  // namespace ivmesh
