#include "octree/point_states.hpp"

#include <algorithm>
#include <cmath>

namespace ivmesh {

void PointStates::set(const LPoint& p, uint8_t state) {
  if (overrides_.find(point_key(p)) == ~0u) points_.push_back(p);
  overrides_.set(point_key(p), state);
}

bool PointStates::flip_candidate(const LPoint& p, bool allow_moved, double& distance, uint8_t& flipped) const {
  if (!allow_moved && overridden(p)) return false;
  const uint8_t s = state(p);
  if (s == st_void || s == st_outer) return false;
  const RegionSpec& spec = s_->region();
  const double f = s_->value(p);
  const double d1 = std::abs(f - spec.iso1);
  const double d2 = spec.mode == MeshMode::interval ? std::abs(f - spec.iso2) : 1e300;
  if (s == st_in) {
    distance = std::min(d1, d2);
    flipped = d1 <= d2 ? st_out1 : st_out2;
  } else {
    distance = s == st_out1 ? d1 : d2;
    flipped = st_in;
  }
  return true;
}

}  // namespace ivmesh
