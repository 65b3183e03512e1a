// Buffer (DESIGN §2): a device-local storage buffer, with upload/download through a host-visible
// staging buffer (in pieces of at most 16 MiB, so any size works with bounded host-visible memory);
// where the device-local memory is itself host-visible and coherent (lavapipe, integrated GPUs) it
// is mapped and copied directly.
//
// Arrays larger than one descriptor's range (Context::chunk_bytes(), maxStorageBufferRange on the
// device) are still one buffer and one allocation; kernels see them through windows (BufferRange)
// of at most chunk_bytes(), dispatched over sub-ranges. Why windows and not buffer device
// addresses: descriptor offsets work on every Vulkan 1.1 device without a feature or an extension,
// the kernels keep their bindings and 32-bit local indices, and the max_chunk_bytes test hook
// shrinks the windows so the split paths run on lavapipe at small sizes. The size of one array is
// then bounded by Context::max_allocation_bytes() (2 GiB on lavapipe, its whole heap).
#pragma once
#include <cstdint>
#include <string>

#include "host/vk.hpp"

namespace ivmesh::host {

class Buffer;
class Context;

// What one descriptor binds: `bytes` of `buffer` from `offset` (a multiple of the device's
// minStorageBufferOffsetAlignment). Element e of the window is element base + e of the array, so a
// kernel subtracts `base` from an array index it computes. A Buffer* converts to the whole buffer.
struct BufferRange {
  const Buffer* buffer = nullptr;
  uint64_t offset = 0;
  uint64_t bytes = 0;  // 0: to the end of the buffer
  uint64_t base = 0;   // index of the first element covered
  BufferRange(const Buffer* b) : buffer(b) {}  // NOLINT: implicit, for dispatch({&a, &b}, ...)
  BufferRange(const Buffer* b, uint64_t offset_, uint64_t bytes_, uint64_t base_)
      : buffer(b), offset(offset_), bytes(bytes_), base(base_) {}
};

class Buffer {
 public:
  enum class Kind { device, staging };
  Buffer() = default;
  // `label` names the array in error messages ("out of device memory allocating 160 MB for fmin").
  Buffer(Context& ctx, uint64_t bytes, const std::string& label, Kind kind = Kind::device);
  ~Buffer();
  Buffer(Buffer&& o) noexcept;
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  uint64_t bytes() const { return bytes_; }
  void* mapped() const { return mapped_; }  // staging buffers, and device memory on unified memory

  // The window over elements [first, end) of `elem_bytes` each, starting at or just below `first`
  // so the offset is aligned (base = the first element covered) and never at or past the end of
  // the buffer; an empty range still binds at least 4 bytes. The caller keeps it ≤ chunk_bytes().
  BufferRange window(uint64_t first, uint64_t end, uint64_t elem_bytes) const;

  // Copies host memory into the buffer / the buffer into host memory (blocking).
  void upload(const void* data, uint64_t bytes, uint64_t offset = 0);
  void download(void* data, uint64_t bytes, uint64_t offset = 0) const;

 private:
  void release();
  Context* ctx_ = nullptr;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  uint64_t bytes_ = 0;
  void* mapped_ = nullptr;
};

}  // namespace ivmesh::host
