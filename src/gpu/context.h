// Vulkan instance, device and queue: the one object every other GPU owner depends on.
#pragma once

#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/unique.h"

namespace gpu {

struct ContextOptions {
    bool validation = false;           // VK_LAYER_KHRONOS_validation + synchronization validation
    bool print_validation = true;      // also echo each message to stderr
    // Device choice: "" (prefer a discrete, then an integrated GPU, then a CPU device such as
    // lavapipe), "cpu", "gpu", a decimal index into vkEnumeratePhysicalDevices, or a substring of
    // the device name (case-insensitive).
    std::string device;
    std::vector<const char*> instance_extensions;  // e.g. what GLFW needs for a surface
    std::vector<const char*> device_extensions;    // e.g. VK_KHR_swapchain
    // Presentation support test for a queue family (the viewer passes one; headless passes none).
    std::function<bool(VkInstance, VkPhysicalDevice, uint32_t)> queue_family_filter;
};

class Context {
public:
    explicit Context(const ContextOptions& options);
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;
    ~Context();

    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physical_device() const { return physical_device_; }
    VkDevice device() const { return device_; }
    VkQueue queue() const { return queue_; }
    uint32_t queue_family() const { return queue_family_; }
    const VkPhysicalDeviceProperties& properties() const { return properties_; }
    const VkPhysicalDeviceMemoryProperties& memory_properties() const { return memory_properties_; }
    // Size of the largest device-local memory heap (what big images are allocated from).
    VkDeviceSize largest_device_local_heap() const;
    std::string device_name() const { return properties_.deviceName; }
    bool timestamps_supported() const { return timestamps_supported_; }

    // Validation messages captured since start (warnings and errors, every type).
    std::vector<std::string> validation_messages() const;
    size_t validation_message_count() const;

    uint32_t find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags wanted) const;

    // Records with `record` into a one-time command buffer, submits and waits for the queue.
    void submit_and_wait(const std::function<void(VkCommandBuffer)>& record) const;

    // Called by the debug messenger.
    void add_validation_message(std::string message);

private:
    void create_instance(const ContextOptions& options);
    void pick_physical_device(const ContextOptions& options);
    void create_device(const ContextOptions& options);
    void release();

    mutable std::mutex messages_mutex_;
    std::vector<std::string> messages_;
    bool print_validation_ = true;

    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_device_ = VK_NULL_HANDLE;
    VkPhysicalDeviceProperties properties_{};
    VkPhysicalDeviceMemoryProperties memory_properties_{};
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    uint32_t queue_family_ = 0;
    bool timestamps_supported_ = false;
    Unique<VkCommandPool> command_pool_;
};

}  // namespace gpu
