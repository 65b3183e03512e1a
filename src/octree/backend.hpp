// The octree's classify and scan kernels as the rest of the library calls them (DESIGN §2–3), on
// the backend a BackendChoice names (device/backend.hpp: cpu runs the reference twins in
// src/octree/ref/, split over slabs for all cores; vulkan the compute shaders; auto a hardware GPU
// when there is one, else the CPU path). Both backends give identical arrays.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/volume.hpp"
#include "device/backend.hpp"
#include "octree/ref/classify.hpp"

namespace ivmesh {

struct ClassifyResult {
  std::array<int64_t, 3> cells{0, 0, 0};  // (nx−1, ny−1, nz−1)
  std::vector<uint8_t> code1, code2;      // code2 empty unless interval mode
  std::vector<float> fmin, fmax;
  std::vector<uint32_t> active;           // indices of the active cells, increasing
};

// classify + scan + compact over the whole volume (see ref/classify.hpp for the definitions).
// Volumes of more than 2^32−1 cells are refused (a resource Error): indices are uint32.
ClassifyResult run_classify(const Volume& volume, const ref::ClassifyParams& params, BackendChoice& choice);

// Exclusive scan (mod 2^32) of `in` into `out` (resized); returns the total.
uint32_t run_scan(std::span<const uint32_t> in, std::vector<uint32_t>& out, BackendChoice& choice);

}  // namespace ivmesh
