#include "gpu/timer.h"

#include "gpu/check.h"

namespace gpu {

TimestampTimer::TimestampTimer(const Context& ctx, uint32_t max_scopes) : ctx_(&ctx), capacity_(max_scopes) {
    if (!ctx.timestamps_supported()) return;
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = 2 * max_scopes;
    VkQueryPool p;
    VK_CHECK(vkCreateQueryPool(ctx.device(), &info, nullptr, &p));
    VkDevice dev = ctx.device();
    pool_ = Unique<VkQueryPool>(p, [dev](VkQueryPool x) { vkDestroyQueryPool(dev, x, nullptr); });
}

void TimestampTimer::begin_frame(VkCommandBuffer cmd) {
    names_.clear();
    if (pool_) vkCmdResetQueryPool(cmd, pool_, 0, 2 * capacity_);
}

void TimestampTimer::begin(VkCommandBuffer cmd, std::string name) {
    if (names_.size() >= capacity_) throw VulkanError("TimestampTimer: more scopes than capacity", VK_ERROR_TOO_MANY_OBJECTS);
    if (pool_) vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, pool_, uint32_t(2 * names_.size()));
    names_.push_back(std::move(name));
}

void TimestampTimer::end(VkCommandBuffer cmd) {
    if (pool_) vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_BOTTOM_OF_PIPE_BIT, pool_, uint32_t(2 * names_.size() - 1));
}

std::vector<std::pair<std::string, double>> TimestampTimer::results() const {
    std::vector<std::pair<std::string, double>> out;
    if (!pool_ || names_.empty()) return out;
    std::vector<uint64_t> ticks(2 * names_.size());
    VK_CHECK(vkGetQueryPoolResults(ctx_->device(), pool_, 0, uint32_t(ticks.size()), ticks.size() * sizeof(uint64_t),
                                   ticks.data(), sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    const double ms_per_tick = ctx_->properties().limits.timestampPeriod * 1e-6;
    for (size_t i = 0; i < names_.size(); ++i)
        out.emplace_back(names_[i], double(ticks[2 * i + 1] - ticks[2 * i]) * ms_per_tick);
    return out;
}

double TimestampTimer::frame_ms() const {
    if (!pool_ || names_.empty()) return 0.0;
    uint64_t first = 0, last = 0;
    VK_CHECK(vkGetQueryPoolResults(ctx_->device(), pool_, 0, 1, sizeof(uint64_t), &first, sizeof(uint64_t),
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    VK_CHECK(vkGetQueryPoolResults(ctx_->device(), pool_, uint32_t(2 * names_.size() - 1), 1, sizeof(uint64_t), &last,
                                   sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    return double(last - first) * ctx_->properties().limits.timestampPeriod * 1e-6;
}

}  // namespace gpu
