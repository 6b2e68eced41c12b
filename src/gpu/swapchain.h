// Swapchain for a window surface: images and views, recreated on resize. The surface belongs to
// the caller (it is made by the windowing library); this class only presents to it.
#pragma once

#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/context.h"
#include "gpu/unique.h"

namespace gpu {

struct SwapchainOptions {
    bool vsync = true;  // FIFO; false: MAILBOX, else IMMEDIATE, else FIFO
    // Usage beyond COLOR_ATTACHMENT: the viewer blits into the images and may read them back.
    VkImageUsageFlags extra_usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
};

class Swapchain {
public:
    // `framebuffer` is the window's size in pixels, used when the surface does not dictate one.
    Swapchain(const Context& ctx, VkSurfaceKHR surface, VkExtent2D framebuffer, const SwapchainOptions& options);
    Swapchain(const Swapchain&) = delete;
    Swapchain& operator=(const Swapchain&) = delete;

    // Waits for the device, then rebuilds for the new size (the old swapchain is handed over).
    void recreate(VkExtent2D framebuffer);

    // VK_SUCCESS, VK_SUBOPTIMAL_KHR or VK_ERROR_OUT_OF_DATE_KHR; anything else throws.
    VkResult acquire(VkSemaphore signal, uint32_t& index);
    VkResult present(VkQueue queue, VkSemaphore wait, uint32_t index);

    VkSwapchainKHR get() const { return swapchain_; }
    VkFormat format() const { return format_; }
    VkExtent2D extent() const { return extent_; }
    VkPresentModeKHR present_mode() const { return present_mode_; }
    uint32_t min_image_count() const { return min_image_count_; }
    uint32_t image_count() const { return uint32_t(images_.size()); }
    VkImage image(uint32_t i) const { return images_.at(i); }
    VkImageView view(uint32_t i) const { return views_.at(i).get(); }
    VkImageUsageFlags usage() const { return usage_; }

private:
    void create(VkExtent2D framebuffer);

    const Context& ctx_;
    VkSurfaceKHR surface_;
    SwapchainOptions options_;
    VkFormat format_ = VK_FORMAT_UNDEFINED;
    VkColorSpaceKHR color_space_ = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
    VkExtent2D extent_{0, 0};
    VkPresentModeKHR present_mode_ = VK_PRESENT_MODE_FIFO_KHR;
    VkImageUsageFlags usage_ = 0;
    uint32_t min_image_count_ = 2;
    Unique<VkSwapchainKHR> swapchain_;
    std::vector<VkImage> images_;  // owned by the swapchain
    std::vector<Unique<VkImageView>> views_;
};

}  // namespace gpu
