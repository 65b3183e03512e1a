// The quality figures of a report (quality_before / quality_after, DESIGN §5), measured on a mesh in
// voxel index space as it will be written (through the volume's physical transform): per metric
// {min, max, mean, count} with the checker's names (edge_ratio, joe_liu, dihedral_deg, radius_ratio,
// scaled_jacobian), tets_below_deg {"5", "10", "15"} (tets whose smallest dihedral angle is below),
// and worst: the tets with the smallest dihedral angles (hexes: the lowest scaled Jacobians), each
// {element, centroid (physical), value, and the element's other figures}; for tets, histograms
// {dihedral_deg: each tet's smallest and largest angle, 36 bins over 0..180; joe_liu: 20 bins over
// 0..1}, each {lo, hi, counts, below, above} (quality/plots.hpp draws them). Deterministic: fixed
// chunks merged in order, ties broken by element index.
#pragma once
#include <nlohmann/json.hpp>

#include "core/mesh.hpp"
#include "core/volume.hpp"

namespace ivmesh {

nlohmann::json quality_summary(const Mesh& index_mesh, const Volume& volume, size_t worst = 10);

}  // namespace ivmesh
