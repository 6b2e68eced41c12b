#include "gpu/context.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "gpu/check.h"

namespace gpu {

namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                VkDebugUtilsMessageTypeFlagsEXT,
                                                const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    const char* level = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning";
    static_cast<Context*>(user)->add_validation_message(std::string("validation ") + level + ": " +
                                                        (data->pMessage ? data->pMessage : "(no text)"));
    return VK_FALSE;
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

bool layer_available(const char* name) {
    uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> layers(n);
    vkEnumerateInstanceLayerProperties(&n, layers.data());
    for (const auto& l : layers)
        if (std::strcmp(l.layerName, name) == 0) return true;
    return false;
}

const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

}  // namespace

Context::Context(const ContextOptions& options) : print_validation_(options.print_validation) {
    try {
        create_instance(options);
        pick_physical_device(options);
        create_device(options);
    } catch (...) {
        release();  // the destructor does not run for a constructor that throws
        throw;
    }
}

Context::~Context() { release(); }

void Context::release() {
    command_pool_.reset();
    if (device_) vkDestroyDevice(device_, nullptr);
    device_ = VK_NULL_HANDLE;
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(instance_, messenger_, nullptr);
    }
    messenger_ = VK_NULL_HANDLE;
    if (instance_) vkDestroyInstance(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
}

void Context::add_validation_message(std::string message) {
    if (print_validation_) std::fprintf(stderr, "%s\n", message.c_str());
    std::lock_guard lock(messages_mutex_);
    messages_.push_back(std::move(message));
}

std::vector<std::string> Context::validation_messages() const {
    std::lock_guard lock(messages_mutex_);
    return messages_;
}

size_t Context::validation_message_count() const {
    std::lock_guard lock(messages_mutex_);
    return messages_.size();
}

void Context::create_instance(const ContextOptions& options) {
    std::vector<const char*> extensions = options.instance_extensions;
    std::vector<const char*> layers;
    if (options.validation) {
        if (!layer_available(kValidationLayer))
            throw VulkanError("validation requested but VK_LAYER_KHRONOS_validation is not installed "
                              "(Debian package vulkan-validationlayers)",
                              VK_ERROR_LAYER_NOT_PRESENT);
        layers.push_back(kValidationLayer);
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    }
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "skin-sss";
    app.apiVersion = VK_API_VERSION_1_3;

    VkDebugUtilsMessengerCreateInfoEXT messenger_info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messenger_info.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger_info.pfnUserCallback = on_debug_message;
    messenger_info.pUserData = this;

    // Synchronization validation catches missing or wrong barriers, which core validation does not.
    // SKIN_SYNC_VALIDATION=0 leaves it out: the sanitizer run does (tools/sanitize/env.sh), because
    // the layer's synchronization state in 1.3.239 leaks through shared_ptr cycles at device
    // destruction (Vulkan-ValidationLayers issue #5382), which LeakSanitizer would report; the plain
    // suite keeps it on.
    const char* sync_env = std::getenv("SKIN_SYNC_VALIDATION");
    const bool sync_validation = !(sync_env && std::string(sync_env) == "0");
    VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.enabledValidationFeatureCount = sync_validation ? 1 : 0;
    features.pEnabledValidationFeatures = enables;
    features.pNext = &messenger_info;

    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    info.enabledLayerCount = uint32_t(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = uint32_t(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    if (options.validation) info.pNext = &features;
    const VkResult r = vkCreateInstance(&info, nullptr, &instance_);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
        throw VulkanError("no Vulkan 1.3 driver found (install mesa-vulkan-drivers for lavapipe)", r);
    VK_CHECK(r);

    if (options.validation) {
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
        if (!create) throw VulkanError("vkCreateDebugUtilsMessengerEXT is unavailable", VK_ERROR_EXTENSION_NOT_PRESENT);
        VK_CHECK(create(instance_, &messenger_info, nullptr, &messenger_));
    }
}

void Context::pick_physical_device(const ContextOptions& options) {
    uint32_t n = 0;
    VK_CHECK(vkEnumeratePhysicalDevices(instance_, &n, nullptr));
    std::vector<VkPhysicalDevice> devices(n);
    VK_CHECK(vkEnumeratePhysicalDevices(instance_, &n, devices.data()));

    struct Candidate {
        VkPhysicalDevice device;
        VkPhysicalDeviceProperties props;
        uint32_t family;
        int index;
    };
    std::vector<Candidate> usable;
    std::string names;
    for (int i = 0; i < int(devices.size()); ++i) {
        VkPhysicalDeviceProperties props;
        vkGetPhysicalDeviceProperties(devices[i], &props);
        names += (names.empty() ? "" : ", ") + std::to_string(i) + ": " + props.deviceName;
        if (props.apiVersion < VK_API_VERSION_1_3) continue;
        uint32_t fn = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(devices[i], &fn, nullptr);
        std::vector<VkQueueFamilyProperties> families(fn);
        vkGetPhysicalDeviceQueueFamilyProperties(devices[i], &fn, families.data());
        for (uint32_t f = 0; f < fn; ++f) {
            if (!(families[f].queueFlags & VK_QUEUE_GRAPHICS_BIT)) continue;
            if (options.queue_family_filter && !options.queue_family_filter(instance_, devices[i], f)) continue;
            usable.push_back({devices[i], props, f, i});
            break;
        }
    }
    if (usable.empty())
        throw VulkanError("no Vulkan device with Vulkan 1.3 and a graphics queue" +
                              std::string(options.queue_family_filter ? " that can present" : "") +
                              (names.empty() ? " (no devices at all)" : " (found: " + names + ")"),
                          VK_ERROR_INITIALIZATION_FAILED);

    auto rank = [](VkPhysicalDeviceType t) {
        switch (t) {
            case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
            case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
            case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
            case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
            default: return 4;
        }
    };
    const std::string want = lower(options.device);
    const Candidate* chosen = nullptr;
    if (want.empty() || want == "gpu") {
        auto it = std::min_element(usable.begin(), usable.end(), [&](const Candidate& a, const Candidate& b) {
            return rank(a.props.deviceType) < rank(b.props.deviceType);
        });
        chosen = &*it;
        if (want == "gpu" && chosen->props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU) chosen = nullptr;
    } else if (want == "cpu") {
        for (const auto& c : usable)
            if (c.props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU) { chosen = &c; break; }
    } else if (std::all_of(want.begin(), want.end(), [](unsigned char ch) { return std::isdigit(ch) != 0; })) {
        // Any number of digits: an index too large for an int simply matches no device.
        const std::string digits = want.substr(std::min(want.find_first_not_of('0'), want.size()));
        for (const auto& c : usable)
            if (digits.size() <= 9 && c.index == (digits.empty() ? 0 : std::atoi(digits.c_str()))) { chosen = &c; break; }
    } else {
        for (const auto& c : usable)
            if (lower(c.props.deviceName).find(want) != std::string::npos) { chosen = &c; break; }
    }
    if (!chosen)
        throw VulkanError("no usable Vulkan device matches --device '" + options.device + "' (found: " + names + ")",
                          VK_ERROR_INITIALIZATION_FAILED);
    physical_device_ = chosen->device;
    properties_ = chosen->props;
    queue_family_ = chosen->family;
    vkGetPhysicalDeviceMemoryProperties(physical_device_, &memory_properties_);

    uint32_t fn = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_device_, &fn, nullptr);
    std::vector<VkQueueFamilyProperties> families(fn);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_device_, &fn, families.data());
    timestamps_supported_ = families[queue_family_].timestampValidBits > 0 && properties_.limits.timestampPeriod > 0;
}

