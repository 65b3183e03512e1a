#include "preview_option.hpp"

#include <filesystem>

#include "pictures/slice_scene.hpp"

namespace ivmesh::cli {

OptionSpec preview_option_spec() {
  return {"preview", true, "volume elements: write slice_x.png, slice_y.png, slice_z.png (cuts through the middle) into DIR"};
}

std::vector<std::string> write_previews(const std::string& dir, const Mesh& mesh, const Volume& volume) {
  std::vector<std::string> paths;
  if (!mesh.has_volume_elements()) return paths;
  static const char* const kNames[3] = {"slice_x.png", "slice_y.png", "slice_z.png"};
  for (int axis = 0; axis < 3; ++axis) {
    const std::string path = (std::filesystem::path(dir) / kNames[axis]).string();
    const SliceScene scene = make_slice_scene(mesh, &volume, axis, centre_plane(mesh, &volume, axis), SliceColour::region);
    write_slice_picture(path, scene);
    paths.push_back(path);
  }
  return paths;
}

}  // namespace ivmesh::cli
