// The integer lattice all cells and points live on. One voxel is kVoxel = 2^kDepth lattice units,
// so cells can be subdivided up to kDepth levels below the voxel (paper §4.1 and §5). The lattice
// covers the volume plus one pad sample on every side: lattice X = (i + 1)·kVoxel for sample i.
// Internally a cell's `level` is log2 of its size in lattice units (voxel = kDepth, finest = 0);
// DESIGN's octree level is `level − kDepth` (0 at the voxel, negative below it).
#pragma once
#include <cstdint>

#include "core/vec3.hpp"

namespace ivmesh {

constexpr int kDepth = 5;
constexpr int32_t kVoxel = 1 << kDepth;
constexpr int64_t kMaxLatticeCoord = (int64_t(1) << 20) - 1;  // doubled coords must fit 21 bits

struct LPoint {
  int32_t x, y, z;
  int32_t operator[](int a) const { return a == 0 ? x : (a == 1 ? y : z); }
  int32_t& operator[](int a) { return a == 0 ? x : (a == 1 ? y : z); }
  bool operator==(const LPoint& o) const { return x == o.x && y == o.y && z == o.z; }
};

struct Leaf {
  int32_t x = 0, y = 0, z = 0;  // lowest corner, lattice units
  int32_t level = -1;           // size = 1 << level; −1: none
  int32_t size() const { return 1 << level; }
  bool valid() const { return level >= 0; }
  LPoint corner() const { return {x, y, z}; }
  bool operator==(const Leaf& o) const { return x == o.x && y == o.y && z == o.z && level == o.level; }
  bool operator!=(const Leaf& o) const { return !(*this == o); }
};

inline uint64_t pack21(int64_t a, int64_t b, int64_t c) {
  return uint64_t(a) | (uint64_t(b) << 21) | (uint64_t(c) << 42);
}
inline uint64_t point_key(const LPoint& p) { return pack21(p.x, p.y, p.z); }
// A leaf is keyed by its doubled centre: unique, since the doubled centre's lowest set bit gives
// the level.
inline uint64_t leaf_key(const Leaf& l) {
  const int64_t s = l.size();
  return pack21(2 * int64_t(l.x) + s, 2 * int64_t(l.y) + s, 2 * int64_t(l.z) + s);
}
inline Vec3 lattice_to_index(const LPoint& p) {
  return {double(p.x) / kVoxel - 1.0, double(p.y) / kVoxel - 1.0, double(p.z) / kVoxel - 1.0};
}
inline Vec3 lattice_to_index(double x, double y, double z) {
  return {x / kVoxel - 1.0, y / kVoxel - 1.0, z / kVoxel - 1.0};
}

}  // namespace ivmesh