void Context::create_device(const ContextOptions& options) {
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queue_info{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queue_info.queueFamilyIndex = queue_family_;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;

    VkPhysicalDeviceVulkan13Features features13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    features13.dynamicRendering = VK_TRUE;
    features13.synchronization2 = VK_TRUE;
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    features.pNext = &features13;

    VkPhysicalDeviceVulkan13Features have13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceFeatures2 have{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    have.pNext = &have13;
    vkGetPhysicalDeviceFeatures2(physical_device_, &have);
    if (!have13.dynamicRendering || !have13.synchronization2)
        throw VulkanError(device_name() + " lacks dynamicRendering or synchronization2", VK_ERROR_FEATURE_NOT_PRESENT);

    VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    info.pNext = &features;
    info.queueCreateInfoCount = 1;
    info.pQueueCreateInfos = &queue_info;
    info.enabledExtensionCount = uint32_t(options.device_extensions.size());
    info.ppEnabledExtensionNames = options.device_extensions.data();
    VK_CHECK(vkCreateDevice(physical_device_, &info, nullptr, &device_));
    vkGetDeviceQueue(device_, queue_family_, 0, &queue_);

    VkCommandPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pool_info.queueFamilyIndex = queue_family_;
    VkCommandPool pool;
    VK_CHECK(vkCreateCommandPool(device_, &pool_info, nullptr, &pool));
    VkDevice dev = device_;
    command_pool_ = Unique<VkCommandPool>(pool, [dev](VkCommandPool p) { vkDestroyCommandPool(dev, p, nullptr); });
}

uint32_t Context::find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags wanted) const {
    for (uint32_t i = 0; i < memory_properties_.memoryTypeCount; ++i)
        if ((type_bits & (1u << i)) && (memory_properties_.memoryTypes[i].propertyFlags & wanted) == wanted) return i;
    throw VulkanError("no memory type with the requested properties", VK_ERROR_OUT_OF_DEVICE_MEMORY);
}

void Context::submit_and_wait(const std::function<void(VkCommandBuffer)>& record) const {
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = command_pool_;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer raw;
    VK_CHECK(vkAllocateCommandBuffers(device_, &alloc, &raw));
    VkDevice dev = device_;
    VkCommandPool pool = command_pool_;
    Unique<VkCommandBuffer> cmd(raw, [dev, pool](VkCommandBuffer c) { vkFreeCommandBuffers(dev, pool, 1, &c); });

    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(raw, &begin));
    record(raw);
    VK_CHECK(vkEndCommandBuffer(raw));

    VkFenceCreateInfo fence_info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence_raw;
    VK_CHECK(vkCreateFence(device_, &fence_info, nullptr, &fence_raw));
    Unique<VkFence> fence(fence_raw, [dev](VkFence f) { vkDestroyFence(dev, f, nullptr); });
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &raw;
    VK_CHECK(vkQueueSubmit(queue_, 1, &submit, fence));
    VK_CHECK(vkWaitForFences(device_, 1, &fence_raw, VK_TRUE, UINT64_MAX));
}

VkDeviceSize Context::largest_device_local_heap() const {
    VkDeviceSize best = 0;
    for (uint32_t i = 0; i < memory_properties_.memoryHeapCount; ++i)
        if (memory_properties_.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
            best = std::max(best, memory_properties_.memoryHeaps[i].size);
    return best;
}

}  // namespace gpu
