// Mesh readers behind `ivmesh check` and `ivmesh convert`: .vtu (as ivmesh writes it: appended raw
// or base64, optionally zlib-compressed), .msh (Gmsh 4.1 ASCII), .mesh (MEDIT ASCII). Faults are
// input Errors naming the file.
//
// Readers check every count against the file size before allocating and every connectivity index
// against the vertex count ("FILE: element N refers to vertex M, but there are only K vertices").
// VTU: cell types 10/12/5/9 (0-D and 1-D cells are skipped), cell data `region`/`tag` (or meshio's
// `gmsh:physical`/`medit:ref`) back into the Mesh fields; ascii, inline base64 and appended raw or
// base64 data; UInt32/UInt64 headers; vtkZLibDataCompressor. MSH 4.1 ASCII: tet/hex/tri/quad, other
// element types ignored; region/tag from the physical group (names "region_N", "iso1".., "tag_N" are
// decoded, else the physical tag), elements of a type ordered by element tag. MEDIT ASCII: vertices,
// tetrahedra, hexahedra, triangles, quadrilaterals with their references; other known sections are
// skipped.
#pragma once
#include <string>

#include "core/mesh.hpp"

namespace ivmesh {

Mesh read_mesh(const std::string& path);

// True when read_mesh knows the extension of `path`.
bool is_mesh_read_extension(const std::string& path);

}  // namespace ivmesh
