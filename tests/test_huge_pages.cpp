// The program's operator new (tools/huge_pages.cpp): large blocks are usable and advised, the
// failure paths behave as the standard says, and the THP mode is read for `ivmesh bench`.
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "huge_pages.hpp"

using namespace ivmesh::cli;

namespace {

// The AnonHugePages of the mapping that holds p, in kB (−1 when /proc/self/smaps is unreadable).
// smaps has a header line "lo-hi perms ..." per mapping, then "Key: value" lines.
long huge_kb_of(const void* p) {
  std::ifstream f("/proc/self/smaps");
  if (!f) return -1;
  const auto at = reinterpret_cast<std::uintptr_t>(p);
  std::string line;
  bool in = false;
  while (std::getline(f, line)) {
    const std::string first = line.substr(0, line.find(' '));
    if (first.empty()) continue;
    if (first.back() != ':') {
      const size_t dash = first.find('-');
      if (dash == std::string::npos) continue;
      const auto lo = std::stoull(first.substr(0, dash), nullptr, 16);
      const auto hi = std::stoull(first.substr(dash + 1), nullptr, 16);
      in = lo <= at && at < hi;
    } else if (in && first == "AnonHugePages:") {
      return std::stol(line.substr(first.size()));
    }
  }
  return 0;
}

}  // namespace

TEST_CASE("huge pages: the THP mode is one the kernel names", "[huge_pages]") {
  const std::string m = transparent_hugepage_mode();
  CHECK((m == "always" || m == "madvise" || m == "never" || m == "unknown"));
}

TEST_CASE("huge pages: a 64 MiB block is writable end to end and, under madvise, huge-page backed",
          "[huge_pages]") {
  const size_t n = size_t(64) << 20;
  std::unique_ptr<char[]> block(new char[n]);
  std::memset(block.get(), 0x5a, n);
  CHECK(block[0] == 0x5a);
  CHECK(block[n - 1] == 0x5a);
  const long kb = huge_kb_of(block.get() + n / 2);  // the advised middle (the head is its own mapping)
  INFO("THP " << transparent_hugepage_mode() << ", advice " << huge_page_advice() << ", AnonHugePages " << kb << " kB");
  // The kernel may be short of free 2 MiB pages, so only their presence is asked for, and only where
  // the advice is what turns them on.
  if (huge_page_advice() && transparent_hugepage_mode() == "madvise" && kb >= 0) CHECK(kb > 0);
}

TEST_CASE("huge pages: impossible sizes throw bad_alloc, or give nullptr in the nothrow forms", "[huge_pages]") {
  // Under AddressSanitizer operator new is the sanitizer's, which aborts on such sizes by design.
  if (!huge_page_advice()) return;
  const size_t huge = std::numeric_limits<size_t>::max() / 2;
  CHECK_THROWS_AS(::operator new(huge), std::bad_alloc);
  CHECK(::operator new(huge, std::nothrow) == nullptr);
  CHECK(::operator new[](huge, std::nothrow) == nullptr);
  void* zero = ::operator new(0);  // a unique non-null pointer
  CHECK(zero != nullptr);
  ::operator delete(zero);
}
