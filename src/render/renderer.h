// The renderer: executes a FramePlan. It owns the GPU copies of the scene, the images the plan
// declares, the pipelines, and the per-pass timer. Images are created from the plan's resource
// declarations and each barrier derived from them (record()); what a pass draws is its kind's
// recorder (renderer.cpp, PassRecording).
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gpu/context.h"
#include "gpu/pipeline.h"
#include "gpu/resources.h"
#include "gpu/timer.h"
#include "render/frame_plan.h"
#include "scene/image_io.h"
#include "scene/scene.h"

namespace render {

struct PassTiming {
    std::string name;
    double ms = 0;
};

struct FrameResult {
    std::vector<PassTiming> timings;  // GPU time per pass, in plan order
    double frame_ms = 0;              // first pass start to last pass end
};

// Memory limits checked before allocating (README "Hardening").
inline constexpr uint64_t kMaxShadowMapBytes = uint64_t(512) << 20;  // all shadow maps: two 8192^2 D32
inline constexpr uint64_t kMaxGpuBytes = uint64_t(4) << 30;          // and at most 3/4 of the device-local heap

// The Vulkan format of a declared image format.
VkFormat vk_format(ImageFormat format);

class Renderer {
public:
    Renderer(gpu::Context& ctx, const Scene& scene);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    FramePlan plan(const RenderOptions& options) const;
    // Records, submits and waits for one frame of the plan.
    FrameResult render(const FramePlan& plan);
    // Records the plan into `cmd` (the viewer submits and presents itself). Call
    // finish_frame(plan) once the command buffer has completed.
    void record(VkCommandBuffer cmd, const FramePlan& plan);
    FrameResult finish_frame(const FramePlan& plan);

    ImageRgba32f read_hdr() { return read_resource(hdr_name()); }
    ImageRgba8 read_ldr();
    // Any image the last frame wrote or kept (names as in the plan), converted to float RGBA.
    ImageRgba32f read_resource(const std::string& name);
    std::vector<std::string> resource_names() const;
    gpu::Image& image(const std::string& name);

    const std::vector<ObjectStats>& stats() const { return stats_; }
    const Scene& scene() const { return scene_; }

    // Viewer: camera and light edits between frames. plan() and record() read both from the
    // scene each frame, so nothing else needs rebuilding.
    void set_camera(const Camera& camera) { scene_.camera = camera; }
    void set_light(size_t index, const Light& light) { scene_.lights.at(index) = light; }

private:
    struct GpuObject;
    struct Pipelines;
    struct PassRecording;  // one pass' recorder and the helpers recorders share (renderer.cpp)

    gpu::Image& ensure_image(const ResourceDesc& desc, VkImageUsageFlags usage);
    void create_images(const FramePlan& plan);
    void check_device_limits();
    void check_frame_memory(const FramePlan& plan) const;
    void update_uniforms(const FramePlan& plan);
    VkPipeline pipeline_for(const std::string& key, const std::function<gpu::GraphicsPipelineDesc()>& make);
    VkDescriptorSet object_set(const FramePlan& plan, const PlannedPass& pass, int object);
    VkDescriptorSet post_set(VkImageView source, VkSampler source_sampler, VkImageView stretch, uint32_t tap_block,
                             VkImageView seams = VK_NULL_HANDLE, VkImageView seam_distance = VK_NULL_HANDLE);
    GpuObject& seam_map(int object);  // the object's GPU data with its seam map made

    gpu::Context& ctx_;
    Scene scene_;
    std::vector<ObjectStats> stats_;
    std::vector<bool> stretch_ready_;
    std::vector<int> stretch_ready_pending_;  // stretch maps recorded this frame
    std::vector<std::array<uint32_t, 2>> surface_size_;  // per object: width, height of its baked surface atlas (0: none)
    std::vector<std::pair<int, std::array<uint32_t, 2>>> surface_pending_;  // surface atlases recorded this frame
    // What each light's shadow map was last drawn from (plan(): kept while unchanged).
    struct ShadowDrawn {
        bool valid = false;
        glm::mat4 light_clip{1.0f};
        int size = 0;
        int slot = -1;  // the shadow-map image it was drawn into
    };
    std::vector<ShadowDrawn> shadow_drawn_;
    std::vector<std::pair<int, ShadowDrawn>> shadow_pending_;  // shadow maps recorded this frame
    mutable ThinPartsMemo thin_parts_memo_;  // plan(): the transmission rule's ray casts, kept while camera and lights stay
    std::vector<glm::mat4> light_clip_;        // world -> light clip, per light, set by update_uniforms
    std::vector<float> diffuse_fresnel_;       // F_dr(eta) per object: fixed with the scene
    std::vector<std::array<glm::vec4, 16>> exit_factor_;  // kExitBins (gpu_types.h)  // sss::exit_radiance_factor table per object
    struct TransmitTable {  // per object, fixed with the scene (ObjectBlock's transmit_* fields)
        glm::vec4 step{0.0f};
        std::array<glm::vec4, 64> table{};  // kTransmitEntries (gpu_types.h)
    };
    std::vector<TransmitTable> transmit_;
    std::vector<std::unique_ptr<GpuObject>> objects_;
    std::map<std::string, gpu::Image> images_;
    std::unique_ptr<Pipelines> pipelines_;
    gpu::TimestampTimer timer_;
    uint64_t texture_bytes_ = 0;  // the scene's textures on the GPU
};

}  // namespace render
