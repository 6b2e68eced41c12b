#include "gpu/swapchain.h"

#include <algorithm>

#include "gpu/check.h"

namespace gpu {

Swapchain::Swapchain(const Context& ctx, VkSurfaceKHR surface, VkExtent2D framebuffer, const SwapchainOptions& options)
    : ctx_(ctx), surface_(surface), options_(options) {
    VkBool32 supported = VK_FALSE;
    VK_CHECK(vkGetPhysicalDeviceSurfaceSupportKHR(ctx.physical_device(), ctx.queue_family(), surface, &supported));
    if (!supported)
        throw VulkanError(ctx.device_name() + " cannot present to this window surface", VK_ERROR_INITIALIZATION_FAILED);

    uint32_t n = 0;
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physical_device(), surface, &n, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(n);
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physical_device(), surface, &n, formats.data()));
    if (formats.empty()) throw VulkanError("the window surface offers no formats", VK_ERROR_FORMAT_NOT_SUPPORTED);
    // UNORM, not SRGB: the renderer's ldr image already holds sRGB-encoded values, and a blit
    // copies values unchanged between UNORM formats (an SRGB target would encode them twice).
    const VkFormat preferred[] = {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM};
    format_ = VK_FORMAT_UNDEFINED;
    for (VkFormat want : preferred)
        for (const auto& f : formats)
            if (format_ == VK_FORMAT_UNDEFINED && f.format == want && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
                format_ = f.format;
                color_space_ = f.colorSpace;
            }
    if (format_ == VK_FORMAT_UNDEFINED)
        throw VulkanError("the window surface offers neither B8G8R8A8_UNORM nor R8G8B8A8_UNORM", VK_ERROR_FORMAT_NOT_SUPPORTED);

    VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(ctx.physical_device(), surface, &n, nullptr));
    std::vector<VkPresentModeKHR> modes(n);
    VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(ctx.physical_device(), surface, &n, modes.data()));
    auto has = [&](VkPresentModeKHR m) { return std::find(modes.begin(), modes.end(), m) != modes.end(); };
    present_mode_ = VK_PRESENT_MODE_FIFO_KHR;  // always available
    if (!options.vsync) {
        if (has(VK_PRESENT_MODE_MAILBOX_KHR)) present_mode_ = VK_PRESENT_MODE_MAILBOX_KHR;
        else if (has(VK_PRESENT_MODE_IMMEDIATE_KHR)) present_mode_ = VK_PRESENT_MODE_IMMEDIATE_KHR;
    }
    create(framebuffer);
}

void Swapchain::recreate(VkExtent2D framebuffer) {
    // The old images may still be in use by the last frame; the caller waits on its fence, but
    // a present may still read them.
    VK_CHECK(vkDeviceWaitIdle(ctx_.device()));
    create(framebuffer);
}

void Swapchain::create(VkExtent2D framebuffer) {
    VkSurfaceCapabilitiesKHR caps;
    VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx_.physical_device(), surface_, &caps));
    if (caps.currentExtent.width != UINT32_MAX) {
        extent_ = caps.currentExtent;
    } else {
        extent_.width = std::clamp(framebuffer.width, caps.minImageExtent.width, caps.maxImageExtent.width);
        extent_.height = std::clamp(framebuffer.height, caps.minImageExtent.height, caps.maxImageExtent.height);
    }
    if (extent_.width == 0 || extent_.height == 0)
        throw VulkanError("swapchain of zero size (the caller waits while the window is minimised)",
                          VK_ERROR_INITIALIZATION_FAILED);
    min_image_count_ = std::max(2u, caps.minImageCount);
    uint32_t count = caps.minImageCount + 1;
    if (caps.maxImageCount) count = std::min(count, caps.maxImageCount);
    count = std::max(count, min_image_count_);
    usage_ = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (options_.extra_usage & caps.supportedUsageFlags);
    if (!(usage_ & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
        throw VulkanError("the window surface does not allow transfers into its images", VK_ERROR_FEATURE_NOT_PRESENT);

    VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    info.surface = surface_;
    info.minImageCount = count;
    info.imageFormat = format_;
    info.imageColorSpace = color_space_;
    info.imageExtent = extent_;
    info.imageArrayLayers = 1;
    info.imageUsage = usage_;
    info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.preTransform = caps.currentTransform;
    info.compositeAlpha = (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
                              ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR
                              : VkCompositeAlphaFlagBitsKHR(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);
    info.presentMode = present_mode_;
    info.clipped = VK_TRUE;
    info.oldSwapchain = swapchain_.get();

    VkSwapchainKHR sc = VK_NULL_HANDLE;
    VK_CHECK(vkCreateSwapchainKHR(ctx_.device(), &info, nullptr, &sc));
    views_.clear();
    VkDevice device = ctx_.device();
    swapchain_ = Unique<VkSwapchainKHR>(sc, [device](VkSwapchainKHR s) { vkDestroySwapchainKHR(device, s, nullptr); });

    uint32_t n = 0;
    VK_CHECK(vkGetSwapchainImagesKHR(device, sc, &n, nullptr));
    images_.resize(n);
    VK_CHECK(vkGetSwapchainImagesKHR(device, sc, &n, images_.data()));
    for (VkImage img : images_) {
        VkImageViewCreateInfo v{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        v.image = img;
        v.viewType = VK_IMAGE_VIEW_TYPE_2D;
        v.format = format_;
        v.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkImageView view = VK_NULL_HANDLE;
        VK_CHECK(vkCreateImageView(device, &v, nullptr, &view));
        views_.emplace_back(view, [device](VkImageView h) { vkDestroyImageView(device, h, nullptr); });
    }
}

VkResult Swapchain::acquire(VkSemaphore signal, uint32_t& index) {
    const VkResult r = vkAcquireNextImageKHR(ctx_.device(), swapchain_, UINT64_MAX, signal, VK_NULL_HANDLE, &index);
    if (r == VK_SUCCESS || r == VK_SUBOPTIMAL_KHR || r == VK_ERROR_OUT_OF_DATE_KHR) return r;
    VK_CHECK(r);
    return r;
}

VkResult Swapchain::present(VkQueue queue, VkSemaphore wait, uint32_t index) {
    VkPresentInfoKHR info{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    info.waitSemaphoreCount = 1;
    info.pWaitSemaphores = &wait;
    info.swapchainCount = 1;
    VkSwapchainKHR sc = swapchain_;
    info.pSwapchains = &sc;
    info.pImageIndices = &index;
    const VkResult r = vkQueuePresentKHR(queue, &info);
    if (r == VK_SUCCESS || r == VK_SUBOPTIMAL_KHR || r == VK_ERROR_OUT_OF_DATE_KHR) return r;
    VK_CHECK(r);
    return r;
}

}  // namespace gpu
