// Pipeline (DESIGN §2): a compute pipeline from embedded SPIR-V (host/shaders.hpp), `bindings`
// storage buffers in set 0 (binding i = i-th buffer), `push_bytes` of push constants, and the
// workgroup size as specialization constant 0 (the shaders declare local_size_x_id = 0).
#pragma once
#include <cstdint>
#include <string>

#include "host/vk.hpp"

namespace ivmesh::host {

class Context;

class Pipeline {
 public:
  Pipeline(Context& ctx, const std::string& shader, uint32_t bindings, uint32_t push_bytes,
           uint32_t workgroup_size);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  const std::string& name() const { return name_; }
  uint32_t bindings() const { return bindings_; }
  uint32_t push_bytes() const { return push_bytes_; }
  uint32_t workgroup_size() const { return workgroup_size_; }
  VkPipeline handle() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
  VkDescriptorSetLayout set_layout() const { return set_layout_; }

 private:
  void release();
  Context& ctx_;
  std::string name_;
  uint32_t bindings_, push_bytes_, workgroup_size_;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace ivmesh::host
