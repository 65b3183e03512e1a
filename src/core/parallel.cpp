#include "core/parallel.hpp"

#include <cstdlib>
#include <exception>
#include <thread>
#include <vector>

namespace ivmesh {

int thread_count() {
  if (const char* env = std::getenv("IVMESH_THREADS")) {
    const int n = std::atoi(env);
    if (n >= 1) return n;
  }
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : int(hw);
}

void parallel_slabs(size_t n, int slabs, const std::function<void(int, size_t, size_t)>& body) {
  if (slabs < 1) slabs = 1;
  if (slabs == 1 || n < 2) {
    body(0, 0, n);
    for (int s = 1; s < slabs; ++s) body(s, n, n);
    return;
  }
  std::vector<std::thread> threads;
  std::vector<std::exception_ptr> errors(static_cast<size_t>(slabs));
  for (int s = 0; s < slabs; ++s) {
    const size_t b = n * size_t(s) / size_t(slabs), e = n * size_t(s + 1) / size_t(slabs);
    threads.emplace_back([&, s, b, e] {
      try {
        body(s, b, e);
      } catch (...) {
        errors[size_t(s)] = std::current_exception();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace ivmesh
