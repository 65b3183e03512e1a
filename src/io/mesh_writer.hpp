// Mesh writers, chosen by extension: .vtu (VTK XML, binary appended/base64, tags as cell data),
// .msh (Gmsh 4.1 ASCII, physical groups), .mesh (MEDIT, references), .inp (Abaqus), .xdmf (XDMF 3 +
// a .h5 beside it, for dolfinx: cell tags `region`, facet tags `tag`; see mesh_xdmf.cpp),
// .off/.stl/.ply/.obj (surfaces). Atomic: temporary file in the same folder, renamed when complete.
//
// Element order in every format: tets, hexes, then boundary triangles and quads, each in Mesh order.
// VTU cell data: `region` (0 for faces), `tag` (0 for volume elements), `dim` (3 or 2), Int32.
// MSH: regions are 3D physical groups "region_N", tags 2D groups "iso1","iso2","outer",
// "volume_edge" (other values "tag_N"); element tags are the global element index + 1 so a reader
// can restore the order. MEDIT/Abaqus: region/tag as reference / ELSET (REGION<N>, ISO1, ISO2,
// OUTER, VOLUME_EDGE). Surface formats write only the faces (quads split into two triangles for
// STL) over the vertices they use, renumbered in their original order; ascii PLY carries a face
// `tag` (binary PLY does not, so that meshio reads it; see mesh_surface.cpp).
// Errors: resource Error naming the file when it cannot be written, input Error when the mesh cannot
// be expressed in the format (e.g. a surface format for a mesh without faces).
#pragma once
#include <string>

#include "core/mesh.hpp"

namespace ivmesh {

struct MeshWriteOptions {
  bool vtu_base64 = false;   // VTU: inline base64 (uncompressed) instead of raw appended data
  bool vtu_compress = true;  // VTU appended data: zlib blocks (vtkZLibDataCompressor)
  bool ply_ascii = false;   // PLY: ascii instead of binary_little_endian
};

void write_mesh(const std::string& path, const Mesh& mesh, const MeshWriteOptions& options = {});

// True when write_mesh knows the extension of `path`.
bool is_mesh_write_extension(const std::string& path);

}  // namespace ivmesh
