// Per-pass GPU timestamps: one query pair per named scope, read back after the frame.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/context.h"
#include "gpu/unique.h"

namespace gpu {

class TimestampTimer {
public:
    TimestampTimer(const Context& ctx, uint32_t max_scopes);
    // Resets the pool (record before any scope of the frame).
    void begin_frame(VkCommandBuffer cmd);
    void begin(VkCommandBuffer cmd, std::string name);
    void end(VkCommandBuffer cmd);
    // After the frame's fence: (name, milliseconds) per scope in recording order; empty when the
    // device has no timestamps.
    std::vector<std::pair<std::string, double>> results() const;
    // Milliseconds from the first scope's start to the last scope's end.
    double frame_ms() const;

private:
    const Context* ctx_;
    Unique<VkQueryPool> pool_;
    uint32_t capacity_;
    std::vector<std::string> names_;
};

}  // namespace gpu
