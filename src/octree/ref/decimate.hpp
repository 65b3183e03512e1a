// decimate: the sample view of the next octree level, as error_eq5 reads it on the device. Twin of
// shaders/decimate.comp. View v of an m-sample axis holds sample min(2v, m−1) of the finer view
// (m/2 + 1 samples), so from the volume (level 1's view) view l holds the volume sample at
// min(v·2^(l−1), n−1): the lattice points of a level-l cell's 27 samples, 3 planes per cell. The
// CPU path reads those points from the volume directly (ref::error_eq5); the device path needs
// the views because a top-level cell of a big volume spans more sample planes than one
// storage-buffer window holds. A copy without arithmetic: both give the same floats.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace ivmesh::ref {

inline int64_t decimated_samples(int64_t m) { return m / 2 + 1; }

// `in` is an m[0]·m[1]·m[2] view (x fastest); returns the next view, its dims in `out_dims`.
std::vector<float> decimate(std::span<const float> in, const std::array<int64_t, 3>& m,
                            std::array<int64_t, 3>& out_dims);

}  // namespace ivmesh::ref
