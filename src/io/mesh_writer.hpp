// Mesh writers, chosen by extension: .vtu (VTK XML, binary appended/base64, tags as cell data),
// .msh (Gmsh 4.1 ASCII, physical groups), .mesh (MEDIT, references), .inp (Abaqus),
// .off/.stl/.ply/.obj (surfaces). Atomic: temporary file in the same folder, renamed when complete.
#pragma once
#include <string>

#include "core/mesh.hpp"

namespace ivmesh {

struct MeshWriteOptions {
  bool vtu_base64 = false;  // VTU: inline base64 instead of raw appended data
};

void write_mesh(const std::string& path, const Mesh& mesh, const MeshWriteOptions& options = {});

}  // namespace ivmesh
