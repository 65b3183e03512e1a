// What the kernel does with the huge-page advice of huge_pages.cpp, for `ivmesh bench` to report
// beside its timings (a machine with THP `never` first-touches big arrays much more slowly).
#pragma once
#include <string>

namespace ivmesh::cli {

// The selected mode of /sys/kernel/mm/transparent_hugepage/enabled (always, madvise, never), or
// "unknown" where the file is missing.
std::string transparent_hugepage_mode();
// Whether this build's operator new advises huge pages (not under AddressSanitizer).
bool huge_page_advice();

}  // namespace ivmesh::cli
