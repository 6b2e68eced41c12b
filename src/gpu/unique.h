// Unique ownership of a Vulkan handle: one owner, destroyed exactly once, movable, not copyable.
// The destroy function captures whatever parent it needs (device, instance), so owners of
// several objects destroy them in reverse member order without a hand-written destroy list.
#pragma once

#include <functional>
#include <utility>

namespace gpu {

template <typename Handle>
class Unique {
public:
    using Destroy = std::function<void(Handle)>;
    Unique() = default;
    Unique(Handle h, Destroy destroy) : handle_(h), destroy_(std::move(destroy)) {}
    Unique(const Unique&) = delete;
    Unique& operator=(const Unique&) = delete;
    Unique(Unique&& o) noexcept : handle_(std::exchange(o.handle_, Handle{})), destroy_(std::move(o.destroy_)) {}
    Unique& operator=(Unique&& o) noexcept {
        if (this != &o) {
            reset();
            handle_ = std::exchange(o.handle_, Handle{});
            destroy_ = std::move(o.destroy_);
        }
        return *this;
    }
    ~Unique() { reset(); }

    void reset() {
        if (handle_ != Handle{} && destroy_) destroy_(handle_);
        handle_ = Handle{};
    }
    Handle get() const { return handle_; }
    operator Handle() const { return handle_; }
    explicit operator bool() const { return handle_ != Handle{}; }

private:
    Handle handle_{};
    Destroy destroy_;
};

}  // namespace gpu
