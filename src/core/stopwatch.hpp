// Milliseconds since a steady-clock time point, and the process's CPU time: the stage timings of
// reports and bench (CPU time is what the wall time is on a busy machine).
#pragma once
#include <chrono>
#include <ctime>

namespace ivmesh {

inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The process's CPU time so far (all threads), ms.
inline double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

}  // namespace ivmesh
