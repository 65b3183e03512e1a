#include "core/parallel.hpp"

#include <atomic>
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

void parallel_tasks(size_t tasks, int threads, const std::function<void(int, size_t)>& body) {
  if (threads < 1) threads = 1;
  if (size_t(threads) > tasks) threads = int(tasks);
  if (threads <= 1) {
    for (size_t t = 0; t < tasks; ++t) body(0, t);
    return;
  }
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::exception_ptr> errors(static_cast<size_t>(threads));
  auto run = [&](int id) {
    try {
      for (size_t t; !failed.load(std::memory_order_relaxed) && (t = next.fetch_add(1)) < tasks;) body(id, t);
    } catch (...) {
      errors[size_t(id)] = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> pool;
  for (int id = 1; id < threads; ++id) pool.emplace_back(run, id);
  run(0);
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace ivmesh
