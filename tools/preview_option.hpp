// --preview DIR for `mesh`: three orthogonal slice pictures (src/pictures) through the volume's
// middle voxel planes, coloured by region, as DIR/slice_x.png, slice_y.png and slice_z.png.
#pragma once
#include <string>
#include <vector>

#include "cli.hpp"
#include "core/mesh.hpp"
#include "core/volume.hpp"

namespace ivmesh::cli {

OptionSpec preview_option_spec();
// `mesh` in physical coordinates (as written); returns the paths written (none for a surface mesh).
std::vector<std::string> write_previews(const std::string& dir, const Mesh& mesh, const Volume& volume);

}  // namespace ivmesh::cli
