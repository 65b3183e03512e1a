// What the octree's device drivers (backend.cpp, octree_device.cpp, select_device.cpp) share on top
// of the backend dispatch (device/device_internal.hpp). Private to src/octree/*.cpp; names host
// types only as forward declarations, so it stays Vulkan-free.
#pragma once
#include <cstdint>
#include <deque>

#include "device/device_internal.hpp"  // also the host types' forward declarations
#include "octree/backend.hpp"

namespace ivmesh::detail {

// Records an exclusive scan of n elements of `in` into `out` (buffers or windows of at most one
// storage buffer), plus `carry` on every output; element 0 of the returned buffer holds the total
// of these n elements (without the carry) after submission. Scratch buffers live in `scratch`.
const host::Buffer& record_scan(host::Context& ctx, host::Recorder& rec, const host::BufferRange& in,
                                const host::BufferRange& out, uint32_t n, std::deque<host::Buffer>& scratch,
                                bool poison, uint32_t carry = 0);
ClassifyResult classify_device(host::Context& ctx, const Volume& v, const ref::ClassifyParams& params,
                               BackendChoice& choice);
ClassifyResult classify_cpu(const Volume& v, const ref::ClassifyParams& params);

}  // namespace ivmesh::detail
