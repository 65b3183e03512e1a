// What is meshed (DESIGN §1 "Inside"): a sample is in when α1 ≤ F ≤ α2 (ties count as in).
// interior --iso A: [A, +∞) (with --below: (−∞, A]); interval --iso A --iso2 B: [A, B];
// exterior: the complement of interior inside an outer boundary (sphere or the volume's box);
// surface: the dual contour of F = A only; labels: an integer image, one region per nonzero label
// (extract/labels/), with no isovalue.
// Every point of the (padded) lattice gets a state: in, or out through the boundary it lies behind,
// numbered as the boundary tags: 1 (F = α1), 2 (F = α2), 3 (outer sphere/box), 4 (volume edge).
#pragma once
#include <cstdint>
#include <string>

#include "core/vec3.hpp"
#include "core/volume.hpp"

namespace ivmesh {

enum class MeshMode { interior, exterior, interval, surface, labels };
enum class OuterKind { sphere, box };

enum PointState : uint8_t { st_in = 0, st_out1 = 1, st_out2 = 2, st_outer = 3, st_void = 4 };

struct RegionSpec {
  MeshMode mode = MeshMode::interior;
  double iso1 = 0, iso2 = 0;  // iso2 only in interval mode
  bool below = false;         // interior/exterior/surface: in is F ≤ A instead of F ≥ A
  OuterKind outer = OuterKind::sphere;
  double sphere_radius = 0;   // physical units; 0: just inside the volume
};

// Checks the spec against the volume (isovalues inside the data range, iso2 > iso), filling defaults.
// Throws usage Error with a clear message.
RegionSpec validate_region(RegionSpec spec, const Volume& volume);

std::string to_string(MeshMode m);

}  // namespace ivmesh
