#include "octree/ref/compact.hpp"

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "octree/ref/classify.hpp"
#include "octree/ref/scan.hpp"

namespace ivmesh::ref {

void active_flags(std::span<const uint8_t> code1, std::span<const uint8_t> code2, bool interval,
                  std::span<uint32_t> flags, int slabs) {
  const size_t n = code1.size();
  if (flags.size() < n || (interval && code2.size() < n))
    throw internal_error("ref::active_flags: array sizes differ");
  parallel_slabs(n, slabs, [&](int, size_t b, size_t e) {
    if (interval) {
      for (size_t i = b; i < e; ++i) flags[i] = is_active(code1[i], code2[i], true) ? 1u : 0u;
    } else {
      for (size_t i = b; i < e; ++i) flags[i] = mixed(code1[i]) ? 1u : 0u;
    }
  });
}

void compact(std::span<const uint32_t> flags, std::span<const uint32_t> offsets, uint32_t base,
             std::span<uint32_t> out, int slabs) {
  const size_t n = flags.size();
  if (offsets.size() < n) throw internal_error("ref::compact: array sizes differ");
  parallel_slabs(n, slabs, [&](int, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i)
      if (flags[i] != 0) {
        if (offsets[i] >= out.size()) throw internal_error("ref::compact: output too short");
        out[offsets[i]] = base + uint32_t(i);
      }
  });
}

std::vector<uint32_t> active_cells(std::span<const uint8_t> code1, std::span<const uint8_t> code2, bool interval,
                                   uint32_t base, int slabs) {
  std::vector<uint32_t> flags(code1.size()), offsets(code1.size());
  active_flags(code1, code2, interval, flags, slabs);
  const uint32_t total = scan(flags, offsets, slabs);
  std::vector<uint32_t> out(total);
  compact(flags, offsets, base, out, slabs);
  return out;
}

}  // namespace ivmesh::ref
