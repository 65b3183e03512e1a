// The independent mesh checker (DESIGN §5; the JSON fields there are a contract). Runs on any
// in-memory Mesh; shares no code with the extractors it validates (only core/ and the metrics).
//
// check_mesh returns one JSON object:
//   valid                 bool: every criterion below holds (see `problems` for the failing ones)
//   problems              [string]: names of the failed criteria (empty when valid)
//   counts                {vertices, tets, hexes, triangles, quads}: the mesh's arrays as given
//   inverted              tets with signed volume < −1e-12·L³ (L = the tet's longest edge); hexes
//                         with a corner whose scaled Jacobian is ≤ 1e-12 (i.e. ≤ 0)
//   zero_volume           tets with |V| ≤ 1e-12·L³; hexes with |V| ≤ 1e-12·L³ (a flat hex is
//                         also counted as inverted)
//   nonconforming_faces   faces shared by 3+ elements (counted once per face), interior faces whose
//                         two elements lie on the same side, and hex quads matched (on either
//                         diagonal) by tet triangles; breakdown in `nonconforming_detail`
//   duplicate_elements    extra copies of an element with the same vertex set (for a surface-only
//                         mesh: of a face)
//   unused_vertices       vertices used by no volume element (surface-only: by no face); invalid
//   nonfinite_vertices    vertices with a NaN/inf coordinate; invalid
//   hanging_nodes         distinct vertices inside an edge or face of an element they are not a
//                         vertex of (see check/hanging.cpp for the method and the tolerance)
//   boundary              computed from the volume elements (faces used once), not the stored arrays:
//     closed, manifold (no edge in 3+ faces, one fan/cycle of faces around each vertex; an open
//     edge alone is not a manifold fault but makes `closed` false), oriented, faces, open_edges,
//     nonmanifold_edges, nonmanifold_vertices, misoriented_edges, folds (adjacent faces folded onto
//     each other: a coplanar zero-thickness pocket, e.g. a square face split on different diagonals
//     by its two cells), components [{tag, tags?, faces, vertices, edges, euler, closed, genus}]
//     ordered by faces (descending); faces counts polygons (a quad is one face); genus is
//     (2 − euler)/2 for closed components, null for open ones; tag is the most common stored tag
//     (null when no stored face matches), `tags` lists all when they are mixed;
//     stored_faces, stored_faces_match (null when the mesh stores no boundary faces),
//     stored_faces_unmatched, computed_faces_unstored, stored_faces_flipped
//   volume                sum of signed tet volumes plus exact trilinear hex volumes; for a
//                         surface-only mesh the volume its faces enclose
//   quality               {edge_ratio, joe_liu, dihedral_deg, radius_ratio, scaled_jacobian,
//                         min_dihedral_deg, max_dihedral_deg}: each {min, max, mean, count} (nulls
//                         when no element has the metric). edge_ratio covers tets and hexes;
//                         scaled_jacobian hexes; the others tets. dihedral_deg: min = smallest
//                         angle, max = largest, mean = mean of the per-tet smallest angle.
//   histograms            {name: {lo, hi, counts[], below, above}} fixed bins per metric
//   examples              {criterion: [up to 10 element / vertex ids]}; hexes are numbered after
//                         tets (surface-only: quads after triangles)
//   iso_distance_vox      with a volume and iso1: {max, mean, count, flat, unbracketed,
//                         first_order_max, first_order_mean}: over boundary vertices on tag-1 (α1)
//                         or tag-2 (α2) faces, with v mapped back to index space by the inverse of
//                         origin + direction·diag(spacing)·idx, F the trilinear interpolant and ∇F
//                         its exact gradient in index units (interpolant_gradient_index). max/mean:
//                         the distance to the nearest point of F = α found along the line v ± t∇F
//                         and, when that is over ¼ voxel, on the edges of an 8³ sub-lattice of the
//                         cells within reach (an upper bound on the true distance, within about
//                         0.22 voxel of it; beyond the outer samples F is the clamped field);
//                         first_order_*: |F(v) − α| / |∇F(v)|, also used for the `unbracketed`
//                         vertices with no crossing found within 8 voxels. Vertices with no
//                         tagged face and no tag-3/4 face use the nearer of the given isovalues;
//                         `flat` counts vertices with ∇F = 0 (left out).
//   regions               only for a mesh with label pairs (Mesh::tri_labels) or more than one tet
//                         region value: [{label, tets, volume, boundary: {closed, manifold,
//                         oriented, faces, components: [{faces, euler, closed, genus}]}}] by label;
//                         a region's boundary is the faces of its tets used once among its own tets
//                         (outward from it), with `closed`, `manifold`, components and genus as in
//                         `boundary`; volume is the sum of its tets' signed volumes. For a surface-
//                         only mesh with label pairs, region L's boundary is the triangles whose
//                         pair holds L (turned to point out of L), tets 0 and volume what they
//                         enclose.
//   interfaces            with regions: [{labels: [A, B], faces, area}] sorted by (A, B), computed
//                         from tet adjacency: a face shared by tets of regions A < B is interface
//                         (A, B), a face used once overall (region, 0); surface-only: the stored
//                         triangles by their pairs
//   interface_check       with regions: {cracked_faces, stored_faces_match (null without label
//                         pairs), stored_faces, stored_faces_unmatched, stored_faces_mislabelled,
//                         computed_faces_unstored, stored_faces_flipped}. cracked_faces: faces of
//                         the union's boundary lying on another one (the same three vertex positions,
//                         compared exactly) without sharing its vertices, i.e. two regions meshed
//                         apart along an interface (a partial crack also shows as a non-manifold or
//                         open union boundary, hanging nodes); the stored triangles are matched to
//                         the computed interfaces by vertex set, then label pair (mislabelled), then
//                         orientation (out of A, out of B for (0, B) pairs: flipped)
// valid additionally requires: a non-empty mesh, no folds, an oriented boundary and, when the mesh
// stores boundary faces, that they match the computed boundary and point the same way; in labels
// mode only the stored (0, B) triangles are boundary faces, and the criteria interface_cracks (no
// cracked faces), interface_faces_mismatch and interface_faces_flipped (stored label-pair triangles
// equal the computed interfaces) join. A surface-only mesh with label pairs (the interfaces alone)
// is non-manifold where three labels meet, so there region_boundary_open / _nonmanifold /
// _misoriented (every region's surface closed, manifold, oriented) replace boundary_open /
// _nonmanifold / _misoriented.
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/mesh.hpp"
#include "core/volume.hpp"

namespace ivmesh {

struct CheckOptions {
  const Volume* volume = nullptr;  // with isovalues: report boundary vertices' iso distance
  std::optional<double> iso1, iso2;
  // Called between the checks, from the calling thread, with the share done (core/progress.hpp).
  std::function<void(double)> progress;
  // Mesh coordinates are physical (as written); the checker maps them back to index space with the
  // volume's transform for iso distances.
};

// Runs every check; the returned JSON holds DESIGN §5's fields (valid, counts, inverted, ...).
// Throws an input Error when an element references a vertex that does not exist.
nlohmann::json check_mesh(const Mesh& mesh, const CheckOptions& options = {});

// A short human-readable report of check_mesh's result.
std::string format_check_report(const nlohmann::json& report);

}  // namespace ivmesh
