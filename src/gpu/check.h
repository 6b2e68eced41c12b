// VkResult checking with context. Library code throws gpu::VulkanError (one line: what failed,
// the VkResult and where); programs catch it and exit non-zero. Nothing here aborts.
#pragma once

#include <stdexcept>
#include <string>

#include <vulkan/vulkan.h>

namespace gpu {

struct VulkanError : std::runtime_error {
    VkResult result;
    VulkanError(const std::string& what, VkResult r) : std::runtime_error(what), result(r) {}
};

const char* result_name(VkResult r);

[[noreturn]] void throw_vulkan_error(VkResult r, const char* call, const char* file, int line);

}  // namespace gpu

#define VK_CHECK(call)                                                              \
    do {                                                                            \
        const VkResult vk_check_result_ = (call);                                   \
        if (vk_check_result_ < 0)                                                   \
            ::gpu::throw_vulkan_error(vk_check_result_, #call, __FILE__, __LINE__); \
    } while (0)
