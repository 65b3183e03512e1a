// The octree build, error and QEF (DESIGN §3–4), on either backend: classify the voxel cells, list
// the active ones in Morton order (level 0), compute their Hermite data, QEF sums and minimisers,
// then reduce level by level to the root, with the paper's Eq. 5 error and the minimiser of every
// cell. All arrays are flat SoA over the cells of one level, sorted by Morton key; both backends
// produce them bit for bit equal (the device kernels and their CPU twins in src/octree/ref/).
//
// Levels: l = 0 is the voxel cell; a level-l cell covers 2^l voxels per axis; the last level is the
// root (one cell, key 0). Only active cells (some surface crosses them) are listed: a parent is
// active exactly when one of its children is, since siblings share the parent's centre.
//
// The device path keeps each array (the volume, every per-cell and per-slot array) in one device
// allocation and dispatches each kernel over chunks whose bindings fit one storage-buffer window
// (octree_device.cpp), so inputs beyond maxStorageBufferRange run; an array beyond the largest
// allocation, or a window too small for one cell's sample planes, is a device Error (and with
// --backend auto the CPU path).
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/volume.hpp"
#include "octree/backend.hpp"
#include "octree/ref/hermite.hpp"

namespace ivmesh {

struct OctreeLevel {
  int level = 0;
  std::vector<uint32_t> key;              // Morton code of (i, j, k) >> level, increasing
  std::vector<uint32_t> code1, code2;     // corner sign bits per surface (code2: interval mode, else 0)
  std::vector<uint32_t> mid1, mid2, safe; // level ≥ 1: 27-point signs, Ju's test bits (reduce_level.hpp)
  std::vector<float> fmin, fmax;
  std::vector<double> qef;                // ref::kQefStride per cell (qef_leaf.hpp)
  std::vector<double> err;                // monotone Eq. 5 error E* (0 at level 0), voxels
  std::vector<double> x, y, z;            // minimiser, relative to the cell's corner, voxels
};

// Level-0 Hermite data: per cell its edge count and first slot; per slot position and normal.
struct OctreeHermite {
  std::vector<uint32_t> ecount, eoff;
  std::vector<double> px, py, pz, qx, qy, qz;
};

struct OctreeRequest {
  ref::FieldParams field;
  bool all_levels = true;      // false: level 0 only (what the mesher needs)
  bool keep_classify = false;  // fill OctreeResult::classify on the CPU path too (the device path always does)
  // false: the Hermite slots go once level 0's sums are made, and level 0's sums, bounds and error
  // once level 1 is reduced (key, codes and minimisers stay): what the mesher keeps, and the CPU
  // path's peak then holds neither the slots nor level 0's sums beside the levels above.
  bool keep_scratch = true;
};

struct OctreeResult {
  std::array<int64_t, 3> cells{0, 0, 0};
  ClassifyResult classify;  // dense per voxel cell (row-major), as run_classify; see keep_classify
  OctreeHermite hermite;
  std::vector<OctreeLevel> levels;
  std::map<std::string, double> host_ms;  // host clock per stage: classify, level0, levels
};

// Throws Error{resource} for volumes with more than 1024 cells along an axis (10-bit Morton keys).
OctreeResult run_octree(const Volume& volume, const OctreeRequest& request, BackendChoice& choice);

}  // namespace ivmesh
