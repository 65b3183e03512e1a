// Allocation helpers for the big flat arrays of a stage (DESIGN §6: allocate per stage, not per
// element). Touching fresh memory costs a page fault per 4 KiB page, which on virtual machines is
// far slower than writing the page; asking the kernel for transparent huge pages on a fresh
// reservation cuts those faults 512-fold. The advice is a hint: results never depend on it.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ivmesh {

// The process's peak resident memory so far (VmHWM), in bytes; 0 where the system does not say.
uint64_t peak_rss_bytes();

// Advises huge pages for the 2 MiB-aligned part of [p, p + bytes) (Linux; elsewhere a no-op).
void advise_huge_pages(void* p, size_t bytes);

// The smallest fresh block worth the advice (smaller ones are mostly reused heap memory).
inline constexpr size_t kHugeAdviceMinBytes = size_t(4) << 20;

// Reserves room for n elements and, when that allocated fresh memory of at least 4 MiB, advises
// huge pages for it before anything touches it.
template <class T>
void reserve_huge(std::vector<T>& v, size_t n) {
  if (v.capacity() >= n) return;
  v.reserve(n);
  if (n * sizeof(T) >= kHugeAdviceMinBytes) advise_huge_pages(v.data() + v.size(), (v.capacity() - v.size()) * sizeof(T));
}

// Room for `extra` more elements: on a shortfall the vector grows by at least half (advised as
// above), so appending in a loop stays amortised linear.
template <class T>
void grow_huge(std::vector<T>& v, size_t extra) {
  if (v.size() + extra <= v.capacity()) return;
  const size_t want = v.size() + extra, more = v.capacity() + v.capacity() / 2;
  reserve_huge(v, want > more ? want : more);
}

// resize(n) of a vector that is about to be overwritten, with the reservation advised as above.
template <class T>
void resize_huge(std::vector<T>& v, size_t n) {
  reserve_huge(v, n);
  v.resize(n);
}

}  // namespace ivmesh
