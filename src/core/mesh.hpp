// The mesh (DESIGN §1): SoA vertex coordinates, one flat connectivity array per element type,
// per-element region ids and boundary faces with a tag each.
// Orientation: every tet has det(b−a, c−a, d−a) > 0; hexes use VTK_HEXAHEDRON order; boundary
// faces point outward from the meshed region.
// Boundary tags: 1 surface F = α1, 2 surface F = α2, 3 outer boundary (exterior mode), 4 volume edge.
// Labels mode (multi-material, DESIGN §4 "Labels"): tet_region is the tet's label; every interface
// triangle (between two labels, or a label and the outside 0) has its label pair in tri_labels
// (A < B) and, as tri_tag, the pair's interface number: 1, 2, ... in (A, B) order, so writers that
// know tags only still separate the interfaces. An interface triangle (A, B) points from A's side
// toward B's, i.e. out of A, the smaller label; a (0, B) triangle points out of B into the outside,
// so the union's boundary points outward as above. Writers: MSH groups label_N / interface_A_B,
// VTU cell data label_a / label_b, Abaqus ELSET label_N and *SURFACE interface_A_B, MEDIT
// references (+ "# ivmesh interface N labels A B" comments); see each writer's header.
// A surface mesh (element tri/quad) keeps its faces in tris/quads with no volume elements.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ivmesh {

struct Volume;

enum BoundaryTag : int32_t { tag_iso1 = 1, tag_iso2 = 2, tag_outer = 3, tag_volume_edge = 4 };

struct Mesh {
  std::vector<double> x, y, z;
  std::vector<uint32_t> tets;    // 4 per element
  std::vector<uint32_t> hexes;   // 8 per element, VTK_HEXAHEDRON order
  std::vector<uint32_t> tris;    // 3 per face, outward
  std::vector<uint32_t> quads;   // 4 per face, outward
  std::vector<int32_t> tet_region, hex_region;  // one per element
  std::vector<int32_t> tri_tag, quad_tag;       // one per face
  std::vector<int32_t> tri_labels;              // labels mode: 2 per triangle (A < B); else empty

  size_t num_vertices() const { return x.size(); }
  size_t num_tets() const { return tets.size() / 4; }
  size_t num_hexes() const { return hexes.size() / 8; }
  size_t num_tris() const { return tris.size() / 3; }
  size_t num_quads() const { return quads.size() / 4; }
  bool has_volume_elements() const { return !tets.empty() || !hexes.empty(); }
  bool has_label_pairs() const { return !tri_labels.empty(); }

  uint32_t add_vertex(double px, double py, double pz) {
    x.push_back(px);
    y.push_back(py);
    z.push_back(pz);
    return uint32_t(x.size() - 1);
  }
};

// Maps vertex coordinates from voxel index space to physical space. When the map mirrors
// (negative determinant) the element orders are fixed so orientation stays positive/outward.
void apply_physical_transform(Mesh& mesh, const Volume& volume);
// The inverse: physical coordinates back to voxel index space (for improving a mesh read from a
// file). Throws an input Error when the volume's direction·spacing matrix is singular.
void apply_index_transform(Mesh& mesh, const Volume& volume);

}  // namespace ivmesh
