// Deterministic parallel loops. parallel_slabs cuts [0, n) into one contiguous slab per thread;
// parallel_tasks hands out fixed tasks 0..n−1 to whichever thread is free. Either way each slab's or
// task's results are kept separately by the caller and merged in slab/task order, so output never
// depends on scheduling or thread count.
#pragma once
#include <cstddef>
#include <functional>

namespace ivmesh {

// Threads to use: IVMESH_THREADS if set (≥ 1), else the hardware concurrency.
int thread_count();

// Calls body(slab, begin, end) for `slabs` contiguous slabs of [0, n), in parallel.
void parallel_slabs(size_t n, int slabs, const std::function<void(int, size_t, size_t)>& body);

// Calls body(thread, task) once for every task in [0, tasks), on `threads` threads (at most
// `tasks`); tasks are taken in increasing order by whichever thread is free. `thread` (0 ..
// threads−1) lets the body reuse per-thread scratch. The first exception is rethrown.
void parallel_tasks(size_t tasks, int threads, const std::function<void(int, size_t)>& body);

}  // namespace ivmesh
