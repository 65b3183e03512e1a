#include "host/pipeline.hpp"

#include <vector>

#include "core/error.hpp"
#include "host/context.hpp"
#include "host/shaders.hpp"

namespace ivmesh::host {

Pipeline::Pipeline(Context& ctx, const std::string& shader, uint32_t bindings, uint32_t push_bytes,
                   uint32_t workgroup_size)
    : ctx_(ctx), name_(shader), bindings_(bindings), push_bytes_(push_bytes), workgroup_size_(workgroup_size) {
  const auto spirv = shader_spirv(shader);
  if (spirv.empty()) throw internal_error("vulkan: no embedded shader named " + shader);
  auto& vk = ctx.vk;
  VkShaderModule module = VK_NULL_HANDLE;
  try {
    std::vector<VkDescriptorSetLayoutBinding> b(bindings);
    for (uint32_t i = 0; i < bindings; ++i) {
      b[i].binding = i;
      b[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      b[i].descriptorCount = 1;
      b[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    }
    VkDescriptorSetLayoutCreateInfo dl{};
    dl.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
    dl.bindingCount = bindings;
    dl.pBindings = b.data();
    ctx.check(vk.vkCreateDescriptorSetLayout(ctx.device, &dl, nullptr, &set_layout_),
              "creating the descriptor layout of " + shader);
    VkPushConstantRange pc{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes};
    VkPipelineLayoutCreateInfo pl{};
    pl.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
    pl.setLayoutCount = 1;
    pl.pSetLayouts = &set_layout_;
    pl.pushConstantRangeCount = push_bytes ? 1 : 0;
    pl.pPushConstantRanges = &pc;
    ctx.check(vk.vkCreatePipelineLayout(ctx.device, &pl, nullptr, &layout_),
              "creating the pipeline layout of " + shader);
    VkShaderModuleCreateInfo sm{};
    sm.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
    sm.codeSize = spirv.size() * sizeof(uint32_t);
    sm.pCode = spirv.data();
    ctx.check(vk.vkCreateShaderModule(ctx.device, &sm, nullptr, &module), "loading shader " + shader);
    VkSpecializationMapEntry entry{0, 0, sizeof(uint32_t)};
    VkSpecializationInfo spec{1, &entry, sizeof(uint32_t), &workgroup_size_};
    VkComputePipelineCreateInfo cp{};
    cp.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
    cp.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    cp.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    cp.stage.module = module;
    cp.stage.pName = "main";
    cp.stage.pSpecializationInfo = &spec;
    cp.layout = layout_;
    ctx.check(vk.vkCreateComputePipelines(ctx.device, VK_NULL_HANDLE, 1, &cp, nullptr, &pipeline_),
              "creating the pipeline of " + shader);
    vk.vkDestroyShaderModule(ctx.device, module, nullptr);
  } catch (...) {
    if (module) vk.vkDestroyShaderModule(ctx.device, module, nullptr);
    release();
    throw;
  }
}

Pipeline::~Pipeline() { release(); }

void Pipeline::release() {
  auto& vk = ctx_.vk;
  if (pipeline_) vk.vkDestroyPipeline(ctx_.device, pipeline_, nullptr);
  if (layout_) vk.vkDestroyPipelineLayout(ctx_.device, layout_, nullptr);
  if (set_layout_) vk.vkDestroyDescriptorSetLayout(ctx_.device, set_layout_, nullptr);
  pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  set_layout_ = VK_NULL_HANDLE;
}

}  // namespace ivmesh::host
