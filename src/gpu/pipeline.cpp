#include "gpu/pipeline.h"

#include <array>

#include "gpu/check.h"

namespace gpu {

Unique<VkShaderModule> make_shader_module(const Context& ctx, std::span<const uint32_t> spirv) {
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = spirv.size_bytes();
    info.pCode = spirv.data();
    VkShaderModule m;
    VK_CHECK(vkCreateShaderModule(ctx.device(), &info, nullptr, &m));
    VkDevice dev = ctx.device();
    return Unique<VkShaderModule>(m, [dev](VkShaderModule x) { vkDestroyShaderModule(dev, x, nullptr); });
}

Unique<VkDescriptorSetLayout> make_descriptor_set_layout(const Context& ctx, std::span<const DescriptorBinding> bindings) {
    std::vector<VkDescriptorSetLayoutBinding> b;
    for (const auto& d : bindings)
        b.push_back({d.binding, d.type, d.count, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr});
    VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    info.bindingCount = uint32_t(b.size());
    info.pBindings = b.data();
    VkDescriptorSetLayout l;
    VK_CHECK(vkCreateDescriptorSetLayout(ctx.device(), &info, nullptr, &l));
    VkDevice dev = ctx.device();
    return Unique<VkDescriptorSetLayout>(l, [dev](VkDescriptorSetLayout x) { vkDestroyDescriptorSetLayout(dev, x, nullptr); });
}

Unique<VkPipelineLayout> make_pipeline_layout(const Context& ctx, std::span<const VkDescriptorSetLayout> sets,
                                              uint32_t push_constant_bytes) {
    VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, push_constant_bytes};
    VkPipelineLayoutCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    info.setLayoutCount = uint32_t(sets.size());
    info.pSetLayouts = sets.data();
    info.pushConstantRangeCount = push_constant_bytes ? 1 : 0;
    info.pPushConstantRanges = &range;
    VkPipelineLayout l;
    VK_CHECK(vkCreatePipelineLayout(ctx.device(), &info, nullptr, &l));
    VkDevice dev = ctx.device();
    return Unique<VkPipelineLayout>(l, [dev](VkPipelineLayout x) { vkDestroyPipelineLayout(dev, x, nullptr); });
}

Unique<VkDescriptorPool> make_descriptor_pool(const Context& ctx, uint32_t max_sets) {
    std::array<VkDescriptorPoolSize, 2> sizes{{{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, max_sets * 24},
                                               {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, max_sets * 4}}};
    VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    info.maxSets = max_sets;
    info.poolSizeCount = uint32_t(sizes.size());
    info.pPoolSizes = sizes.data();
    VkDescriptorPool p;
    VK_CHECK(vkCreateDescriptorPool(ctx.device(), &info, nullptr, &p));
    VkDevice dev = ctx.device();
    return Unique<VkDescriptorPool>(p, [dev](VkDescriptorPool x) { vkDestroyDescriptorPool(dev, x, nullptr); });
}

VkDescriptorSet allocate_descriptor_set(const Context& ctx, VkDescriptorPool pool, VkDescriptorSetLayout layout) {
    VkDescriptorSetAllocateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    info.descriptorPool = pool;
    info.descriptorSetCount = 1;
    info.pSetLayouts = &layout;
    VkDescriptorSet s;
    VK_CHECK(vkAllocateDescriptorSets(ctx.device(), &info, &s));
    return s;  // freed with its pool
}

void write_image(const Context& ctx, VkDescriptorSet set, uint32_t binding, uint32_t element, VkImageView view,
                 VkSampler sampler, VkImageLayout layout) {
    VkDescriptorImageInfo image{sampler, view, layout};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = set;
    w.dstBinding = binding;
    w.dstArrayElement = element;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w.pImageInfo = &image;
    vkUpdateDescriptorSets(ctx.device(), 1, &w, 0, nullptr);
}

void write_uniform_buffer(const Context& ctx, VkDescriptorSet set, uint32_t binding, VkBuffer buffer, VkDeviceSize size,
                          VkDeviceSize offset) {
    VkDescriptorBufferInfo info{buffer, offset, size};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = set;
    w.dstBinding = binding;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    w.pBufferInfo = &info;
    vkUpdateDescriptorSets(ctx.device(), 1, &w, 0, nullptr);
}

