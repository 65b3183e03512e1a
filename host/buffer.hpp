// Buffer (DESIGN §2): a device-local storage buffer, with upload/download through a host-visible
// staging buffer (in pieces of at most 16 MiB, so any size works with bounded host-visible memory);
// where the device-local memory is itself host-visible and coherent (lavapipe, integrated GPUs) it
// is mapped and copied directly.
// One buffer is never larger than Context::chunk_bytes(); callers split larger arrays into slabs.
#pragma once
#include <cstdint>
#include <string>

#include "host/vk.hpp"

namespace ivmesh::host {

class Context;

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
