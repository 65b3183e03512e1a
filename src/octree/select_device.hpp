// The select_merge stage: leaf selection's bottom-up merge over the dense level grids, on the
// backend of BackendChoice (DESIGN §2–4). cpu runs the twin ref::select_level0 / ref::select_merge
// split over slabs; vulkan runs shaders/select_merge.comp (phase 0, then phase 1 per level, in
// chunks of output words whose windows fit one storage buffer); auto falls back to the CPU path
// on a device Error. Both give identical bytes (ref/select_merge.hpp).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "device/backend.hpp"
#include "octree/ref/select_merge.hpp"

namespace ivmesh {

// What the merge reads, prepared by the host (leaf_selection.cpp).
struct SelectMergeInput {
  ref::SelectParams params;
  std::span<const uint8_t> states;          // extended sample states, (nv+3) per axis
  int top = 0;                              // the levels are 0 … top
  std::vector<std::vector<uint8_t>> flags;  // [m ≥ 1]: one flags byte per level-m cell ([0] empty)
  std::vector<uint8_t> below_min;           // [m]: 2^m ≤ --min-size
};

// [m]: one byte per cell of level m's grid, m = 0 … top (ref/select_merge.hpp).
using SelectMasks = std::vector<std::vector<uint8_t>>;

SelectMasks run_select_merge(const SelectMergeInput& in, BackendChoice& choice);

}  // namespace ivmesh
