// Point states as a stage output (DESIGN §1: nothing is changed behind a const&). FieldSampler
// gives every lattice point the state of the field; later stages decide some points otherwise:
// the leaf set's finest-level tie-break (a point moved across its isovalue) and the hexes'
// well-composed repair (out-samples turned in). Those decisions live here, as an overlay on the
// sampler, which a stage builds and returns and the next stages read (LeafSet::states()).
#pragma once
#include <cstdint>
#include <vector>

#include "core/hash_map.hpp"
#include "octree/lattice.hpp"
#include "octree/sampler.hpp"

namespace ivmesh {

class PointStates {
 public:
  explicit PointStates(const FieldSampler& sampler) : s_(&sampler) {}

  const FieldSampler& sampler() const { return *s_; }
  // The state of p: a probe, else an override, else the sampler's.
  uint8_t state(const LPoint& p) const {
    if (probing_ && p == probe_) return probe_state_;
    if (overrides_.size() != 0) {
      const uint32_t o = overrides_.find(point_key(p));
      if (o != ~0u) return uint8_t(o);
    }
    return s_->state(p);
  }
  // Decides p's state (the later decision wins; the point is listed once, at its first).
  void set(const LPoint& p, uint8_t state);
  bool overridden(const LPoint& p) const { return overrides_.size() != 0 && overrides_.find(point_key(p)) != ~0u; }
  // The overridden points in the order they were first set.
  const std::vector<LPoint>& points() const { return points_; }
  bool empty() const { return points_.empty(); }

  // A trial state for one point (to test a move before making it), cleared with clear_probe().
  void set_probe(const LPoint& p, uint8_t state) { probe_ = p, probe_state_ = state, probing_ = true; }
  void clear_probe() { probing_ = false; }
  // For a point behind an isosurface or in: |F − α| to the isovalue of the nearest surface and the
  // state across it (false for void and outer points, and for overridden ones unless allow_moved).
  bool flip_candidate(const LPoint& p, bool allow_moved, double& distance, uint8_t& flipped) const;

 private:
  const FieldSampler* s_;
  HashMap64 overrides_{4};
  std::vector<LPoint> points_;
  LPoint probe_{0, 0, 0};
  uint8_t probe_state_ = 0;
  bool probing_ = false;
};

}  // namespace ivmesh
