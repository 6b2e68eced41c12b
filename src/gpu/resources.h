// GPU memory owners: buffers, images (with their view) and samplers, plus the barrier helper
// that tracks each image's layout so passes can declare what they read and write.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/context.h"
#include "gpu/unique.h"

namespace gpu {

class Buffer {
public:
    Buffer() = default;
    Buffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible);
    VkBuffer get() const { return buffer_; }
    VkDeviceSize size() const { return size_; }
    void* mapped() const { return mapped_; }  // host-visible buffers only (persistently mapped)
    void write(const void* data, VkDeviceSize bytes, VkDeviceSize offset = 0);
    Buffer(Buffer&&) noexcept = default;
    // Destroys the buffer before its memory, then takes `o` (member-wise assignment would free the
    // old memory while the old buffer still references it).
    Buffer& operator=(Buffer&& o) noexcept {
        if (this != &o) {
            std::destroy_at(this);
            std::construct_at(this, std::move(o));
        }
        return *this;
    }

private:
    // Members are destroyed in reverse order: the buffer goes before the memory bound to it.
    Unique<VkDeviceMemory> memory_;
    Unique<VkBuffer> buffer_;
    VkDeviceSize size_ = 0;
    void* mapped_ = nullptr;
};

struct ImageDesc {
    std::string name;
    VkFormat format = VK_FORMAT_R16G16B16A16_SFLOAT;
    uint32_t width = 1, height = 1;
    VkImageUsageFlags usage = VK_IMAGE_USAGE_SAMPLED_BIT;
    uint32_t mip_levels = 1;  // > 1: upload_image fills the chain by blits (TRANSFER_SRC usage needed)
};

// Levels of a full mip chain for a w x h image: floor(log2(max(w, h))) + 1.
uint32_t full_mip_levels(uint32_t width, uint32_t height);
// Whether `format` can be mipmapped by linear blits on this device (else keep one level).
bool can_blit_mipmaps(const Context& ctx, VkFormat format);

// Image + memory + view; remembers its current layout and the last access for barriers.
class Image {
public:
    Image() = default;
    Image(const Context& ctx, const ImageDesc& desc);
    VkImage get() const { return image_; }
    VkImageView view() const { return view_; }
    const ImageDesc& desc() const { return desc_; }
    VkExtent2D extent() const { return {desc_.width, desc_.height}; }
    VkImageAspectFlags aspect() const;
    bool is_depth() const;

    // Records a barrier to `layout` for the given use (no-op when already there for a read).
    void transition(VkCommandBuffer cmd, VkImageLayout layout, VkPipelineStageFlags2 stage, VkAccessFlags2 access);
    VkImageLayout layout() const { return layout_; }
    // Fills mip levels 1.. from level 0 (in TRANSFER_DST_OPTIMAL) by blits; leaves every level
    // in TRANSFER_SRC_OPTIMAL.
    void generate_mipmaps(VkCommandBuffer cmd);
    Image(Image&&) noexcept = default;
    Image& operator=(Image&& o) noexcept {  // view, image, then memory (see Buffer)
        if (this != &o) {
            std::destroy_at(this);
            std::construct_at(this, std::move(o));
        }
        return *this;
    }

private:
    ImageDesc desc_;
    // Destroyed in reverse order: view, image, then the memory bound to the image.
    Unique<VkDeviceMemory> memory_;
    Unique<VkImage> image_;
    Unique<VkImageView> view_;
    VkImageLayout layout_ = VK_IMAGE_LAYOUT_UNDEFINED;
    VkPipelineStageFlags2 stage_ = VK_PIPELINE_STAGE_2_NONE;
    VkAccessFlags2 access_ = VK_ACCESS_2_NONE;
};

// mipmaps: trilinear over every level the image has (else level 0 only).
Unique<VkSampler> make_sampler(const Context& ctx, VkFilter filter, VkSamplerAddressMode address,
                               bool compare_depth = false, bool mipmaps = false);

// One layout transition / memory dependency on a single-layer image: all its mip levels, or
// `level_count` levels from `base_level`.
void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                   VkPipelineStageFlags2 src_stage, VkAccessFlags2 src_access, VkPipelineStageFlags2 dst_stage,
                   VkAccessFlags2 dst_access, uint32_t base_level = 0, uint32_t level_count = VK_REMAINING_MIP_LEVELS);

// Makes transfer writes (image-to-buffer copies) visible to host reads after the fence.
void copy_to_host_barrier(VkCommandBuffer cmd);

// Uploads tightly packed pixels (all of mip 0), fills the other mip levels, if the image has any,
// by successive 2:1 linear blits (each level the box-filtered one above; sRGB images are
// filtered in linear space, as vkCmdBlitImage specifies), and leaves the image ready for sampling.
void upload_image(const Context& ctx, Image& image, const void* pixels, size_t bytes);

// Copies an image to host memory (waits for the GPU). Returns tightly packed rows.
std::vector<uint8_t> read_image(const Context& ctx, Image& image, size_t bytes_per_pixel);

size_t bytes_per_pixel(VkFormat format);

}  // namespace gpu
