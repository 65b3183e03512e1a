// Recorder (DESIGN §2): one command buffer per stage. Each recorded command (fill, copy, dispatch)
// is followed by a full compute/transfer memory barrier, so later commands see earlier writes;
// dispatches are bracketed by timestamp queries when the queue supports them. submit_and_wait()
// submits, waits on a fence and adds each label's device time to timings().
#pragma once
#include <cstdint>
#include <initializer_list>
#include <map>
#include <string>
#include <vector>

#include "host/vk.hpp"

namespace ivmesh::host {

class Buffer;
struct BufferRange;
class Context;
class Pipeline;

class Recorder {
 public:
  explicit Recorder(Context& ctx);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  void fill(Buffer& dst, uint32_t value);  // the whole buffer (tests poison outputs with this)
  void fill(const BufferRange& dst, uint32_t value);  // one window
  void copy(const Buffer& src, Buffer& dst, uint64_t bytes, uint64_t src_offset = 0, uint64_t dst_offset = 0);
  // Dispatches enough workgroups for `invocations` invocations, on a 2D grid when one dimension's
  // limit is too small (shaders fold gl_GlobalInvocationID.y into a linear index). Each binding is
  // a whole buffer or a window; one that exceeds Context::chunk_bytes() or is misaligned is an
  // internal Error (the caller must split the dispatch), never an out-of-range descriptor.
  void dispatch(Pipeline& p, std::initializer_list<BufferRange> bindings, const void* push,
                uint64_t invocations, const std::string& label);
  void submit_and_wait(const std::string& what);

  // Device milliseconds per dispatch label, summed over submissions.
  const std::map<std::string, double>& timings() const { return timings_; }

 private:
  void barrier();
  void begin_if_needed();
  Context& ctx_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkQueryPool queries_ = VK_NULL_HANDLE;
  uint32_t query_capacity_ = 0;
  std::vector<std::string> query_labels_;
  std::vector<VkDescriptorPool> pools_;
  uint32_t pool_sets_left_ = 0;
  bool recording_ = false;
  std::map<std::string, double> timings_;
};

}  // namespace ivmesh::host
