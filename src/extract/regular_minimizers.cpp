#include "extract/regular_minimizers.hpp"

#include <algorithm>
#include <numeric>

#include "core/parallel.hpp"
#include "octree/octree.hpp"
#include "octree/ref/morton.hpp"

namespace ivmesh {

int64_t CellMinimizers::find(uint64_t c) const {
  const auto it = std::lower_bound(cell.begin(), cell.end(), c);
  return it != cell.end() && *it == c ? int64_t(it - cell.begin()) : -1;
}

CellMinimizers regular_minimizers(const Volume& volume, const RegionSpec& region, BackendChoice& choice) {
  CellMinimizers m;
  const bool covered = (region.mode == MeshMode::interior || region.mode == MeshMode::surface ||
                        region.mode == MeshMode::interval) && !region.below;
  bool fits = volume.dims[0] >= 2 && volume.dims[1] >= 2 && volume.dims[2] >= 2;
  for (int a = 0; a < 3; ++a) fits = fits && volume.dims[a] - 1 <= int64_t(ref::kMortonMaxCells);  // 10-bit keys
  if (!covered || !fits) {  // nothing runs on any backend: DualContext solves every cell
    choice.used = Backend::cpu;
    choice.device_name = "cpu";
    if (choice.requested != Backend::cpu)
      choice.note = std::string(!covered ? "this mode (--below, exterior)" : "this volume's size") +
                    " is not covered by the octree kernels; every minimiser is solved on the CPU";
    return m;
  }
  OctreeRequest req;
  req.all_levels = false;
  req.field.alpha1 = float(region.iso1);
  req.field.alpha2 = float(region.iso2);
  req.field.interval = region.mode == MeshMode::interval;
  for (int a = 0; a < 3; ++a) req.field.spacing[a] = volume.spacing[a];
  const OctreeResult r = run_octree(volume, req, choice);
  const OctreeLevel& L = r.levels.at(0);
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
    for (size_t o = b; o < e; ++o) {
      const uint32_t c = order[o];
      uint32_t i, j, k;
      ref::morton_decode(L.key[c], i, j, k);
      m.cell[o] = cell[c];
      m.mask[o] = uint8_t(ref::in_mask(L.code1[c], L.code2[c], req.field.interval));
      m.x[o] = double(i) + L.x[c];
      m.y[o] = double(j) + L.y[c];
      m.z[o] = double(k) + L.z[c];
    }
  });
  return m;
}

}  // namespace ivmesh
