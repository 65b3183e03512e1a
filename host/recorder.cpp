#include "host/recorder.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "host/buffer.hpp"
#include "host/context.hpp"
#include "host/pipeline.hpp"

namespace ivmesh::host {

namespace {
constexpr uint32_t k_sets_per_pool = 64;
constexpr uint32_t k_max_bindings = 24;  // reduce_level binds 18
constexpr uint64_t k_fence_timeout_ns = uint64_t(120) * 1000000000ull;
}  // namespace

Recorder::Recorder(Context& ctx) : ctx_(ctx) {
  auto& vk = ctx.vk;
  VkCommandBufferAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  ai.commandPool = ctx.command_pool;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  ctx.check(vk.vkAllocateCommandBuffers(ctx.device, &ai, &cmd_), "allocating a command buffer");
  VkFenceCreateInfo fi{};
  fi.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  ctx.check(vk.vkCreateFence(ctx.device, &fi, nullptr, &fence_), "creating a fence");
  if (ctx.timestamp_bits) {
    query_capacity_ = 128;
    VkQueryPoolCreateInfo qi{};
    qi.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO;
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = query_capacity_;
    if (vk.vkCreateQueryPool(ctx.device, &qi, nullptr, &queries_) != VK_SUCCESS) query_capacity_ = 0;
  }
}

Recorder::~Recorder() {
  auto& vk = ctx_.vk;
  if (recording_) vk.vkEndCommandBuffer(cmd_);
  for (auto p : pools_) vk.vkDestroyDescriptorPool(ctx_.device, p, nullptr);
  if (queries_) vk.vkDestroyQueryPool(ctx_.device, queries_, nullptr);
  if (fence_) vk.vkDestroyFence(ctx_.device, fence_, nullptr);
  if (cmd_) vk.vkFreeCommandBuffers(ctx_.device, ctx_.command_pool, 1, &cmd_);
}

void Recorder::begin_if_needed() {
  if (recording_) return;
  VkCommandBufferBeginInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  ctx_.check(ctx_.vk.vkBeginCommandBuffer(cmd_, &bi), "beginning a command buffer");
  if (queries_) ctx_.vk.vkCmdResetQueryPool(cmd_, queries_, 0, query_capacity_);
  query_labels_.clear();
  recording_ = true;
}

void Recorder::barrier() {
  VkMemoryBarrier mb{};
  mb.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                     VK_ACCESS_TRANSFER_WRITE_BIT;
  const VkPipelineStageFlags stages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  ctx_.vk.vkCmdPipelineBarrier(cmd_, stages, stages, 0, 1, &mb, 0, nullptr, 0, nullptr);
}

void Recorder::fill(Buffer& dst, uint32_t value) {
  begin_if_needed();
  ctx_.vk.vkCmdFillBuffer(cmd_, dst.handle(), 0, VK_WHOLE_SIZE, value);
  barrier();
}

void Recorder::fill(const BufferRange& dst, uint32_t value) {
  begin_if_needed();
  const uint64_t bytes = dst.bytes ? dst.bytes : dst.buffer->bytes() - dst.offset;
  ctx_.vk.vkCmdFillBuffer(cmd_, dst.buffer->handle(), dst.offset, bytes & ~uint64_t(3), value);
  barrier();
}

void Recorder::copy(const Buffer& src, Buffer& dst, uint64_t bytes, uint64_t src_offset, uint64_t dst_offset) {
  begin_if_needed();
  VkBufferCopy region{src_offset, dst_offset, bytes};
  ctx_.vk.vkCmdCopyBuffer(cmd_, src.handle(), dst.handle(), 1, &region);
  barrier();
}

void Recorder::dispatch(Pipeline& p, std::initializer_list<BufferRange> bindings, const void* push,
                        uint64_t invocations, const std::string& label) {
  if (bindings.size() != p.bindings() || bindings.size() > k_max_bindings)
    throw internal_error("vulkan: " + p.name() + " takes " + std::to_string(p.bindings()) + " buffers");
  if (invocations == 0) return;
  begin_if_needed();
  auto& vk = ctx_.vk;
  if (pool_sets_left_ == 0) {
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, k_sets_per_pool * k_max_bindings};
    VkDescriptorPoolCreateInfo pi{};
    pi.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
    pi.maxSets = k_sets_per_pool;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = &size;
    VkDescriptorPool pool;
    ctx_.check(vk.vkCreateDescriptorPool(ctx_.device, &pi, nullptr, &pool), "creating a descriptor pool");
    pools_.push_back(pool);
    pool_sets_left_ = k_sets_per_pool;
  }
  VkDescriptorSetLayout layout = p.set_layout();
  VkDescriptorSetAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  ai.descriptorPool = pools_.back();
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &layout;
  VkDescriptorSet set;
  ctx_.check(vk.vkAllocateDescriptorSets(ctx_.device, &ai, &set), "allocating a descriptor set");
  --pool_sets_left_;
  VkDescriptorBufferInfo infos[k_max_bindings];
  VkWriteDescriptorSet writes[k_max_bindings];
  uint32_t i = 0;
  for (const BufferRange& b : bindings) {
    const uint64_t bytes = b.bytes ? b.bytes : b.buffer->bytes() - b.offset;
    if (bytes > ctx_.chunk_bytes() || b.offset % ctx_.offset_alignment() || b.offset + bytes > b.buffer->bytes())
      throw internal_error("vulkan: binding " + std::to_string(i) + " of " + p.name() + " covers " +
                           std::to_string(bytes) + " bytes at offset " + std::to_string(b.offset) +
                           ", beyond one storage-buffer window (" + std::to_string(ctx_.chunk_bytes()) + ")");
    infos[i] = {b.buffer->handle(), b.offset, bytes};
    writes[i] = {};
    writes[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    writes[i].dstSet = set;
    writes[i].dstBinding = i;
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[i].pBufferInfo = &infos[i];
    ++i;
  }
  vk.vkUpdateDescriptorSets(ctx_.device, i, writes, 0, nullptr);

  const uint64_t wg = p.workgroup_size();
  const uint64_t groups = (invocations + wg - 1) / wg;
  const auto& lim = ctx_.properties.limits.maxComputeWorkGroupCount;
  const uint64_t gx = std::min<uint64_t>(groups, lim[0]);
  const uint64_t gy = (groups + gx - 1) / gx;
  if (gy > lim[1]) throw internal_error("vulkan: dispatch of " + label + " too large");

  const bool timed = queries_ && query_labels_.size() * 2 + 2 <= query_capacity_;
  if (timed)
    vk.vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_, uint32_t(query_labels_.size() * 2));
  vk.vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, p.handle());
  vk.vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout(), 0, 1, &set, 0, nullptr);
  if (p.push_bytes()) vk.vkCmdPushConstants(cmd_, p.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, p.push_bytes(), push);
  vk.vkCmdDispatch(cmd_, uint32_t(gx), uint32_t(gy), 1);
  if (timed) {
    vk.vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_,
                           uint32_t(query_labels_.size() * 2 + 1));
    query_labels_.push_back(label);
  }
  barrier();
}

