// compact (DESIGN §3): the increasing list of active cells. Twin of shaders/compact.comp:
// active_flags is its phase 0, compact its phase 1; between them runs scan (ref/scan.hpp).
//
// Indices are uint32_t: a volume may have up to 2^32−1 cells (about 1625³ samples); larger
// volumes are refused by the backend (uint64 keys are later work).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

namespace ivmesh::ref {

// flags[i] = is_active(code1[i], code2[i], interval) ? 1 : 0 (code2 is read in interval mode only).
void active_flags(std::span<const uint8_t> code1, std::span<const uint8_t> code2, bool interval,
                  std::span<uint32_t> flags, int slabs);

// With offsets = exclusive scan of flags: out[offsets[i]] = base + i for every i with flags[i] ≠ 0.
// out must have room for the scan's total.
void compact(std::span<const uint32_t> flags, std::span<const uint32_t> offsets, uint32_t base,
             std::span<uint32_t> out, int slabs);

// The three steps together: the indices (base + i) of the active cells, increasing.
std::vector<uint32_t> active_cells(std::span<const uint8_t> code1, std::span<const uint8_t> code2, bool interval,
                                   uint32_t base, int slabs);

}  // namespace ivmesh::ref
