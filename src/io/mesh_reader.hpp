// Mesh readers behind `ivmesh check` and `ivmesh convert`: .vtu (as ivmesh writes it: appended raw
// or base64, optionally zlib-compressed), .msh (Gmsh 4.1 ASCII), .mesh (MEDIT ASCII). Faults are
// input Errors naming the file.
#pragma once
#include <string>

#include "core/mesh.hpp"

namespace ivmesh {

Mesh read_mesh(const std::string& path);

}  // namespace ivmesh
