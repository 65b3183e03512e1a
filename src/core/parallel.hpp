// Deterministic parallel-for over slabs: [0, n) is cut into one contiguous slab per thread, and
// each slab's results are kept separately by the caller and merged in slab order, so output never
// depends on scheduling or thread count.
#pragma once
#include <cstddef>
#include <functional>

namespace ivmesh {

// Threads to use: IVMESH_THREADS if set (≥ 1), else the hardware concurrency.
int thread_count();

// Calls body(slab, begin, end) for `slabs` contiguous slabs of [0, n), in parallel.
void parallel_slabs(size_t n, int slabs, const std::function<void(int, size_t, size_t)>& body);

}  // namespace ivmesh
