#include "host/buffer.hpp"

#include <algorithm>
#include <cstring>
#include <utility>

#include "core/error.hpp"
#include "host/context.hpp"
#include "host/recorder.hpp"

namespace ivmesh::host {

namespace {
constexpr uint64_t k_staging_piece = uint64_t(16) << 20;

std::string megabytes(uint64_t b) {
  return std::to_string((b + 999999) / 1000000) + " MB";
}
}  // namespace

Buffer::Buffer(Context& ctx, uint64_t bytes, const std::string& label, Kind kind) : ctx_(&ctx) {
  bytes_ = std::max<uint64_t>(4, (bytes + 3) & ~uint64_t(3));
  auto& vk = ctx.vk;
  VkBufferCreateInfo bci{};
  bci.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  bci.size = bytes_;
  bci.usage = kind == Kind::device ? VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                         VK_BUFFER_USAGE_TRANSFER_DST_BIT
                                   : VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  const std::string what = "allocating " + megabytes(bytes_) + " for " + label;
  ctx.check(vk.vkCreateBuffer(ctx.device, &bci, nullptr, &buffer_), what);
  try {
    VkMemoryRequirements req;
    vk.vkGetBufferMemoryRequirements(ctx.device, buffer_, &req);
    VkMemoryAllocateInfo mai{};
    mai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
    mai.allocationSize = req.size;
    mai.memoryTypeIndex =
        kind == Kind::device
            ? ctx.memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0)
            : ctx.memory_type(req.memoryTypeBits,
                              VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                              VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
    VkResult r = ctx.take_forced_oom() ? VK_ERROR_OUT_OF_DEVICE_MEMORY
                                       : vk.vkAllocateMemory(ctx.device, &mai, nullptr, &memory_);
    ctx.check(r, what);
    ctx.check(vk.vkBindBufferMemory(ctx.device, buffer_, memory_, 0), "binding memory for " + label);
    // Staging buffers are mapped; so is device-local memory that is also host-visible and coherent
    // (unified memory: lavapipe, integrated GPUs), which then skips the staging copy.
    const auto flags = ctx.memory.memoryTypes[mai.memoryTypeIndex].propertyFlags;
    const auto coherent = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    if (kind == Kind::staging || (flags & coherent) == coherent)
      ctx.check(vk.vkMapMemory(ctx.device, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_), "mapping " + label);
  } catch (...) {
    release();
    throw;
  }
}

Buffer::~Buffer() { release(); }

void Buffer::release() {
  if (!ctx_) return;
  auto& vk = ctx_->vk;
  if (mapped_) vk.vkUnmapMemory(ctx_->device, memory_);
  if (buffer_) vk.vkDestroyBuffer(ctx_->device, buffer_, nullptr);
  if (memory_) vk.vkFreeMemory(ctx_->device, memory_, nullptr);
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
}

Buffer::Buffer(Buffer&& o) noexcept { *this = std::move(o); }

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    release();
    ctx_ = std::exchange(o.ctx_, nullptr);
    buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    bytes_ = std::exchange(o.bytes_, 0);
    mapped_ = std::exchange(o.mapped_, nullptr);
  }
  return *this;
}

BufferRange Buffer::window(uint64_t first, uint64_t end, uint64_t elem_bytes) const {
  const uint64_t align = ctx_->offset_alignment();
  const uint64_t elems = bytes_ / elem_bytes;  // whole elements the buffer holds
  uint64_t base = std::min(first, elems ? elems - 1 : 0);
  while ((base * elem_bytes) % align) --base;  // at most align − 1 steps; 0 is always aligned
  const uint64_t offset = base * elem_bytes;
  const uint64_t want = end > base ? (end - base) * elem_bytes : 4;
  return BufferRange(this, offset, std::min(std::max<uint64_t>(want, 4), bytes_ - offset), base);
}

void Buffer::upload(const void* data, uint64_t bytes, uint64_t offset) {
  if (bytes == 0) return;
  if (mapped_) {  // no command may be in flight on this buffer: Recorder waits for each submission
    std::memcpy(static_cast<char*>(mapped_) + offset, data, bytes);
    return;
  }
  Buffer staging(*ctx_, std::min(bytes, k_staging_piece), "a staging buffer", Kind::staging);
  for (uint64_t done = 0; done < bytes;) {
    const uint64_t n = std::min(bytes - done, staging.bytes());
    std::memcpy(staging.mapped(), static_cast<const char*>(data) + done, n);
    Recorder rec(*ctx_);
    rec.copy(staging, *this, (n + 3) & ~uint64_t(3), 0, offset + done);
    rec.submit_and_wait("uploading");
    done += n;
  }
}

void Buffer::download(void* data, uint64_t bytes, uint64_t offset) const {
  if (bytes == 0) return;
  if (mapped_) {
    std::memcpy(data, static_cast<const char*>(mapped_) + offset, bytes);
    return;
  }
  Buffer staging(*ctx_, std::min(bytes, k_staging_piece), "a staging buffer", Kind::staging);
  for (uint64_t done = 0; done < bytes;) {
    const uint64_t n = std::min(bytes - done, staging.bytes());
    Recorder rec(*ctx_);
    rec.copy(*this, staging, (n + 3) & ~uint64_t(3), offset + done, 0);
    rec.submit_and_wait("downloading");
    std::memcpy(static_cast<char*>(data) + done, staging.mapped(), n);
    done += n;
  }
}

}  // namespace ivmesh::host
