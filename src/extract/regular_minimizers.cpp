#include "extract/regular_minimizers.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

#include "core/parallel.hpp"
#include "octree/octree.hpp"
#include "octree/ref/morton.hpp"

namespace ivmesh {

int64_t CellMinimizers::find(uint64_t c) const {
  const auto it = std::lower_bound(cell.begin(), cell.end(), c);
  return it != cell.end() && *it == c ? int64_t(it - cell.begin()) : -1;
}

RegionOctree region_octree(const Volume& volume, const RegionSpec& region, bool all_levels, BackendChoice& choice) {
  RegionOctree r;
  const bool plain = (region.mode == MeshMode::interior || region.mode == MeshMode::surface ||
                      region.mode == MeshMode::interval) && !region.below;
  bool fits = volume.dims[0] >= 2 && volume.dims[1] >= 2 && volume.dims[2] >= 2;
  for (int a = 0; a < 3; ++a) fits = fits && volume.dims[a] - 1 <= int64_t(ref::kMortonMaxCells);  // 10-bit keys
  // The levels above the voxel serve every mode: F ≤ A is the interval [lowest, A] (surface 2), and
  // exterior's surface is interior's with the sides swapped (QEF, Eq. 5 and Ju's test do not
  // depend on which side is in). Level 0's minimisers only where the kernels' in-mask is the
  // sampler's (the plain modes).
  if (!fits || (!plain && !all_levels)) {  // nothing runs on any backend: DualContext solves every cell
    choice.used = Backend::cpu;
    choice.device_name = "cpu";
    if (choice.requested != Backend::cpu)
      choice.note = std::string(!fits ? "this volume's size" : "this mode (--below, exterior)") +
                    " is not covered by the octree kernels; every minimiser is solved on the CPU";
    return r;
  }
  OctreeRequest req;
  req.all_levels = all_levels;
  req.keep_scratch = false;  // the mesher reads level 0's key, codes and minimisers and the levels above
  if (region.below && region.mode != MeshMode::interval) {
    req.field.alpha1 = std::numeric_limits<float>::lowest();
    req.field.alpha2 = float(region.iso1);
    req.field.interval = true;
    r.out1_surface = 2;
  } else {
    req.field.alpha1 = float(region.iso1);
    req.field.alpha2 = float(region.iso2);
    req.field.interval = region.mode == MeshMode::interval;
  }
  for (int a = 0; a < 3; ++a) req.field.spacing[a] = volume.spacing[a];
  r.octree = run_octree(volume, req, choice);
  r.interval = req.field.interval;
  r.ran = true;
  r.level0_usable = plain;
  return r;
}

CellMinimizers level0_minimizers(const Volume& volume, const RegionOctree& o) {
  CellMinimizers m;
  if (!o.ran || !o.level0_usable) return m;
  const OctreeLevel& L = o.octree.levels.at(0);
  const size_t n = L.key.size();
  const uint64_t ex = uint64_t(volume.dims[0] + 1), ey = uint64_t(volume.dims[1] + 1);
  // Morton order → extended-grid row-major order.
  std::vector<uint64_t> cell(n);
  for (size_t c = 0; c < n; ++c) {
    uint32_t i, j, k;
    ref::morton_decode(L.key[c], i, j, k);
    cell[c] = (i + 1) + ex * ((j + 1) + ey * (k + 1));
  }
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return cell[a] < cell[b]; });
  m.cell.resize(n), m.mask.resize(n), m.x.resize(n), m.y.resize(n), m.z.resize(n);
  parallel_slabs(n, thread_count(), [&](int, size_t b, size_t e) {
    for (size_t q = b; q < e; ++q) {
      const uint32_t c = order[q];
      uint32_t i, j, k;
      ref::morton_decode(L.key[c], i, j, k);
      m.cell[q] = cell[c];
      m.mask[q] = uint8_t(ref::in_mask(L.code1[c], L.code2[c], o.interval));
      m.x[q] = double(i) + L.x[c];
      m.y[q] = double(j) + L.y[c];
      m.z[q] = double(k) + L.z[c];
    }
  });
  return m;
}

}  // namespace ivmesh
