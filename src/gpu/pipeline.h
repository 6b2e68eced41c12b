// Shader modules, descriptor layouts and graphics pipelines (dynamic rendering, no render-pass
// objects). Pipelines are built from a small description so every pass states only what differs.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/context.h"
#include "gpu/unique.h"

namespace gpu {

Unique<VkShaderModule> make_shader_module(const Context& ctx, std::span<const uint32_t> spirv);

struct DescriptorBinding {
    uint32_t binding;
    VkDescriptorType type;
    uint32_t count = 1;
};

Unique<VkDescriptorSetLayout> make_descriptor_set_layout(const Context& ctx, std::span<const DescriptorBinding> bindings);
Unique<VkPipelineLayout> make_pipeline_layout(const Context& ctx, std::span<const VkDescriptorSetLayout> sets,
                                              uint32_t push_constant_bytes);
Unique<VkDescriptorPool> make_descriptor_pool(const Context& ctx, uint32_t max_sets);
VkDescriptorSet allocate_descriptor_set(const Context& ctx, VkDescriptorPool pool, VkDescriptorSetLayout layout);

// Writes one combined image sampler (array element `element`) or uniform buffer into a set.
void write_image(const Context& ctx, VkDescriptorSet set, uint32_t binding, uint32_t element, VkImageView view,
                 VkSampler sampler, VkImageLayout layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
void write_uniform_buffer(const Context& ctx, VkDescriptorSet set, uint32_t binding, VkBuffer buffer, VkDeviceSize size,
                          VkDeviceSize offset = 0);

struct SpecializationConstants {
    std::vector<VkSpecializationMapEntry> entries;
    std::vector<int32_t> values;
    void set(uint32_t id, int32_t value) {
        entries.push_back({id, uint32_t(values.size() * sizeof(int32_t)), sizeof(int32_t)});
        values.push_back(value);
    }
};

struct GraphicsPipelineDesc {
    std::span<const uint32_t> vertex_spirv;
    std::span<const uint32_t> fragment_spirv;  // empty: depth-only pipeline
    SpecializationConstants specialization;    // applied to both stages
    VkPipelineLayout layout = VK_NULL_HANDLE;
    // Empty: no vertex buffer (full-screen triangle from gl_VertexIndex).
    std::vector<VkVertexInputBindingDescription> vertex_bindings;
    std::vector<VkVertexInputAttributeDescription> vertex_attributes;
    std::vector<VkFormat> color_formats;
    VkFormat depth_format = VK_FORMAT_UNDEFINED;
    bool depth_test = false;
    bool depth_write = true;                          // with depth_test
    VkCompareOp depth_compare = VK_COMPARE_OP_LESS_OR_EQUAL;
    VkCullModeFlags cull = VK_CULL_MODE_NONE;
    bool depth_bias = false;
    // Colour attachment 0 adds the fragment to what is there (ONE + ONE): a pass that adds one
    // term to an image an earlier pass made (the screen-space composite).
    bool additive_blend = false;
};

Unique<VkPipeline> make_graphics_pipeline(const Context& ctx, const GraphicsPipelineDesc& desc);

}  // namespace gpu
