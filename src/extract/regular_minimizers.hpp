// The QEF minimisers of the voxel cells, computed by the octree backend (level 0 of run_octree:
// hermite → qef_leaf → qef_solve) on the CPU or a Vulkan device, for DualContext to place at the
// regular voxel cells instead of solving them itself. Both backends give the same bits, so the
// mesh does not depend on the backend; the CPU default runs the same twins for the same reason.
//
// Covered: interior and surface mode with F ≥ iso, and interval mode (the modes whose in-state is
// the classify codes). Other modes (--below, exterior) get an empty table and DualContext solves
// every cell itself. DualContext uses an entry only when the cell's in-mask equals the one the
// kernels saw (so tie-break overrides and the volume's padding keep their own computation).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/volume.hpp"
#include "core/region.hpp"
#include "device/backend.hpp"
#include "octree/octree.hpp"

namespace ivmesh {

struct CellMinimizers {
  // Extended-grid cell index (DualContext::cell_index; volume cell (i,j,k) is (i+1, j+1, k+1) there),
  // increasing; its in-corner mask; the minimiser in index space.
  std::vector<uint64_t> cell;
  std::vector<uint8_t> mask;
  std::vector<double> x, y, z;

  // Index of `cell` in the table, or −1.
  int64_t find(uint64_t c) const;
};

// The octree for a region's surfaces: level 0 only, or all levels for leaf selection (every mode;
// --below runs as the interval [lowest, A], so its surface is the octree's surface 2).
struct RegionOctree {
  OctreeResult octree;
  bool ran = false;            // false: not covered (see above), nothing ran
  bool level0_usable = false;  // level 0's in-masks are the sampler's (the covered modes)
  bool interval = false;       // the octree's field is an interval
  int out1_surface = 1;        // the octree surface of the sampler's st_out1 crossings
};
RegionOctree region_octree(const Volume& volume, const RegionSpec& region, bool all_levels, BackendChoice& choice);
// Level 0's minimisers; empty when the region's mode is not covered (see above).
CellMinimizers level0_minimizers(const Volume& volume, const RegionOctree& octree);

}  // namespace ivmesh
