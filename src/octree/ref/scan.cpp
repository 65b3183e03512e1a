#include "octree/ref/scan.hpp"

#include <vector>

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace ivmesh::ref {

uint32_t scan(std::span<const uint32_t> in, std::span<uint32_t> out, int slabs) {
  if (out.size() < in.size()) throw internal_error("ref::scan: output shorter than input");
  if (slabs < 1) slabs = 1;
  const size_t n = in.size();
  std::vector<uint32_t> sums(size_t(slabs) + 1, 0);
  parallel_slabs(n, slabs, [&](int s, size_t b, size_t e) {
    uint32_t t = 0;
    for (size_t i = b; i < e; ++i) t += in[i];
    sums[size_t(s) + 1] = t;
  });
  for (int s = 0; s < slabs; ++s) sums[size_t(s) + 1] += sums[size_t(s)];
  parallel_slabs(n, slabs, [&](int s, size_t b, size_t e) {
    uint32_t run = sums[size_t(s)];
    for (size_t i = b; i < e; ++i) {
      const uint32_t x = in[i];  // read before write: in and out may alias
      out[i] = run;
      run += x;
    }
  });
  return sums[size_t(slabs)];
}

}  // namespace ivmesh::ref
