// Milliseconds since a steady-clock time point: the stage timings of reports and bench.
#pragma once
#include <chrono>

namespace ivmesh {

inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace ivmesh
