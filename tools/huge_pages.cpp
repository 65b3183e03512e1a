// Every large C++ allocation of the ivmesh program is backed by transparent huge pages.
//
// Touching fresh memory costs a page fault per 4 KiB page, which on virtual machines is far dearer
// than writing the page (on the 2-core CI machine, first-touching 1 GiB took 4.8 s with 4 KiB pages
// and 0.1 s with 2 MiB ones). The library advises huge pages for the big arrays of its hot stages
// (core/memory.hpp: reserve_huge and friends), but the readers, the checker, untangle and many
// temporaries allocate plain vectors. So the program's operator new advises (advise_huge_pages) the
// 2 MiB-aligned inside of each block of 4 MiB or more before anything touches it. Memory use does
// not change (the blocks are dense arrays), results never depend on it, and where THP is `never` or
// `always` the advice is a no-op. Left out under AddressSanitizer, which has its own operator new.
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <new>

#include "core/memory.hpp"
#include "huge_pages.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define IVMESH_OWN_NEW 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define IVMESH_OWN_NEW 0
#endif
#endif
#ifndef IVMESH_OWN_NEW
#define IVMESH_OWN_NEW 1
#endif

#if IVMESH_OWN_NEW
namespace {

void* allocate(std::size_t n) {
  for (;;) {
    if (void* p = std::malloc(n ? n : 1)) {
      if (n >= ivmesh::kHugeAdviceMinBytes) ivmesh::advise_huge_pages(p, n);
      return p;
    }
    const std::new_handler h = std::get_new_handler();
    if (!h) throw std::bad_alloc();
    h();
  }
}

void* allocate_nothrow(std::size_t n) noexcept {
  try {
    return allocate(n);
  } catch (...) {
    return nullptr;
  }
}

}  // namespace

// The replaceable forms without alignment; the aligned ones stay libstdc++'s (aligned_alloc/free).
void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return allocate_nothrow(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return allocate_nothrow(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#endif

std::string ivmesh::cli::transparent_hugepage_mode() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  if (!std::getline(f, line)) return "unknown";
  const size_t a = line.find('['), b = line.find(']');
  return a != std::string::npos && b != std::string::npos && b > a ? line.substr(a + 1, b - a - 1) : "unknown";
}

bool ivmesh::cli::huge_page_advice() { return IVMESH_OWN_NEW != 0; }
