#include "gpu/resources.h"

#include <algorithm>
#include <cstring>

#include "gpu/check.h"

namespace gpu {

namespace {

Unique<VkDeviceMemory> allocate(const Context& ctx, VkMemoryRequirements req, VkMemoryPropertyFlags props) {
    VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.allocationSize = req.size;
    info.memoryTypeIndex = ctx.find_memory_type(req.memoryTypeBits, props);
    VkDeviceMemory mem;
    VK_CHECK(vkAllocateMemory(ctx.device(), &info, nullptr, &mem));
    VkDevice dev = ctx.device();
    return Unique<VkDeviceMemory>(mem, [dev](VkDeviceMemory m) { vkFreeMemory(dev, m, nullptr); });
}

}  // namespace

Buffer::Buffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible) : size_(size) {
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkBuffer b;
    VK_CHECK(vkCreateBuffer(ctx.device(), &info, nullptr, &b));
    VkDevice dev = ctx.device();
    buffer_ = Unique<VkBuffer>(b, [dev](VkBuffer x) { vkDestroyBuffer(dev, x, nullptr); });
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(dev, b, &req);
    memory_ = allocate(ctx, req,
                       host_visible ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                                    : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    VK_CHECK(vkBindBufferMemory(dev, b, memory_, 0));
    if (host_visible) VK_CHECK(vkMapMemory(dev, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
}

void Buffer::write(const void* data, VkDeviceSize bytes, VkDeviceSize offset) {
    if (!mapped_ || offset + bytes > size_) throw VulkanError("Buffer::write out of range or not host-visible", VK_ERROR_MEMORY_MAP_FAILED);
    std::memcpy(static_cast<char*>(mapped_) + offset, data, bytes);
}

size_t bytes_per_pixel(VkFormat format) {
    switch (format) {
        case VK_FORMAT_R8G8B8A8_UNORM:
        case VK_FORMAT_R8G8B8A8_SRGB:
        case VK_FORMAT_D32_SFLOAT:
        case VK_FORMAT_R16G16_SFLOAT:
        case VK_FORMAT_R32_SFLOAT: return 4;
        case VK_FORMAT_R16G16B16A16_SFLOAT:
        case VK_FORMAT_R32G32_SFLOAT: return 8;
        case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
        default: throw VulkanError("bytes_per_pixel: unsupported format", VK_ERROR_FORMAT_NOT_SUPPORTED);
    }
}

Image::Image(const Context& ctx, const ImageDesc& desc) : desc_(desc) {
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = desc.format;
    info.extent = {desc.width, desc.height, 1};
    info.mipLevels = desc.mip_levels;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = desc.usage;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkImage img;
    VK_CHECK(vkCreateImage(ctx.device(), &info, nullptr, &img));
    VkDevice dev = ctx.device();
    image_ = Unique<VkImage>(img, [dev](VkImage x) { vkDestroyImage(dev, x, nullptr); });
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(dev, img, &req);
    memory_ = allocate(ctx, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    VK_CHECK(vkBindImageMemory(dev, img, memory_, 0));

    VkImageViewCreateInfo view_info{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view_info.image = img;
    view_info.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view_info.format = desc.format;
    view_info.subresourceRange = {aspect(), 0, desc.mip_levels, 0, 1};
    VkImageView v;
    VK_CHECK(vkCreateImageView(dev, &view_info, nullptr, &v));
    view_ = Unique<VkImageView>(v, [dev](VkImageView x) { vkDestroyImageView(dev, x, nullptr); });
}

bool Image::is_depth() const { return desc_.format == VK_FORMAT_D32_SFLOAT; }

VkImageAspectFlags Image::aspect() const { return is_depth() ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT; }

void Image::transition(VkCommandBuffer cmd, VkImageLayout layout, VkPipelineStageFlags2 stage, VkAccessFlags2 access) {
    constexpr VkAccessFlags2 kWrites = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                                       VK_ACCESS_2_TRANSFER_WRITE_BIT | VK_ACCESS_2_SHADER_WRITE_BIT;
    const bool was_written = (access_ & kWrites) != 0;
    const bool writes = (access & kWrites) != 0;
    // Read after read in the same layout needs no barrier, but the new reader's stage must be
    // added to the tracked ones so that a later write waits for it too.
    if (layout == layout_ && !was_written && !writes) {
        stage_ |= stage;
        access_ |= access;
        return;
    }
    image_barrier(cmd, image_, aspect(), layout_, layout,
                  stage_ == VK_PIPELINE_STAGE_2_NONE ? VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT : stage_, access_, stage, access);
    layout_ = layout;
    stage_ = stage;
    access_ = access;
}

Unique<VkSampler> make_sampler(const Context& ctx, VkFilter filter, VkSamplerAddressMode address, bool compare_depth,
                               bool mipmaps) {
    VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    info.magFilter = filter;
    info.minFilter = filter;
    info.mipmapMode = mipmaps ? VK_SAMPLER_MIPMAP_MODE_LINEAR : VK_SAMPLER_MIPMAP_MODE_NEAREST;
    info.addressModeU = info.addressModeV = info.addressModeW = address;
    info.maxLod = mipmaps ? VK_LOD_CLAMP_NONE : 0.0f;
    info.borderColor = compare_depth ? VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE : VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK;
    info.compareEnable = compare_depth ? VK_TRUE : VK_FALSE;
    info.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    VkSampler s;
    VK_CHECK(vkCreateSampler(ctx.device(), &info, nullptr, &s));
    VkDevice dev = ctx.device();
    return Unique<VkSampler>(s, [dev](VkSampler x) { vkDestroySampler(dev, x, nullptr); });
}

void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                   VkPipelineStageFlags2 src_stage, VkAccessFlags2 src_access, VkPipelineStageFlags2 dst_stage,
                   VkAccessFlags2 dst_access, uint32_t base_level, uint32_t level_count) {
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = src_stage;
    b.srcAccessMask = src_access;
    b.dstStageMask = dst_stage;
    b.dstAccessMask = dst_access;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {aspect, base_level, level_count, 0, 1};
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = 1;
    dep.pImageMemoryBarriers = &b;
    vkCmdPipelineBarrier2(cmd, &dep);
}

void copy_to_host_barrier(VkCommandBuffer cmd) {
    VkMemoryBarrier2 to_host{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    to_host.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    to_host.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    to_host.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
    to_host.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = 1;
    dep.pMemoryBarriers = &to_host;
    vkCmdPipelineBarrier2(cmd, &dep);
}

void upload_image(const Context& ctx, Image& image, const void* pixels, size_t bytes) {
    Buffer staging(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
    staging.write(pixels, bytes);
    ctx.submit_and_wait([&](VkCommandBuffer cmd) {
        // All transfer stages: the mip chain's blits write the other levels after this transition.
        image.transition(cmd, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                         VK_ACCESS_2_TRANSFER_WRITE_BIT);
        VkBufferImageCopy region{};
        region.imageSubresource = {image.aspect(), 0, 0, 1};
        region.imageExtent = {image.desc().width, image.desc().height, 1};
        vkCmdCopyBufferToImage(cmd, staging.get(), image.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
        if (image.desc().mip_levels > 1) image.generate_mipmaps(cmd);
        image.transition(cmd, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                         VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
    });
}

uint32_t full_mip_levels(uint32_t width, uint32_t height) {
    uint32_t levels = 1;
    for (uint32_t side = std::max(width, height); side > 1; side >>= 1) ++levels;
    return levels;
}

bool can_blit_mipmaps(const Context& ctx, VkFormat format) {
    VkFormatProperties props;
    vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), format, &props);
    const VkFormatFeatureFlags need = VK_FORMAT_FEATURE_BLIT_SRC_BIT | VK_FORMAT_FEATURE_BLIT_DST_BIT |
                                      VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
    return (props.optimalTilingFeatures & need) == need;
}

void Image::generate_mipmaps(VkCommandBuffer cmd) {
    int32_t w = int32_t(desc_.width), h = int32_t(desc_.height);
    for (uint32_t level = 1; level < desc_.mip_levels; ++level) {
        // Level - 1 was written (copy or blit): it becomes the source of this blit.
        image_barrier(cmd, image_, aspect(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                      VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_BLIT_BIT,
                      VK_ACCESS_2_TRANSFER_READ_BIT, level - 1, 1);
        const int32_t nw = std::max(w / 2, 1), nh = std::max(h / 2, 1);
        VkImageBlit blit{};
        blit.srcSubresource = {aspect(), level - 1, 0, 1};
        blit.srcOffsets[1] = {w, h, 1};
        blit.dstSubresource = {aspect(), level, 0, 1};
        blit.dstOffsets[1] = {nw, nh, 1};
        vkCmdBlitImage(cmd, image_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, image_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                       &blit, VK_FILTER_LINEAR);
        w = nw, h = nh;
    }
    image_barrier(cmd, image_, aspect(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_BLIT_BIT,
                  VK_ACCESS_2_TRANSFER_READ_BIT, desc_.mip_levels - 1, 1);
    layout_ = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    stage_ = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
    access_ = VK_ACCESS_2_TRANSFER_READ_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT;
}

std::vector<uint8_t> read_image(const Context& ctx, Image& image, size_t bpp) {
    const size_t bytes = size_t(image.desc().width) * image.desc().height * bpp;
    Buffer staging(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
    const VkImageLayout previous = image.layout();
    ctx.submit_and_wait([&](VkCommandBuffer cmd) {
        image.transition(cmd, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT,
                         VK_ACCESS_2_TRANSFER_READ_BIT);
        VkBufferImageCopy region{};
        region.imageSubresource = {image.aspect(), 0, 0, 1};
        region.imageExtent = {image.desc().width, image.desc().height, 1};
        vkCmdCopyImageToBuffer(cmd, image.get(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging.get(), 1, &region);
        copy_to_host_barrier(cmd);  // the host reads the buffer below
        if (previous == VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)
            image.transition(cmd, previous, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
    });
    std::vector<uint8_t> out(bytes);
    std::memcpy(out.data(), staging.mapped(), bytes);
    return out;
}

}  // namespace gpu
