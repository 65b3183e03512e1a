// The field on the lattice: point states (in, or out behind boundary 1..4) and Hermite data
// (crossing point and unit normal) on edges with one end in (DESIGN §4 "Hermite data").
// Inside a voxel F is trilinear; within half a voxel outside the volume it is F at the nearest point
// of the volume (clamped), and beyond that the "void": so an object cut by the volume's edge is
// closed by a flat cap on the image's extent (half a voxel beyond the last sample plane).
#pragma once
#include <cstdint>
#include <vector>

#include "core/hash_map.hpp"
#include "core/vec3.hpp"
#include "core/volume.hpp"
#include "core/region.hpp"
#include "octree/lattice.hpp"

namespace ivmesh {

struct Hermite {
  Vec3 pos;     // index space
  Vec3 normal;  // unit, in spacing-scaled index coordinates (the QEF works there)
  int tag;      // boundary tag of the surface crossed
};

class FieldSampler {
 public:
  FieldSampler(const Volume& volume, const RegionSpec& region);

  const Volume& volume() const { return vol_; }
  const RegionSpec& region() const { return spec_; }
  // Extended grid: dims + 2 samples per axis (one pad sample each side).
  int64_t ext(int a) const { return vol_.dims[a] + 2; }

  // The field's state at p (later stages' decisions are a PointStates overlay on these).
  uint8_t state(const LPoint& p) const;
  // States of the extended samples (x fastest, ext(0)·ext(1)·ext(2)).
  const uint8_t* sample_states() const { return sample_state_.data(); }
  double value(const LPoint& p) const;  // clamped trilinear F
  // Hermite data on the edge from `in` (state in) to `out`, whose state (tag) is `out_state`.
  Hermite crossing(const LPoint& in, const LPoint& out, uint8_t out_state) const;
  uint8_t state_of_value(double f) const;

 private:
  uint8_t state_at_index(Vec3 p) const;
  bool outside_sphere(Vec3 p) const;
  bool sample_edge(const LPoint& in, const LPoint& out) const;  // both ends real samples
  Vec3 edge_gradient(Vec3 a, Vec3 b, int axis, double t, double fa, double fb) const;
  const Volume& vol_;
  RegionSpec spec_;
  Vec3 centre_;          // sphere centre, index space
  uint8_t void_state_;   // st_void, or st_outer for exterior --outer box
  std::vector<uint8_t> sample_state_;  // states of the extended samples (x fastest)
};

}  // namespace ivmesh
