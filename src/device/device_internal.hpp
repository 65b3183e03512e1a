// What the backend stages' device drivers (src/octree/backend.cpp, octree_device.cpp,
// select_device.cpp) share: the dispatch between the Vulkan device and the CPU twins, and the
// device timings. Private to src/*/*.cpp; names host types only as forward declarations, so it stays
// Vulkan-free.
#pragma once
#include <cstdint>
#include <functional>

#include "device/backend.hpp"

namespace ivmesh::host {
class Buffer;
struct BufferRange;
class Context;
class Recorder;
}  // namespace ivmesh::host

namespace ivmesh::detail {

// What the poison_outputs test hook fills device outputs with.
inline constexpr uint32_t k_poison = 0xDEADBEEFu;

// Runs `device` on the chosen Vulkan device or `cpu`, as choice.requested says; with auto a device
// Error falls back to `cpu` (the reason in choice.note). Fills choice.used / device_name and clears
// choice.note, device_ms and chunks first.
void run_backend(BackendChoice& choice, const std::function<void(host::Context&)>& device,
                 const std::function<void()>& cpu);
// Adds each of the recorder's dispatch labels' device times to choice.device_ms.
void add_timings(BackendChoice& choice, const host::Recorder& rec);
// Element 0 of `b` (a count the device wrote), read back.
uint32_t read_u32(const host::Buffer& b);

}  // namespace ivmesh::detail
