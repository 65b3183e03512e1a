// scan (DESIGN §3): exclusive prefix sum of a uint32 array, modulo 2^32 like the shader.
// Twin of shaders/scan.comp (which is multi-level: workgroup-local scans, then scanned block sums);
// integer addition is associative, so the result is the same for any split and thread count.
#pragma once
#include <cstdint>
#include <span>

namespace ivmesh::ref {

// out[i] = in[0] + … + in[i−1] (mod 2^32); returns the total (mod 2^32). in and out may be the
// same array. Split into `slabs` parts: per-slab sums, their scan in slab order, then the writes.
uint32_t scan(std::span<const uint32_t> in, std::span<uint32_t> out, int slabs);

}  // namespace ivmesh::ref