Unique<VkPipeline> make_graphics_pipeline(const Context& ctx, const GraphicsPipelineDesc& d) {
    auto vs = make_shader_module(ctx, d.vertex_spirv);
    Unique<VkShaderModule> fs;
    if (!d.fragment_spirv.empty()) fs = make_shader_module(ctx, d.fragment_spirv);

    VkSpecializationInfo spec{};
    spec.mapEntryCount = uint32_t(d.specialization.entries.size());
    spec.pMapEntries = d.specialization.entries.data();
    spec.dataSize = d.specialization.values.size() * sizeof(int32_t);
    spec.pData = d.specialization.values.data();

    std::vector<VkPipelineShaderStageCreateInfo> stages;
    VkPipelineShaderStageCreateInfo stage{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    stage.stage = VK_SHADER_STAGE_VERTEX_BIT;
    stage.module = vs;
    stage.pName = "main";
    stage.pSpecializationInfo = &spec;
    stages.push_back(stage);
    if (fs) {
        stage.stage = VK_SHADER_STAGE_FRAGMENT_BIT;
        stage.module = fs;
        stages.push_back(stage);
    }

    VkPipelineVertexInputStateCreateInfo vertex_input{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vertex_input.vertexBindingDescriptionCount = uint32_t(d.vertex_bindings.size());
    vertex_input.pVertexBindingDescriptions = d.vertex_bindings.data();
    vertex_input.vertexAttributeDescriptionCount = uint32_t(d.vertex_attributes.size());
    vertex_input.pVertexAttributeDescriptions = d.vertex_attributes.data();
    VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = d.cull;
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.lineWidth = 1.0f;
    raster.depthBiasEnable = d.depth_bias ? VK_TRUE : VK_FALSE;
    raster.depthBiasConstantFactor = 1.25f;
    raster.depthBiasSlopeFactor = 1.75f;
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depth.depthTestEnable = d.depth_test ? VK_TRUE : VK_FALSE;
    depth.depthWriteEnable = d.depth_test && d.depth_write ? VK_TRUE : VK_FALSE;
    depth.depthCompareOp = d.depth_compare;
    std::vector<VkPipelineColorBlendAttachmentState> blend(d.color_formats.size());
    for (auto& b : blend) b.colorWriteMask = 0xF;
    if (d.additive_blend && !blend.empty()) {
        blend[0].blendEnable = VK_TRUE;
        blend[0].srcColorBlendFactor = blend[0].dstColorBlendFactor = VK_BLEND_FACTOR_ONE;
        blend[0].srcAlphaBlendFactor = VK_BLEND_FACTOR_ZERO;
        blend[0].dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
        blend[0].colorBlendOp = blend[0].alphaBlendOp = VK_BLEND_OP_ADD;
    }
    VkPipelineColorBlendStateCreateInfo blending{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blending.attachmentCount = uint32_t(blend.size());
    blending.pAttachments = blend.data();
    const VkDynamicState dynamic_states[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dynamic.dynamicStateCount = 2;
    dynamic.pDynamicStates = dynamic_states;

    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = uint32_t(d.color_formats.size());
    rendering.pColorAttachmentFormats = d.color_formats.data();
    rendering.depthAttachmentFormat = d.depth_format;

    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    info.pNext = &rendering;
    info.stageCount = uint32_t(stages.size());
    info.pStages = stages.data();
    info.pVertexInputState = &vertex_input;
    info.pInputAssemblyState = &assembly;
    info.pViewportState = &viewport;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pDepthStencilState = &depth;
    info.pColorBlendState = &blending;
    info.pDynamicState = &dynamic;
    info.layout = d.layout;
    VkPipeline p;
    VK_CHECK(vkCreateGraphicsPipelines(ctx.device(), VK_NULL_HANDLE, 1, &info, nullptr, &p));
    VkDevice dev = ctx.device();
    return Unique<VkPipeline>(p, [dev](VkPipeline x) { vkDestroyPipeline(dev, x, nullptr); });
}

}  // namespace gpu