void Recorder::submit_and_wait(const std::string& what) {
  if (!recording_) return;
  auto& vk = ctx_.vk;
  recording_ = false;
  ctx_.check(vk.vkEndCommandBuffer(cmd_), what + " (recording)");
  if (ctx_.lost()) ctx_.check(VK_ERROR_DEVICE_LOST, what);
  VkSubmitInfo si{};
  si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  const VkResult r = ctx_.take_forced_lost() ? VK_ERROR_DEVICE_LOST : vk.vkQueueSubmit(ctx_.queue, 1, &si, fence_);
  ctx_.check(r, what);
  VkResult w = vk.vkWaitForFences(ctx_.device, 1, &fence_, VK_TRUE, k_fence_timeout_ns);
  if (w == VK_TIMEOUT) {
    ctx_.mark_lost();
    throw device_error("vulkan: " + what + " did not finish within 120 s on " + ctx_.info.name);
  }
  ctx_.check(w, what);
  ctx_.check(vk.vkResetFences(ctx_.device, 1, &fence_), what);
  if (!query_labels_.empty()) {
    std::vector<uint64_t> ts(query_labels_.size() * 2);
    if (vk.vkGetQueryPoolResults(ctx_.device, queries_, 0, uint32_t(ts.size()), ts.size() * sizeof(uint64_t),
                                 ts.data(), sizeof(uint64_t), VK_QUERY_RESULT_64_BIT) == VK_SUCCESS) {
      const double period = ctx_.properties.limits.timestampPeriod;
      const uint64_t mask = ctx_.timestamp_bits >= 64 ? ~uint64_t(0) : (uint64_t(1) << ctx_.timestamp_bits) - 1;
      for (size_t q = 0; q < query_labels_.size(); ++q)
        timings_[query_labels_[q]] += double((ts[2 * q + 1] - ts[2 * q]) & mask) * period * 1e-6;
    }
  }
  // Descriptor sets of this submission are no longer in use: start the next one with fresh pools.
  for (auto p : pools_) vk.vkDestroyDescriptorPool(ctx_.device, p, nullptr);
  pools_.clear();
  pool_sets_left_ = 0;
}

}  // namespace ivmesh::host
