#include "render/renderer.h"
#include "scene/uv_seams.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/packing.hpp>

#include "gpu/check.h"
#include "render/gpu_types.h"
#include "sss/fresnel.h"

#include "shaders/blur.frag.h"
#include "shaders/dilate.frag.h"
#include "shaders/final.frag.h"
#include "shaders/final_screen.frag.h"
#include "shaders/screen_blur.frag.h"
#include "shaders/screen_accumulate.frag.h"
#include "shaders/screen_composite.frag.h"
#include "shaders/screen_downsample.frag.h"
#include "shaders/floor_copy.frag.h"
#include "shaders/fullscreen.vert.h"
#include "shaders/irradiance.frag.h"
#include "shaders/irradiance_atlas.frag.h"
#include "shaders/mesh_camera.vert.h"
#include "shaders/mesh_uv.vert.h"
#include "shaders/shadow.vert.h"
#include "shaders/stretch.frag.h"
#include "shaders/surface.frag.h"
#include "shaders/surface.vert.h"
#include "shaders/tonemap.frag.h"
#include "shaders/transmission.frag.h"
#include "shaders/transmission.vert.h"

static_assert(render::kExitBins == 16, "renderer.h sizes exit_factor_ with 16");
static_assert(render::kTransmitEntries == 64, "renderer.h sizes TransmitTable with 64");

namespace render {

namespace {

// The placeholders bound where a pass declares no image (black levels, unshadowed lights).
constexpr VkFormat kColorFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

// Layout, stage, access and usage flag of an image during a pass, from how the pass declares it.
struct ImageUse {
    VkImageLayout layout;
    VkPipelineStageFlags2 stage;
    VkAccessFlags2 access;
    VkImageUsageFlags usage;
};
ImageUse image_use(Access a, bool write) {
    constexpr VkPipelineStageFlags2 depth_tests =
        VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
    switch (a) {
        case Access::Sampled:
            return {VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                    VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_USAGE_SAMPLED_BIT};
        case Access::ColorAttachment:
            return {VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                    // A written target may also be loaded (the screen-space passes add to what is there).
                    write ? VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT
                          : VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT,
                    VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT};
        case Access::DepthAttachment:  // written: cleared and tested; read: the depth test only
            return {VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, depth_tests,
                    VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | (write ? VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT : 0),
                    VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT};
        case Access::Storage:
            return {VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                    VK_ACCESS_2_SHADER_STORAGE_READ_BIT | (write ? VK_ACCESS_2_SHADER_WRITE_BIT : 0),
                    VK_IMAGE_USAGE_STORAGE_BIT};
        case Access::Transfer:
            return {write ? VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                    VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, write ? VK_ACCESS_2_TRANSFER_WRITE_BIT : VK_ACCESS_2_TRANSFER_READ_BIT,
                    VkImageUsageFlags(write ? VK_IMAGE_USAGE_TRANSFER_DST_BIT : VK_IMAGE_USAGE_TRANSFER_SRC_BIT)};
    }
    throw gpu::VulkanError("unknown image access", VK_ERROR_UNKNOWN);
}

std::string describe(const ResourceDesc& r) {
    return r.name + " (" + image_format_name(r.format) + " " + std::to_string(r.width) + "x" + std::to_string(r.height) + ")";
}
constexpr uint32_t kTapBlockStride = 512;  // >= sizeof(TapBlock) and any minUniformBufferOffsetAlignment
constexpr uint32_t kMaxTapBlocks = 128;
constexpr uint32_t kMaxSetsPerFrame = 512;

template <size_t N>
std::span<const uint32_t> spv(const uint32_t (&a)[N]) {
    return {a, N};
}

std::vector<VkVertexInputBindingDescription> mesh_bindings() { return {{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX}}; }
std::vector<VkVertexInputAttributeDescription> mesh_attributes() {
    return {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, uint32_t(offsetof(Vertex, position))},
            {1, 0, VK_FORMAT_R32G32B32_SFLOAT, uint32_t(offsetof(Vertex, normal))},
            {2, 0, VK_FORMAT_R32G32B32A32_SFLOAT, uint32_t(offsetof(Vertex, tangent))},
            {3, 0, VK_FORMAT_R32G32_SFLOAT, uint32_t(offsetof(Vertex, uv))}};
}

VkRenderingAttachmentInfo attachment(VkImageView view, VkImageLayout layout, VkClearValue clear) {
    VkRenderingAttachmentInfo a{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    a.imageView = view;
    a.imageLayout = layout;
    a.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    a.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    a.clearValue = clear;
    return a;
}

// Dynamic rendering into `colors` (cleared to clear_color) and an optional depth attachment,
// cleared to 1 or, with load_depth, kept as it is and only tested against (the irradiance pass
// over the baked surface's mask).
// Colours after the first are cleared to 0, or, with clear_rects, only within those rectangles
// (PlannedPass::clear_rects). With a rect (x, y, width, height; width 0: the whole image) only
// those pixels are touched, and load_color keeps what the colour images hold there (the
// screen-space passes: cost follows the object's pixels, other objects' pixels are kept).
void begin_rendering(VkCommandBuffer cmd, const std::vector<gpu::Image*>& colors, gpu::Image* depth,
                     VkClearColorValue clear_color, bool load_depth = false, std::array<uint32_t, 4> rect = {0, 0, 0, 0},
                     bool load_color = false, const std::vector<std::array<uint32_t, 4>>& clear_rects = {}) {
    const VkExtent2D extent = colors.size() ? colors.front()->extent() : depth->extent();
    std::vector<VkRenderingAttachmentInfo> c;
    VkRenderingAttachmentInfo d{};
    VkRenderingInfo info{VK_STRUCTURE_TYPE_RENDERING_INFO};
    info.renderArea = rect[2] ? VkRect2D{{int32_t(rect[0]), int32_t(rect[1])}, {rect[2], rect[3]}} : VkRect2D{{0, 0}, extent};
    info.layerCount = 1;
    for (gpu::Image* color : colors) {
        VkClearValue v{};
        if (c.empty()) v.color = clear_color;
        c.push_back(attachment(color->view(), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, v));
        if (c.size() > 1 && !clear_rects.empty()) c.back().loadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
        if (load_color) c.back().loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    }
    info.colorAttachmentCount = uint32_t(c.size());
    info.pColorAttachments = c.data();
    if (depth) {
        VkClearValue v{};
        v.depthStencil = {1.0f, 0};
        d = attachment(depth->view(), VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, v);
        if (load_depth) {
            d.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
            d.storeOp = VK_ATTACHMENT_STORE_OP_NONE;  // read only: no write access to synchronise
        }
        info.pDepthAttachment = &d;
    }
    vkCmdBeginRendering(cmd, &info);
    if (c.size() > 1 && !clear_rects.empty() && !load_color) {
        std::vector<VkClearAttachment> targets;
        for (uint32_t i = 1; i < uint32_t(c.size()); ++i) targets.push_back({VK_IMAGE_ASPECT_COLOR_BIT, i, VkClearValue{}});
        std::vector<VkClearRect> rects;
        for (const auto& r : clear_rects)
            if (r[2] && r[3]) rects.push_back({{{int32_t(r[0]), int32_t(r[1])}, {r[2], r[3]}}, 0, 1});
        if (!rects.empty()) vkCmdClearAttachments(cmd, uint32_t(targets.size()), targets.data(), uint32_t(rects.size()), rects.data());
    }
    VkViewport vp{0, 0, float(extent.width), float(extent.height), 0, 1};
    VkRect2D sc = info.renderArea;
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &sc);
}

glm::vec4 rgb4(const sss::Rgb& c, float w = 0) { return {float(c[0]), float(c[1]), float(c[2]), w}; }

glm::vec3 any_perpendicular_up(glm::vec3 dir) {
    return std::abs(dir.y) < 0.99f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
}

// World -> light clip matrix (depth in [0, 1]) and the world size of one shadow texel at the scene.
std::pair<glm::mat4, float> light_matrix(const Light& light, const SceneBounds& b, int index) {
    const float R = b.radius * 1.05f;
    if (light.type == LightType::Directional) {
        const glm::vec3 dir = glm::normalize(light.direction);
        const glm::mat4 view = glm::lookAt(b.center - dir * 2.0f * R, b.center, any_perpendicular_up(dir));
        return {glm::ortho(-R, R, -R, R, 0.0f, 4.0f * R) * view, 2.0f * R / light.shadow_map_size};
    }
    const float dist = glm::length(b.center - light.position);
    if (dist <= R)
        throw SceneError("lights[" + std::to_string(index) +
                         "]: a point or spot light inside the scene bounds cannot cast shadows (no cube shadow maps)");
    const glm::vec3 dir = light.type == LightType::Spot ? glm::normalize(light.direction)
                                                        : glm::normalize(b.center - light.position);
    float half_angle = std::asin(std::min(R / dist, 0.999f));
    if (light.type == LightType::Spot) half_angle = std::min(half_angle + std::abs(glm::dot(dir, glm::normalize(b.center - light.position)) - 1.0f) + glm::radians(light.outer_cone_deg), glm::radians(89.0f));
    const float near = std::max(dist - R, 1e-3f * R), far = dist + R;
    const glm::mat4 view = glm::lookAt(light.position, light.position + dir, any_perpendicular_up(dir));
    return {glm::perspective(2.0f * half_angle, 1.0f, near, far) * view,
            2.0f * dist * std::tan(half_angle) / light.shadow_map_size};
}

}  // namespace

struct Renderer::GpuObject {
    gpu::Buffer vertices, indices;
    gpu::Buffer thickness;  // float per vertex: inward-normal thickness in mm (transmission pass)
    uint32_t index_count = 0;
    // The triangles light enters through (without those buried inside another closed part of the
    // mesh, ObjectStats::buried_vertices): what is drawn into the irradiance atlas. Empty: all.
    gpu::Buffer receiving_indices;
    uint32_t receiving_count = 0;
    std::unique_ptr<gpu::Image> albedo, normal, specular;
    // The seam map (uv_seams.h) and each texel's distance to the nearest seam, made on the first
    // blur that crosses seams.
    std::unique_ptr<gpu::Image> seams, seam_distance;
    gpu::Buffer uniforms;
};

struct Renderer::Pipelines {
    gpu::Unique<VkDescriptorSetLayout> mesh_set, post_set, screen_set;
    gpu::Unique<VkPipelineLayout> mesh_layout, post_layout, shadow_layout, screen_layout;
    std::map<std::string, gpu::Unique<VkPipeline>> cache;
    gpu::Unique<VkDescriptorPool> pool;
    gpu::Unique<VkSampler> linear_clamp, linear_border, nearest_clamp, shadow_compare, linear_repeat;
    std::unique_ptr<gpu::Image> white, black, depth_one;
    gpu::Buffer frame_uniforms, taps;
};

Renderer::Renderer(gpu::Context& ctx, const Scene& scene)
    : ctx_(ctx), scene_(scene), stats_(compute_scene_stats(scene)), stretch_ready_(scene.objects.size(), false),
      surface_size_(scene.objects.size(), std::array<uint32_t, 2>{0, 0}), shadow_drawn_(scene.lights.size()), timer_(ctx, 256) {
    if (scene_.lights.size() > size_t(kMaxLights))
        throw SceneError(scene_.origin + ": lights: at most " + std::to_string(kMaxLights) + " lights are supported");
    const SceneBounds bounds = scene_bounds(stats_);
    for (int l = 0; l < int(scene_.lights.size()); ++l)
        if (scene_.lights[l].cast_shadows) light_matrix(scene_.lights[l], bounds, l);  // validates placement
    check_device_limits();
    for (const auto& o : scene_.objects)
        if (o.material.profile && o.material.profile->gaussians.size() > size_t(kMaxLevels))
            throw SceneError(o.material.profile_origin + ": gaussians: at most " + std::to_string(kMaxLevels) +
                             " Gaussians are supported by the renderer");

    auto p = std::make_unique<Pipelines>();
    const gpu::DescriptorBinding mesh_bindings_desc[] = {
        {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER},
        {1, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER},
        {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER},
        {3, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER},
        {4, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER},
        {5, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, uint32_t(kMaxLights)},
        {6, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, uint32_t(kMaxLights)},
        {7, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, uint32_t(kMaxLevels)},
        {8, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, uint32_t(kSurfaceAttachments)},
        {9, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER},  // transmitted_tex
    };
    p->mesh_set = gpu::make_descriptor_set_layout(ctx, mesh_bindings_desc);
    const gpu::DescriptorBinding post_bindings_desc[] = {
        {0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER},
        {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER},
        {2, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER},
        {3, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER},  // seam_tex (blur)
        {4, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER},  // seam_distance_tex (blur)
    };
    p->post_set = gpu::make_descriptor_set_layout(ctx, post_bindings_desc);
    const gpu::DescriptorBinding screen_bindings_desc[] = {
        {0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER},
        {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER},
        {2, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER},
        {3, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER},
        {4, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, uint32_t(kMaxLevels)},
        {5, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, uint32_t(kMaxLevels)},
    };
    p->screen_set = gpu::make_descriptor_set_layout(ctx, screen_bindings_desc);
    VkDescriptorSetLayout ss = p->screen_set;
    p->screen_layout = gpu::make_pipeline_layout(ctx, std::span(&ss, 1), sizeof(ScreenPush));
    VkDescriptorSetLayout ms = p->mesh_set, ps = p->post_set;
    p->mesh_layout = gpu::make_pipeline_layout(ctx, std::span(&ms, 1), sizeof(glm::vec4));
    p->post_layout = gpu::make_pipeline_layout(ctx, std::span(&ps, 1), sizeof(PostPush));
    p->shadow_layout = gpu::make_pipeline_layout(ctx, {}, sizeof(glm::mat4));
    p->pool = gpu::make_descriptor_pool(ctx, kMaxSetsPerFrame);
    p->linear_clamp = gpu::make_sampler(ctx, VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE);
    p->linear_border = gpu::make_sampler(ctx, VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER);
    p->nearest_clamp = gpu::make_sampler(ctx, VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE);
    p->shadow_compare = gpu::make_sampler(ctx, VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER, true);
    // Material textures: trilinear over their mip chains (a distant head does not alias its maps).
    p->linear_repeat = gpu::make_sampler(ctx, VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_REPEAT, false, true);

    const uint8_t white[4] = {255, 255, 255, 255};
    p->white = std::make_unique<gpu::Image>(ctx, gpu::ImageDesc{"white", VK_FORMAT_R8G8B8A8_UNORM, 1, 1,
                                                                VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT});
    gpu::upload_image(ctx, *p->white, white, 4);
    const uint16_t zero[4] = {0, 0, 0, 0};
    p->black = std::make_unique<gpu::Image>(ctx, gpu::ImageDesc{"black", kColorFormat, 1, 1,
                                                                VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT});
    gpu::upload_image(ctx, *p->black, zero, 8);
    const float one = 1.0f;
    p->depth_one = std::make_unique<gpu::Image>(ctx, gpu::ImageDesc{"depth-one", kDepthFormat, 1, 1,
                                                                    VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT});
    gpu::upload_image(ctx, *p->depth_one, &one, 4);
    p->frame_uniforms = gpu::Buffer(ctx, sizeof(FrameBlock), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
    p->taps = gpu::Buffer(ctx, kTapBlockStride * kMaxTapBlocks, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
    pipelines_ = std::move(p);

    // Meshes and textures to the GPU.
    for (const auto& o : scene_.objects) {
        auto g = std::make_unique<GpuObject>();
        const auto& m = o.mesh;
        const size_t vbytes = m.vertices.size() * sizeof(Vertex), ibytes = m.indices.size() * sizeof(uint32_t);
        g->vertices = gpu::Buffer(ctx, vbytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, true);
        g->vertices.write(m.vertices.data(), vbytes);
        g->indices = gpu::Buffer(ctx, ibytes, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, true);
        g->indices.write(m.indices.data(), ibytes);
        g->index_count = uint32_t(m.indices.size());
        if (const auto& buried = stats_[objects_.size()].buried_vertices; stats_[objects_.size()].buried_triangle_count() > 0) {
            std::vector<uint32_t> receiving;
            for (size_t t = 0; t < buried.size(); ++t)
                if (buried[t] < 3) receiving.insert(receiving.end(), m.indices.begin() + 3 * t, m.indices.begin() + 3 * t + 3);
            g->receiving_indices = gpu::Buffer(ctx, std::max<size_t>(receiving.size(), 1) * sizeof(uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT, true);
            g->receiving_indices.write(receiving.data(), receiving.size() * sizeof(uint32_t));
            g->receiving_count = uint32_t(receiving.size());
        }
        {
            // Open meshes (no opposite face) get a thickness beyond any table: no transmission.
            std::vector<float> t(m.vertices.size(), 1e9f);
            const auto& samples = stats_[objects_.size()].thickness.samples;
            for (size_t i = 0; i < t.size() && i < samples.size(); ++i)
                if (std::isfinite(samples[i].thickness_mm)) t[i] = samples[i].thickness_mm;
            g->thickness = gpu::Buffer(ctx, std::max<size_t>(t.size(), 1) * sizeof(float), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, true);
            g->thickness.write(t.data(), t.size() * sizeof(float));
        }
        auto upload = [&](const std::optional<Image8>& img, bool srgb) -> std::unique_ptr<gpu::Image> {
            if (!img) return nullptr;
            const VkFormat format = srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM;
            // Full mip chain, made on upload by blits (one level where the format cannot be blitted).
            const uint32_t levels = gpu::can_blit_mipmaps(ctx, format)
                                        ? gpu::full_mip_levels(uint32_t(img->width), uint32_t(img->height))
                                        : 1;
            texture_bytes_ += levels > 1 ? img->rgba.size() / 3 * 4 : img->rgba.size();  // the chain adds <= 1/3
            auto out = std::make_unique<gpu::Image>(
                ctx, gpu::ImageDesc{img->origin, format, uint32_t(img->width), uint32_t(img->height),
                                    VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                                        VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                    levels});
            gpu::upload_image(ctx, *out, img->rgba.data(), img->rgba.size());
            return out;
        };
        g->albedo = upload(o.material.albedo_texture, true);
        g->normal = upload(o.material.normal_texture, false);
        g->specular = upload(o.material.specular_texture, false);
        g->uniforms = gpu::Buffer(ctx, sizeof(ObjectBlock), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
        objects_.push_back(std::move(g));
        diffuse_fresnel_.push_back(float(sss::diffuse_fresnel_reflectance_exact(o.material.eta)));
        // Exit-radiance table (fixed with the scene): the physics library's one definition,
        // sampled at the shader's bin centres; a profile without a transport table (or no profile)
        // gives the diffusion formula at the material's eta.
        const sss::DiffusionProfile exit_source = sss::exit_source(o.material.profile, o.material.eta);
        std::array<glm::vec4, kExitBins> table{};
        for (int j = 0; j < kExitBins; ++j)
            for (int c = 0; c < 3; ++c) table[j][c] = float(sss::exit_radiance_factor(exit_source, c, (j + 0.5) / kExitBins));
        exit_factor_.push_back(table);
        // Transmittance table (fixed with the scene): the profile's T_c(d), resampled to the
        // shader's kTransmitEntries on the same [0, thickness_max] grid, divided by R_c.
        TransmitTable tt{};
        if (o.material.profile && o.material.profile->transmittance) {
            const sss::TransmittanceTable& t = *o.material.profile->transmittance;
            const sss::Rgb R = o.material.profile->weight_sum();
            for (int c = 0; c < 3; ++c) {
                if (!(t.thickness_max_mm[c] > 0) || !(R[c] > 0)) continue;
                tt.step[c] = float(t.thickness_max_mm[c] / (kTransmitEntries - 1));
                for (int j = 0; j < kTransmitEntries; ++j)
                    tt.table[j][c] = float(t.evaluate(c, t.thickness_max_mm[c] * j / (kTransmitEntries - 1)) / R[c]);
            }
        }
        transmit_.push_back(tt);
    }
}

namespace {

std::string mib_str(uint64_t bytes) { return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB"; }

// GPU memory the renderer may plan for: kMaxGpuBytes, and 3/4 of the largest device-local heap.
uint64_t memory_budget(const gpu::Context& ctx) {
    const uint64_t heap = ctx.largest_device_local_heap();
    return std::min<uint64_t>(kMaxGpuBytes, heap ? heap / 4 * 3 : kMaxGpuBytes);
}

}  // namespace

// Refused before anything is allocated: what the device cannot hold (its image size limit) and
// what would only crawl (shadow maps beyond kMaxShadowMapBytes), with one line naming the limit.
void Renderer::check_device_limits() {
    const uint32_t max_side = ctx_.properties().limits.maxImageDimension2D;
    if (ctx_.properties().limits.maxColorAttachments < uint32_t(kSurfaceAttachments))
        throw SceneError("the device (" + ctx_.device_name() + ") has " +
                         std::to_string(ctx_.properties().limits.maxColorAttachments) + " colour attachments, the surface bake needs " +
                         std::to_string(kSurfaceAttachments));
    for (size_t i = 0; i < scene_.objects.size(); ++i) {
        const Object& o = scene_.objects[i];
        for (size_t k = 0; k < i; ++k)  // image names in the plan carry the object's name
            if (scene_.objects[k].name == o.name)
                throw SceneError(scene_.origin + ": objects[" + std::to_string(i) + "]: name \"" + o.name +
                                 "\" is already used by objects[" + std::to_string(k) + "] (names must be unique)");
        for (const auto* img : {&o.material.albedo_texture, &o.material.normal_texture, &o.material.specular_texture})
            if (*img && (uint32_t((*img)->width) > max_side || uint32_t((*img)->height) > max_side))
                throw SceneError((*img)->origin + ": texture is " + std::to_string((*img)->width) + "x" +
                                 std::to_string((*img)->height) + ", larger than the device's limit of " +
                                 std::to_string(max_side) + " texels a side (" + ctx_.device_name() + ")");
    }
    uint64_t textures = 0;  // RGBA8, uploaded by the constructor right after this check
    for (const Object& o : scene_.objects)
        for (const auto* img : {&o.material.albedo_texture, &o.material.normal_texture, &o.material.specular_texture})
            if (*img) textures += uint64_t((*img)->width) * uint64_t((*img)->height) * 4 / 3 * 4;  // RGBA8 + mip chain
    const uint64_t budget = memory_budget(ctx_);
    if (textures > budget)
        throw SceneError(scene_.origin + ": textures need " + mib_str(textures) + " of GPU memory, more than the limit of " +
                         mib_str(budget) + " (" + ctx_.device_name() + ")");
    uint64_t shadow_bytes = 0;
    for (const Light& l : scene_.lights)
        if (l.cast_shadows) {
            if (uint32_t(l.shadow_map_size) > max_side)
                throw SceneError(scene_.origin + ": lights: shadow_map_size " + std::to_string(l.shadow_map_size) +
                                 " is larger than the device's limit of " + std::to_string(max_side));
            shadow_bytes += uint64_t(l.shadow_map_size) * uint64_t(l.shadow_map_size) * 4;  // D32
        }
    if (shadow_bytes > kMaxShadowMapBytes)
        throw SceneError(scene_.origin + ": lights: shadow maps need " + mib_str(shadow_bytes) + ", more than the limit of " +
                         mib_str(kMaxShadowMapBytes) + " (use smaller shadow_map_size or fewer shadowed lights)");
}

// Every image of the frame before any is made: sizes against the device limit, and the sum
// (frame targets, shadow maps, atlases, blur levels, textures) against the memory budget.
void Renderer::check_frame_memory(const FramePlan& plan) const {
    const uint32_t max_side = std::min(ctx_.properties().limits.maxImageDimension2D,
                                       std::min(ctx_.properties().limits.maxFramebufferWidth,
                                                ctx_.properties().limits.maxFramebufferHeight));
    std::map<std::string, uint64_t> bytes;  // per image name: what this frame needs
    for (const auto& [name, img] : images_)
        bytes[name] = uint64_t(img.desc().width) * img.desc().height * gpu::bytes_per_pixel(img.desc().format);
    for (const auto& pass : plan.passes) {
        if (pass.width > max_side || pass.height > max_side)
            throw gpu::VulkanError("pass " + pass.name + " is " + std::to_string(pass.width) + "x" + std::to_string(pass.height) +
                                       ", larger than the device's limit of " + std::to_string(max_side) + " (" +
                                       ctx_.device_name() + ")",
                                   VK_ERROR_FORMAT_NOT_SUPPORTED);
        for (const auto& w : pass.writes)
            bytes[w.name] = uint64_t(w.width) * w.height * gpu::bytes_per_pixel(vk_format(w.format));
    }
    uint64_t total = texture_bytes_ + uint64_t(plan.options.width) * plan.options.height * 4;  // + read-back staging
    for (const auto& [name, b] : bytes) total += b;
    const uint64_t budget = memory_budget(ctx_);
    if (total > budget)
        throw gpu::VulkanError("the frame needs about " + mib_str(total) + " of GPU memory (" + std::to_string(plan.options.width) +
                                   "x" + std::to_string(plan.options.height) + " frame, shadow maps, atlases, textures), more than the limit of " +
                                   mib_str(budget) + " (" + ctx_.device_name() + ")",
                               VK_ERROR_OUT_OF_DEVICE_MEMORY);
}

Renderer::~Renderer() {
    if (ctx_.device()) vkDeviceWaitIdle(ctx_.device());
}

FramePlan Renderer::plan(const RenderOptions& options) const {
    PlanState state{stretch_ready_, surface_size_, {}, &thin_parts_memo_};
    // A shadow map is kept while what it was drawn from is unchanged: the light's matrix and map
    // size (the casters' meshes and model matrices are fixed for the renderer's life; deforming
    // meshes count as moved every frame).
    const bool casters_static =
        std::all_of(scene_.objects.begin(), scene_.objects.end(), [](const Object& o) { return o.is_static; });
    const SceneBounds b = scene_bounds(stats_);
    int slot = 0;  // the plan gives shadow-map slots to the shadowed lights in order
    for (int l = 0; l < int(scene_.lights.size()); ++l) {
        bool ready = false;
        const ShadowDrawn& d = shadow_drawn_.at(l);
        if (casters_static && d.valid && scene_.lights[l].cast_shadows) {
            try {
                ready = d.light_clip == light_matrix(scene_.lights[l], b, l).first &&
                        d.size == scene_.lights[l].shadow_map_size && d.slot == slot;
            } catch (const SceneError&) {  // a light moved inside the bounds: record() reports it
            }
        }
        state.shadow_ready.push_back(ready);
        if (scene_.lights[l].cast_shadows) ++slot;
    }
    return make_frame_plan(scene_, stats_, options, state);
}

VkFormat vk_format(ImageFormat format) {
    switch (format) {
        case ImageFormat::Rgba16f: return VK_FORMAT_R16G16B16A16_SFLOAT;
        case ImageFormat::Rgba32f: return VK_FORMAT_R32G32B32A32_SFLOAT;
        case ImageFormat::Rgba8: return VK_FORMAT_R8G8B8A8_UNORM;
        case ImageFormat::Depth32f: return VK_FORMAT_D32_SFLOAT;
    }
    throw gpu::VulkanError("unknown image format", VK_ERROR_FORMAT_NOT_SUPPORTED);
}

static bool image_matches(const gpu::Image& img, const ResourceDesc& d, VkImageUsageFlags usage) {
    return img.desc().format == vk_format(d.format) && img.desc().width == d.width && img.desc().height == d.height &&
           (img.desc().usage & usage) == usage;
}

gpu::Image& Renderer::ensure_image(const ResourceDesc& d, VkImageUsageFlags usage) {
    auto it = images_.find(d.name);
    if (it != images_.end() && image_matches(it->second, d, usage)) return it->second;
    if (it != images_.end()) {
        vkDeviceWaitIdle(ctx_.device());
        images_.erase(it);
    }
    return images_.emplace(d.name, gpu::Image(ctx_, gpu::ImageDesc{d.name, vk_format(d.format), d.width, d.height, usage}))
        .first->second;
}

// Every image of the frame from the plan's declarations alone: one format and size per name
// (a plan that declares two is refused), usage the union of the plan's uses of it, plus
// TRANSFER_SRC (read_resource, the viewer's blit) and, for kept images, SAMPLED (a later frame
// may sample what this one only writes). An image read before any pass of the frame writes it
// must be a kept one that an earlier frame made as declared.
void Renderer::create_images(const FramePlan& plan) {
    struct Declared {
        ResourceDesc desc;
        VkImageUsageFlags usage = VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
        bool written = false;
    };
    std::map<std::string, Declared> declared;
    std::vector<std::string> order;
    auto declare = [&](const PlannedPass& pass, const ResourceDesc& r, bool write) {
        auto [it, fresh] = declared.try_emplace(r.name, Declared{r});
        Declared& d = it->second;
        if (fresh) order.push_back(r.name);
        if (d.desc.format != r.format || d.desc.width != r.width || d.desc.height != r.height || d.desc.kept != r.kept)
            throw gpu::VulkanError("pass " + pass.name + " declares " + describe(r) + ", an earlier pass " + describe(d.desc),
                                   VK_ERROR_FORMAT_NOT_SUPPORTED);
        if (!write && !d.written && !r.kept)
            throw gpu::VulkanError("pass " + pass.name + " reads " + r.name + " before any pass of the frame writes it",
                                   VK_ERROR_UNKNOWN);
        d.usage |= image_use(r.access, write).usage | (r.kept ? VK_IMAGE_USAGE_SAMPLED_BIT : 0);
        d.written = d.written || write;
    };
    for (const auto& pass : plan.passes) {
        for (const auto& r : pass.reads) declare(pass, r, false);
        for (const auto& w : pass.writes) declare(pass, w, true);
    }
    for (const auto& name : order) {
        const Declared& d = declared.at(name);
        if (d.written) {
            ensure_image(d.desc, d.usage);
            continue;
        }
        const auto it = images_.find(name);
        if (it == images_.end() || !image_matches(it->second, d.desc, d.usage))
            throw gpu::VulkanError("the plan reads the kept image " + describe(d.desc) +
                                       (it == images_.end() ? ", which no earlier frame made" : ", which an earlier frame made differently"),
                                   VK_ERROR_UNKNOWN);
    }
}

gpu::Image& Renderer::image(const std::string& name) {
    auto it = images_.find(name);
    if (it == images_.end()) throw gpu::VulkanError("no image named '" + name + "' in this frame", VK_ERROR_UNKNOWN);
    return it->second;
}

std::vector<std::string> Renderer::resource_names() const {
    std::vector<std::string> n;
    for (const auto& [k, v] : images_) n.push_back(k);
    return n;
}

VkPipeline Renderer::pipeline_for(const std::string& key, const std::function<gpu::GraphicsPipelineDesc()>& make) {
    auto it = pipelines_->cache.find(key);
    if (it != pipelines_->cache.end()) return it->second;
    return pipelines_->cache.emplace(key, gpu::make_graphics_pipeline(ctx_, make())).first->second;
}

void Renderer::update_uniforms(const FramePlan& plan) {
    const RenderOptions& o = plan.options;
    const Camera& cam = scene_.camera;
    const SceneBounds b = scene_bounds(stats_);
    light_clip_.assign(scene_.lights.size(), glm::mat4(1.0f));
    FrameBlock f{};
    f.view_proj = camera_view_proj(cam, b, o.width, o.height);
    // Orthographic: every view ray is parallel, so V is the camera's direction, not the way to
    // its position (which would make Fresnel and specular depend on where the camera sits).
    f.camera_position = cam.orthographic ? glm::vec4(glm::normalize(cam.position - cam.target), 0)
                                         : glm::vec4(cam.position, 1);
    f.ambient = glm::vec4(scene_.ambient, 0);
    f.camera_forward = glm::vec4(glm::normalize(cam.target - cam.position), 0);
    f.counts = glm::ivec4(int(scene_.lights.size()), 0, 0, 0);
    for (int l = 0; l < int(scene_.lights.size()); ++l) {
        const Light& light = scene_.lights[l];
        LightData& d = f.lights[l];
        d.color = glm::vec4(light.color * light.intensity, float(int(light.type)));
        int slot = -1;
        for (int s = 0; s < int(plan.shadowed_lights.size()); ++s)
            if (plan.shadowed_lights[s] == l) slot = s;
        d.position = glm::vec4(light.position, float(slot));
        d.direction = glm::vec4(glm::normalize(light.direction), std::cos(glm::radians(light.outer_cone_deg)));
        d.params = glm::vec4(std::cos(glm::radians(light.inner_cone_deg)), 0, 0, 0);
        if (slot >= 0) {
            auto [m, texel] = light_matrix(light, b, l);
            d.shadow_matrix = light_clip_[l] = m;
            d.shadow_inverse = glm::inverse(m);
            d.params.y = texel;  // PCF tap spacing and the acne bias along L (shaders/common.glsl)
        }
    }
    pipelines_->frame_uniforms.write(&f, sizeof(f));

    for (int oi = 0; oi < int(scene_.objects.size()); ++oi) {
        const Object& obj = scene_.objects[oi];
        const Material& m = obj.material;
        const ObjectPlan& op = plan.objects[oi];
        ObjectBlock ob{};
        ob.model = obj.model;
        ob.normal_matrix = glm::mat4(glm::transpose(glm::inverse(glm::mat3(obj.model))));
        // Without a profile all albedo is applied at once (mix irrelevant: a^m a^(1-m) = a).
        const float mix = m.profile ? m.pre_scatter_mix : 0.0f;
        ob.pre_albedo = glm::vec4(glm::pow(m.albedo, glm::vec3(mix)), mix);
        ob.post_albedo = glm::vec4(glm::pow(m.albedo, glm::vec3(1.0f - mix)), 0.0f);
        ob.material = glm::vec4(m.roughness, m.specular_intensity, m.eta,
                                diffuse_fresnel_[oi]);
        // y: 1 / J_typ, the atlas' typical mm^2 of surface per unit uv area, so the irradiance's
        // alpha (coverage times the texel's area, irradiance.frag) stays near 1; 0: unit area
        // (stretch correction off).
        const double j_typ = stats_[oi].mm_per_uv_u * stats_[oi].mm_per_uv_v;
        ob.misc = glm::vec4(1.0f / obj.world_units_per_mm,
                            plan.options.stretch_correction && j_typ > 0 ? float(1.0 / j_typ) : 0.0f, float(oi + 1), 0);
        ob.unblurred_weight = rgb4(op.texture_space ? op.unblurred_weight : op.total_reflectance);
        for (int k = 0; k < int(op.levels.size()); ++k) ob.level_weight[k] = rgb4(op.levels[k].weight);
        for (int j = 0; j < kExitBins; ++j) ob.exit_factor[j] = exit_factor_[oi][j];
        ob.area_weight = glm::vec4(stats_[oi].mm_per_uv_u > 0 ? float(1.0 / stats_[oi].mm_per_uv_u) : 0.0f,
                                   stats_[oi].mm_per_uv_v > 0 ? float(1.0 / stats_[oi].mm_per_uv_v) : 0.0f,
                                   op.irradiance_area_exponent[0], op.irradiance_area_exponent[1]);
        for (int k = 0; k < int(op.narrow.size()) && k < kMaxNarrow; ++k)
            ob.narrow_term[k] = rgb4(op.narrow[k].weight, float(op.narrow[k].drawn_sigma_mm));
        ob.transmit_step = transmit_[oi].step;
        for (int l : op.transmission_lights) ob.transmit_lights[l] = 1.0f;
        for (int j = 0; j < kTransmitEntries; ++j) ob.transmit_table[j] = transmit_[oi].table[j];
        objects_[oi]->uniforms.write(&ob, sizeof(ob));
    }
}

// The mesh passes' descriptor set for object `oi`: each image slot is bound to what the pass
// declares it reads (the plan's names), else to a placeholder (black, or depth 1: unshadowed).
VkDescriptorSet Renderer::object_set(const FramePlan& plan, const PlannedPass& pass, int oi) {
    auto& P = *pipelines_;
    VkDescriptorSet set = gpu::allocate_descriptor_set(ctx_, P.pool, P.mesh_set);
    const GpuObject& g = *objects_[oi];
    gpu::write_uniform_buffer(ctx_, set, 0, P.frame_uniforms.get(), sizeof(FrameBlock));
    gpu::write_uniform_buffer(ctx_, set, 1, g.uniforms.get(), sizeof(ObjectBlock));
    gpu::write_image(ctx_, set, 2, 0, (g.albedo ? g.albedo : P.white)->view(), P.linear_repeat);
    gpu::write_image(ctx_, set, 3, 0, (g.normal ? g.normal : P.white)->view(), P.linear_repeat);
    gpu::write_image(ctx_, set, 4, 0, (g.specular ? g.specular : P.white)->view(), P.linear_repeat);
    auto declared = [&](const std::string& name) { return pass.find_read(name) != nullptr; };
    for (int s = 0; s < kMaxLights; ++s) {
        VkImageView v = declared(shadow_map_name(s)) ? image(shadow_map_name(s)).view() : P.depth_one->view();
        // Both passes filter over their footprint with bilinear compares (shadow_visibility).
        gpu::write_image(ctx_, set, 5, s, v, P.shadow_compare);
        gpu::write_image(ctx_, set, 6, s, v, P.nearest_clamp);  // depth values: thickness along the light
    }
    const ObjectPlan& op = plan.objects[oi];
    const Object& obj = scene_.objects[oi];
    // Camera levels: the blurred levels.
    for (int k = 0; k < kMaxLevels; ++k) {
        const std::string name = !op.texture_space || k >= op.camera_level_count() ? std::string() : level_name(obj, k);
        gpu::write_image(ctx_, set, 7, k, declared(name) ? image(name).view() : P.black->view(), P.linear_border);
    }
    const std::string transmitted = transmitted_name(obj);
    gpu::write_image(ctx_, set, 9, 0, declared(transmitted) ? image(transmitted).view() : P.black->view(), P.linear_border);
    // The baked surface (read with texelFetch).
    for (int a = 0; a < kSurfaceAttachments; ++a) {
        const std::string name = surface_name(obj, a);
        gpu::write_image(ctx_, set, 8, a, declared(name) ? image(name).view() : P.black->view(), P.nearest_clamp);
    }
    return set;
}

// The object's seam map on the GPU, made from its UVs on first use (uv_seams.h). Taps may leave a
// chart by up to 3.5 sigma of the widest Gaussian; the map reaches that far (in uv, at the atlas'
// smaller typical stretch), at most a quarter of the atlas.
Renderer::GpuObject& Renderer::seam_map(int object) {
    GpuObject& g = *objects_.at(object);
    if (!g.seams) {
        const Object& o = scene_.objects[object];
        const ObjectStats& st = stats_[object];
        double widest = 0;
        if (o.material.profile)
            for (const auto& t : o.material.profile->gaussians) widest = std::max(widest, t.variance_mm2);
        const double reach = std::min(0.25, 3.5 * std::sqrt(widest) / std::max(std::min(st.mm_per_uv_u, st.mm_per_uv_v), 1e-9));
        const scene::SeamMap map = scene::make_seam_map(o.mesh, st.uv_seams, kSeamMapSize, reach);
        g.seams = std::make_unique<gpu::Image>(ctx_, gpu::ImageDesc{"seams[" + o.name + "]", VK_FORMAT_R32G32B32A32_SFLOAT,
                                                                    uint32_t(map.size), uint32_t(map.size),
                                                                    VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT});
        gpu::upload_image(ctx_, *g.seams, map.texels.data(), map.texels.size() * sizeof(glm::vec4));
        g.seam_distance = std::make_unique<gpu::Image>(ctx_, gpu::ImageDesc{"seam-distance[" + o.name + "]", VK_FORMAT_R32_SFLOAT,
                                                                            uint32_t(map.size), uint32_t(map.size),
                                                                            VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT});
        gpu::upload_image(ctx_, *g.seam_distance, map.distance.data(), map.distance.size() * sizeof(float));
    }
    return g;
}

VkDescriptorSet Renderer::post_set(VkImageView source, VkSampler source_sampler, VkImageView stretch, uint32_t tap_block,
                                   VkImageView seams, VkImageView seam_distance) {
    auto& P = *pipelines_;
    VkDescriptorSet set = gpu::allocate_descriptor_set(ctx_, P.pool, P.post_set);
    gpu::write_image(ctx_, set, 0, 0, source, source_sampler);
    gpu::write_image(ctx_, set, 1, 0, stretch ? stretch : P.black->view(), P.linear_clamp);
    gpu::write_image(ctx_, set, 3, 0, seams ? seams : P.black->view(), P.nearest_clamp);  // black: no seam
    gpu::write_image(ctx_, set, 4, 0, seam_distance ? seam_distance : P.black->view(), P.nearest_clamp);
    gpu::write_uniform_buffer(ctx_, set, 2, P.taps.get(), sizeof(TapBlock), VkDeviceSize(tap_block) * kTapBlockStride);
    return set;
}

// What a pass' recorder works with: the pass and its declared images, the renderer's state and
// the helpers the recorders share. record() has created every declared image and moved it to the
// layout its declared use needs; a recorder only binds and draws.
struct Renderer::PassRecording {
    Renderer& r;
    Pipelines& P;
    VkCommandBuffer cmd;
    const FramePlan& plan;
    const PlannedPass& pass;
    uint32_t& tap_block;

    void run();

    // The recorders, one per pass kind (the table in run()).
    void shadow();
    void surface();
    void irradiance_atlas();
    void stretch();
    void transmission();
    void irradiance();
    void exitance();
    void stretch_dilate();
    void blur();
    void floor_copy();
    void camera();
    void screen();
    void tonemap();

    // --- helpers ---
    gpu::Image& read(size_t i) { return r.image(pass.reads.at(i).name); }
    gpu::Image& written(size_t i) { return r.image(pass.writes.at(i).name); }
    // Attachments as declared: colour targets in declaration order, and one depth attachment
    // (written: cleared to 1; read: loaded for the depth test).
    std::vector<const ResourceDesc*> color_targets() const {
        std::vector<const ResourceDesc*> c;
        for (const auto& w : pass.writes)
            if (w.access == Access::ColorAttachment) c.push_back(&w);
        return c;
    }
    const ResourceDesc* depth_attachment(bool& loaded) const {
        loaded = false;
        for (const auto& w : pass.writes)
            if (w.access == Access::DepthAttachment) return &w;
        loaded = true;
        for (const auto& rd : pass.reads)
            if (rd.access == Access::DepthAttachment) return &rd;
        return nullptr;
    }
    // The pipeline's attachment formats from the same declarations.
    void attachment_formats(gpu::GraphicsPipelineDesc& d) const {
        d.color_formats.clear();
        for (const ResourceDesc* c : color_targets()) d.color_formats.push_back(vk_format(c->format));
        bool loaded = false;
        const ResourceDesc* depth = depth_attachment(loaded);
        d.depth_format = depth ? vk_format(depth->format) : VK_FORMAT_UNDEFINED;
    }
    VkPipeline pipeline(const std::string& key, const std::function<gpu::GraphicsPipelineDesc()>& make) {
        gpu::GraphicsPipelineDesc probe;
        attachment_formats(probe);
        std::string k = key;
        for (VkFormat f : probe.color_formats) k += "|" + std::to_string(int(f));
        k += "|" + std::to_string(int(probe.depth_format));
        return r.pipeline_for(k, [&] {
            auto d = make();
            attachment_formats(d);
            return d;
        });
    }
    // rect (x, y, width, height; zero: the whole target) and load_color as begin_rendering's.
    void begin(VkClearColorValue clear, std::array<uint32_t, 4> rect = {0, 0, 0, 0}, bool load_color = false) {
        std::vector<gpu::Image*> colors;
        for (const ResourceDesc* c : color_targets()) colors.push_back(&r.image(c->name));
        bool loaded = false;
        const ResourceDesc* depth = depth_attachment(loaded);
        begin_rendering(cmd, colors, depth ? &r.image(depth->name) : nullptr, clear, loaded, rect, load_color, pass.clear_rects);
    }
    gpu::SpecializationConstants mesh_spec(int oi, bool texture_space, int level_count, bool exitance = false,
                                           bool transmission = false) const {
        const Material& m = r.scene_.objects[oi].material;
        gpu::SpecializationConstants sc;
        sc.set(0, m.albedo_texture ? 1 : 0);
        sc.set(1, m.normal_texture ? 1 : 0);
        sc.set(2, m.specular_texture ? 1 : 0);
        sc.set(3, int(plan.shadowed_lights.size()));
        sc.set(4, texture_space ? 1 : 0);
        sc.set(5, level_count);
        sc.set(6, plan.options.specular && m.specular_intensity > 0 ? 1 : 0);
        sc.set(7, exitance ? 1 : 0);
        sc.set(8, int(r.scene_.lights.size()));
        for (int l = 0; l < kMaxLights; ++l) {
            const auto& sl = plan.shadowed_lights;
            const auto it = std::find(sl.begin(), sl.end(), l);
            sc.set(uint32_t(9 + l), it == sl.end() ? -1 : int(it - sl.begin()));
        }
        sc.set(13, transmission ? 1 : 0);
        // The camera pass in texture space draws the unblurred Gaussians with their own shadows.
        const ObjectPlan& op = plan.objects[oi];
        sc.set(15, texture_space || op.screen_space() ? int(std::min(op.narrow.size(), size_t(kMaxNarrow))) : 0);
        sc.set(16, plan.objects[oi].narrow_steps);
        sc.set(18, plan.objects[oi].narrow_ramp_from);
        int bspline_levels = 0;  // bit k: level k is looked up as a cubic B-spline
        for (size_t k = 0; k < op.levels.size(); ++k)
            if (op.levels[k].bspline) bspline_levels |= 1 << k;
        sc.set(17, texture_space ? bspline_levels : 0);
        return sc;
    }
    static std::string spec_key(const gpu::SpecializationConstants& sc) {
        std::string k;
        for (int v : sc.values) k += "," + std::to_string(v);
        return k;
    }
    // receiving: only the triangles light enters through (GpuObject::receiving_indices).
    void draw_object(int oi, bool with_thickness = false, bool receiving = false) {
        const GpuObject& g = *r.objects_[oi];
        VkDeviceSize offset = 0;
        VkBuffer vb = g.vertices.get();
        vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &offset);
        if (with_thickness) {
            VkBuffer tb = g.thickness.get();
            vkCmdBindVertexBuffers(cmd, 1, 1, &tb, &offset);
        }
        const bool some_buried = receiving && g.receiving_indices.get() != VK_NULL_HANDLE;
        if (some_buried && g.receiving_count == 0) return;
        vkCmdBindIndexBuffer(cmd, some_buried ? g.receiving_indices.get() : g.indices.get(), 0, VK_INDEX_TYPE_UINT32);
        vkCmdDrawIndexed(cmd, some_buried ? g.receiving_count : g.index_count, 1, 0, 0, 0);
    }
    gpu::GraphicsPipelineDesc mesh_desc(std::span<const uint32_t> vs, std::span<const uint32_t> fs,
                                        gpu::SpecializationConstants sc) const {
        gpu::GraphicsPipelineDesc d;
        d.vertex_spirv = vs;
        d.fragment_spirv = fs;
        d.specialization = std::move(sc);
        d.layout = P.mesh_layout;
        d.vertex_bindings = mesh_bindings();
        d.vertex_attributes = mesh_attributes();
        return d;
    }
    gpu::GraphicsPipelineDesc post_desc(std::span<const uint32_t> fs) const {
        gpu::GraphicsPipelineDesc d;
        d.vertex_spirv = spv(fullscreen_vert_spv);
        d.fragment_spirv = fs;
        d.layout = P.post_layout;
        return d;
    }
    void draw_post(VkPipeline pipe, VkDescriptorSet set, const PostPush& push) {
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, P.post_layout, 0, 1, &set, 0, nullptr);
        vkCmdPushConstants(cmd, P.post_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push), &push);
        vkCmdDraw(cmd, 3, 1, 0, 0);
    }
    // A full-screen pass from the pass' first read (nearest texels) into its target.
    void copy_pass(const char* key, std::span<const uint32_t> fs) {
        const ObjectStats& st = r.stats_[pass.object];
        PostPush push{};
        push.target_size = glm::vec2(float(pass.width), float(pass.height));
        push.constant_stretch = glm::vec2(float(st.mm_per_uv_u), float(st.mm_per_uv_v));
        VkPipeline pipe = pipeline(key, [&] { return post_desc(fs); });
        VkDescriptorSet set = r.post_set(read(0).view(), P.nearest_clamp, VK_NULL_HANDLE, 0);
        begin(kTransparent);
        draw_post(pipe, set, push);
        vkCmdEndRendering(cmd);
    }
    // The object's mesh rasterised into its UV atlas (mesh_uv.vert or transmission.vert).
    void draw_into_atlas(std::span<const uint32_t> vs, std::span<const uint32_t> fs, const gpu::SpecializationConstants& sc,
                         bool with_thickness = false, bool receiving = false) {
        const int oi = pass.object;
        VkPipeline pipe = pipeline(std::string(pass_kind_name(pass.kind)) + spec_key(sc), [&] {
            auto d = mesh_desc(vs, fs, sc);
            if (with_thickness) {  // + the per-vertex thickness, binding 1, location 4
                d.vertex_bindings.push_back({1, sizeof(float), VK_VERTEX_INPUT_RATE_VERTEX});
                d.vertex_attributes.push_back({4, 1, VK_FORMAT_R32_SFLOAT, 0});
            }
            return d;
        });
        VkDescriptorSet set = r.object_set(plan, pass, oi);
        begin(kTransparent);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, P.mesh_layout, 0, 1, &set, 0, nullptr);
        const glm::vec4 push(float(pass.width), float(pass.height), 0, 0);
        vkCmdPushConstants(cmd, P.mesh_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push),
                           &push);
        draw_object(oi, with_thickness, receiving);
        vkCmdEndRendering(cmd);
    }
    static constexpr VkClearColorValue kTransparent{{0, 0, 0, 0}};
};

void Renderer::record(VkCommandBuffer cmd, const FramePlan& plan) {
    VK_CHECK(vkResetDescriptorPool(ctx_.device(), pipelines_->pool, 0));
    update_uniforms(plan);
    check_frame_memory(plan);
    create_images(plan);
    timer_.begin_frame(cmd);
    uint32_t tap_block = 0;
    for (const auto& pass : plan.passes) {
        // Barriers from the declared reads and writes: each image to the layout its use needs.
        for (const auto& r : pass.reads) {
            const ImageUse u = image_use(r.access, false);
            image(r.name).transition(cmd, u.layout, u.stage, u.access);
        }
        for (const auto& w : pass.writes) {
            const ImageUse u = image_use(w.access, true);
            image(w.name).transition(cmd, u.layout, u.stage, u.access);
        }
        timer_.begin(cmd, pass.name);
        PassRecording{*this, *pipelines_, cmd, plan, pass, tap_block}.run();
        timer_.end(cmd);
    }
}

// Adding a pass kind: its plan entry (frame_plan.cpp, with its images declared) and one recorder
// here, listed in this table. Images, layouts and barriers follow from the declarations.
void Renderer::PassRecording::run() {
    using Recorder = void (PassRecording::*)();
    static constexpr std::pair<PassKind, Recorder> kRecorders[] = {
        {PassKind::Shadow, &PassRecording::shadow},
        {PassKind::Stretch, &PassRecording::stretch},
        {PassKind::StretchDilate, &PassRecording::stretch_dilate},
        {PassKind::Transmission, &PassRecording::transmission},
        {PassKind::Surface, &PassRecording::surface},
        {PassKind::Irradiance, &PassRecording::irradiance},
        {PassKind::IrradianceAtlas, &PassRecording::irradiance_atlas},
        {PassKind::BlurU, &PassRecording::blur},
        {PassKind::BlurV, &PassRecording::blur},
        {PassKind::Exitance, &PassRecording::exitance},
        {PassKind::Final, &PassRecording::camera},
        {PassKind::ScreenDownsample, &PassRecording::screen},
        {PassKind::ScreenBlurX, &PassRecording::screen},
        {PassKind::ScreenBlurY, &PassRecording::screen},
        {PassKind::ScreenAccumulate, &PassRecording::screen},
        {PassKind::ScreenComposite, &PassRecording::screen},
        {PassKind::Tonemap, &PassRecording::tonemap},
        {PassKind::FloorCopy, &PassRecording::floor_copy},
    };
    for (const auto& [kind, recorder] : kRecorders)
        if (kind == pass.kind) return (this->*recorder)();
    throw gpu::VulkanError(std::string("no recorder for pass kind ") + pass_kind_name(pass.kind), VK_ERROR_FEATURE_NOT_PRESENT);
}

// Depth of every object from the light; writes: the shadow map.
void Renderer::PassRecording::shadow() {
    const glm::mat4& light_clip = r.light_clip_.at(pass.light);  // from update_uniforms this frame
    VkPipeline pipe = pipeline("shadow", [&] {
        gpu::GraphicsPipelineDesc d;
        d.vertex_spirv = spv(shadow_vert_spv);
        d.layout = P.shadow_layout;
        d.vertex_bindings = mesh_bindings();
        d.vertex_attributes = {mesh_attributes()[0]};
        d.depth_test = true;
        d.depth_bias = true;
        return d;
    });
    begin({});
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
    for (int oi = 0; oi < int(r.scene_.objects.size()); ++oi) {
        const glm::mat4 m = light_clip * r.scene_.objects[oi].model;
        vkCmdPushConstants(cmd, P.shadow_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(m), &m);
        draw_object(oi);
    }
    vkCmdEndRendering(cmd);
    const auto& sl = plan.shadowed_lights;
    r.shadow_pending_.push_back({pass.light, {true, light_clip, r.scene_.lights[pass.light].shadow_map_size,
                                              int(std::find(sl.begin(), sl.end(), pass.light) - sl.begin())}});
}

// The surface bake; writes: kSurfaceAttachments colour targets and the coverage mask (depth).
void Renderer::PassRecording::surface() {
    VkPipeline pipe = pipeline("surface", [&] {
        auto d = mesh_desc(spv(surface_vert_spv), spv(surface_frag_spv), {});
        // Depth 0 where a chart covers the texel (cleared to 1 elsewhere); every triangle
        // passes (no culling, <=), so the last one drawn wins, as in the rasterised pass.
        d.depth_test = true;
        return d;
    });
    begin(kTransparent);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
    draw_object(pass.object, false, true);  // buried triangles receive no light: not baked
    vkCmdEndRendering(cmd);
    r.surface_pending_.push_back({pass.object, {pass.width, pass.height}});
}

// Irradiance over the baked surface's texels; reads the bake (sampled) and its mask (depth test).
void Renderer::PassRecording::irradiance_atlas() {
    const int oi = pass.object;
    auto sc = mesh_spec(oi, false, 0, false, plan.objects[oi].transmission());
    VkPipeline pipe = pipeline("irradiance-atlas" + spec_key(sc), [&] {
        gpu::GraphicsPipelineDesc d;
        d.vertex_spirv = spv(fullscreen_vert_spv);
        d.fragment_spirv = spv(irradiance_atlas_frag_spv);
        d.specialization = sc;
        d.layout = P.mesh_layout;
        // Only texels the bake covered (mask 0 = the full-screen triangle's depth) are shaded.
        d.depth_test = true;
        d.depth_write = false;
        d.depth_compare = VK_COMPARE_OP_EQUAL;
        return d;
    });
    VkDescriptorSet set = r.object_set(plan, pass, oi);
    begin(kTransparent);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, P.mesh_layout, 0, 1, &set, 0, nullptr);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRendering(cmd);
}

void Renderer::PassRecording::stretch() {
    draw_into_atlas(spv(mesh_uv_vert_spv), spv(stretch_frag_spv), mesh_spec(pass.object, false, 0));
    if (r.scene_.objects[pass.object].is_static) r.stretch_ready_pending_.push_back(pass.object);
}

void Renderer::PassRecording::transmission() {
    draw_into_atlas(spv(transmission_vert_spv), spv(transmission_frag_spv), mesh_spec(pass.object, false, 0), true, true);
}

void Renderer::PassRecording::irradiance() {
    const int oi = pass.object;
    draw_into_atlas(spv(mesh_uv_vert_spv), spv(irradiance_frag_spv),
                    mesh_spec(oi, false, 0, false, plan.objects[oi].transmission()), false, true);
}

// Diffuse exitance in texture space: the camera pass' diffuse term (final.frag) over the atlas.
void Renderer::PassRecording::exitance() {
    const ObjectPlan& op = plan.objects[pass.object];
    draw_into_atlas(spv(mesh_uv_vert_spv), spv(final_frag_spv),
                    mesh_spec(pass.object, true, op.camera_level_count(), true, op.transmission()));
}

void Renderer::PassRecording::stretch_dilate() { copy_pass("dilate", spv(dilate_frag_spv)); }
void Renderer::PassRecording::floor_copy() { copy_pass("floor", spv(floor_copy_frag_spv)); }

// One 1-D pass of a Gaussian level; reads: its source and the stretch map.
void Renderer::PassRecording::blur() {
    const ObjectStats& st = r.stats_[pass.object];
    PostPush push{};
    push.target_size = glm::vec2(float(pass.width), float(pass.height));
    push.constant_stretch = glm::vec2(float(st.mm_per_uv_u), float(st.mm_per_uv_v));
    if (tap_block >= kMaxTapBlocks) throw gpu::VulkanError("too many blur passes in one frame", VK_ERROR_TOO_MANY_OBJECTS);
    TapBlock tb{};
    for (size_t i = 0; i < pass.taps.size() && i < size_t(kMaxTaps); ++i) {
        tb.taps[i] = glm::vec4(pass.taps[i].offset_mm, pass.taps[i].weight, 0, 0);
        push.tap_reach_mm = std::max(push.tap_reach_mm, std::abs(pass.taps[i].offset_mm));
    }
    P.taps.write(&tb, sizeof(tb), VkDeviceSize(tap_block) * kTapBlockStride);
    push.direction = pass.kind == PassKind::BlurU ? glm::vec2(1, 0) : glm::vec2(0, 1);
    const int tap_count = int(std::min(pass.taps.size(), size_t(kMaxTaps)));
    push.use_stretch_map = plan.options.stretch_correction ? 1 : 0;
    push.area_exponent = glm::vec2(pass.area_exponent[0], pass.area_exponent[1]);
    push.curvature_axis = pass.kind == PassKind::BlurU ? glm::vec2(0, 1) : glm::vec2(1, 0);
    push.curvature_variance = float(pass.curvature_variance_mm2);  // 0 without stretch correction (the plan)
    push.chord_variance = glm::vec2(float(pass.chord_variance_mm2[0]), float(pass.chord_variance_mm2[1]));
    push.lookup_compensation = float(pass.lookup_compensation);
    push.lookup_scale = float(pass.lookup_scale);
    if (!plan.options.stretch_correction)  // one isotropic scale for the whole atlas
        push.constant_stretch = glm::vec2(float(std::sqrt(st.mm_per_uv_u * st.mm_per_uv_v)));
    // The tap count is a specialisation constant: a loop of fixed length is unrolled,
    // which lavapipe runs 2.6x faster than the same loop bounded by a push constant.
    // So are seams and the curvature widening: a pass without them has no code for them.
    const bool seams = plan.objects[pass.object].cross_seams, curvature = push.curvature_variance > 0;
    VkPipeline pipe = pipeline("blur" + std::to_string(tap_count) + (seams ? "-seams" : "") + (curvature ? "-curvature" : ""), [&] {
        auto d = post_desc(spv(blur_frag_spv));
        d.specialization.set(0, tap_count);
        d.specialization.set(1, seams ? 1 : 0);
        d.specialization.set(2, curvature ? 1 : 0);
        return d;
    });
    GpuObject* g = seams ? &r.seam_map(pass.object) : nullptr;
    VkDescriptorSet set = r.post_set(read(0).view(), P.linear_border, read(1).view(), tap_block, g ? g->seams->view() : VK_NULL_HANDLE,
                                     g ? g->seam_distance->view() : VK_NULL_HANDLE);
    ++tap_block;
    begin(kTransparent);
    draw_post(pipe, set, push);
    vkCmdEndRendering(cmd);
}

// The camera pass: every object, diffuse from its levels (or local) plus specular; writes the HDR
// target and the camera's depth.
// With screen-space objects it also writes their diffuse irradiance, exit factor, depth and id
// (final_screen.frag; their HDR holds only the specular layer).
void Renderer::PassRecording::camera() {
    const glm::vec3 bg = r.scene_.background;
    const bool screen = std::any_of(pass.writes.begin(), pass.writes.end(), [](const ResourceDesc& w) { return w.name == kScreenDepth; });
    begin({{bg.r, bg.g, bg.b, 1.0f}});
    for (int oi = 0; oi < int(r.scene_.objects.size()); ++oi) {
        const ObjectPlan& op = plan.objects[oi];
        auto sc = mesh_spec(oi, op.texture_space, op.camera_level_count(), false, op.transmission());
        if (screen) sc.set(14, op.screen_space() ? 1 : 0);
        VkPipeline pipe = pipeline((screen ? "final-screen" : "final") + spec_key(sc), [&] {
            auto d = mesh_desc(spv(mesh_camera_vert_spv), screen ? spv(final_screen_frag_spv) : spv(final_frag_spv), sc);
            d.depth_test = true;
            d.cull = VK_CULL_MODE_BACK_BIT;
            return d;
        });
        VkDescriptorSet set = r.object_set(plan, pass, oi);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, P.mesh_layout, 0, 1, &set, 0, nullptr);
        draw_object(oi);
    }
    vkCmdEndRendering(cmd);
}

// Screen-space diffusion (issue 9), within the object's rectangle on the pass' grid, loading what
// the targets hold (other objects' pixels are kept; the composite adds to the HDR image).
//   blur:       reads its source and the depth/id image of its grid (bindings 0, 1)
//   downsample: reads the finer grid's source and depth/id (0, 1), writes the coarser grid's and its mask
//   accumulate: reads the finest grid's depth/id (1), then the levels and their depth/id images (4, 5)
//   composite:  reads the irradiance (0), the exit factor (3), the depth/id image (1), then the
//               levels (or their sum) and their depth/id images (4, 5)
void Renderer::PassRecording::screen() {
    const int oi = pass.object;
    if (tap_block >= kMaxTapBlocks) throw gpu::VulkanError("too many blur passes in one frame", VK_ERROR_TOO_MANY_OBJECTS);
    const bool composite = pass.kind == PassKind::ScreenComposite, downsample = pass.kind == PassKind::ScreenDownsample;
    const bool accumulate = pass.kind == PassKind::ScreenAccumulate;
    const ObjectPlan& op = plan.objects[oi];
    const uint32_t W = plan.options.width, H = plan.options.height;
    auto corners = [](const std::array<uint32_t, 4>& r) {
        return glm::ivec4(int(r[0]), int(r[1]), int(r[0] + r[2]), int(r[1] + r[3]));
    };
    TapBlock tb{};
    const int levels = int(std::min(pass.lookups.size(), size_t(kMaxLevels)));
    const size_t first_level_read = composite ? 3 : 1;
    if (composite || accumulate) {  // see screen_common.glsl: weights and grid scales, rectangles, tolerances and fallbacks
        if (composite) tb.taps[0] = op.narrow.empty() ? rgb4(op.unblurred_weight) : glm::vec4(0.0f);  // else drawn by the camera pass
        for (int k = 0; k < levels; ++k) {
            const ScreenLookup& l = pass.lookups[k];
            tb.taps[1 + k] = rgb4(l.weight, float(l.scale));
            tb.taps[1 + kMaxLevels + k] = glm::vec4(corners(screen_rect_at(op.screen_rect, l.scale, W, H)));
            tb.taps[1 + 2 * kMaxLevels + k] = glm::vec4(float(l.depth_tolerance_mm), float(l.fallback_weight[0]),
                                                        float(l.fallback_weight[1]), float(l.fallback_weight[2]));
        }
    } else if (!downsample) {
        for (size_t i = 0; i < pass.taps.size() && i < size_t(kMaxTaps); ++i)
            tb.taps[i] = glm::vec4(pass.taps[i].offset_mm, pass.taps[i].weight, 0, 0);
    }
    P.taps.write(&tb, sizeof(tb), VkDeviceSize(tap_block) * kTapBlockStride);
    VkDescriptorSet set = gpu::allocate_descriptor_set(r.ctx_, P.pool, P.screen_set);
    gpu::write_image(r.ctx_, set, 0, 0, accumulate ? P.black->view() : read(0).view(), P.nearest_clamp);
    gpu::write_image(r.ctx_, set, 1, 0, read(composite ? 2 : accumulate ? 0 : 1).view(), P.nearest_clamp);
    gpu::write_uniform_buffer(r.ctx_, set, 2, P.taps.get(), sizeof(TapBlock), VkDeviceSize(tap_block) * kTapBlockStride);
    ++tap_block;
    gpu::write_image(r.ctx_, set, 3, 0, composite ? read(1).view() : P.black->view(), P.nearest_clamp);
    for (int k = 0; k < kMaxLevels; ++k) {
        const bool used = k < levels;
        gpu::write_image(r.ctx_, set, 4, k, used ? read(first_level_read + k).view() : P.black->view(), P.nearest_clamp);
        gpu::write_image(r.ctx_, set, 5, k, used ? read(first_level_read + levels + k).view() : P.black->view(), P.nearest_clamp);
    }
    bool depth_loaded = false;
    const ResourceDesc* depth = depth_attachment(depth_loaded);
    // Specialisation 0: the accumulate's and composite's level count, the blur's tap count.
    const int count = composite || accumulate ? levels : downsample ? 0 : int(std::min(pass.taps.size(), size_t(kMaxTaps)));
    VkPipeline pipe = pipeline(std::string(pass_kind_name(pass.kind)) + std::to_string(count), [&] {
        gpu::GraphicsPipelineDesc d;
        d.vertex_spirv = spv(fullscreen_vert_spv);
        d.fragment_spirv = composite    ? spv(screen_composite_frag_spv)
                           : accumulate ? spv(screen_accumulate_frag_spv)
                           : downsample ? spv(screen_downsample_frag_spv)
                                        : spv(screen_blur_frag_spv);
        d.layout = P.screen_layout;
        d.additive_blend = composite;
        // Depth masks: the composite runs only where the camera pass drew a surface, a blur on a
        // coarser grid only where the downsample kept one of the object's pixels (its mask, which
        // the downsample writes by gl_FragDepth): the triangle at depth 1 (the viewport's depth
        // range below) passes GREATER where the mask is nearer, and llvmpipe skips the fragments
        // that fail (a discard would not save their work there).
        d.depth_test = depth != nullptr;
        d.depth_write = downsample;
        d.depth_compare = downsample ? VK_COMPARE_OP_ALWAYS : VK_COMPARE_OP_GREATER;
        d.specialization.set(0, count);
        return d;
    });
    ScreenPush push{};
    push.direction = pass.kind == PassKind::ScreenBlurY ? glm::ivec2(0, 1) : glm::ivec2(1, 0);
    push.object_id = float(oi + 1);
    push.tolerance_mm = float(pass.depth_tolerance_mm);
    push.bounds = corners(screen_rect_at(op.screen_rect, pass.read_scale, W, H));
    push.scale = float(pass.read_scale);
    push.lookup_scale = float(pass.lookup_scale);
    push.lookup_compensation = float(pass.lookup_compensation);
    begin(kTransparent, pass.rect, true);
    if (depth && depth_loaded) {
        const VkViewport at_far{0, 0, float(pass.width), float(pass.height), 1, 1};
        vkCmdSetViewport(cmd, 0, 1, &at_far);
    }
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, P.screen_layout, 0, 1, &set, 0, nullptr);
    vkCmdPushConstants(cmd, P.screen_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push), &push);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRendering(cmd);
}

// Exposure, filmic curve, sRGB; reads the HDR target.
void Renderer::PassRecording::tonemap() {
    VkPipeline pipe = pipeline("tonemap", [&] { return post_desc(spv(tonemap_frag_spv)); });
    VkDescriptorSet set = r.post_set(read(0).view(), P.nearest_clamp, VK_NULL_HANDLE, 0);
    PostPush push{};
    push.target_size = glm::vec2(float(pass.width), float(pass.height));
    push.exposure = plan.options.exposure;
    begin(kTransparent);
    draw_post(pipe, set, push);
    vkCmdEndRendering(cmd);
}

FrameResult Renderer::finish_frame(const FramePlan&) {
    for (int oi : stretch_ready_pending_) stretch_ready_[oi] = true;
    stretch_ready_pending_.clear();
    for (auto [oi, size] : surface_pending_) surface_size_[oi] = size;
    surface_pending_.clear();
    for (const auto& [l, drawn] : shadow_pending_) shadow_drawn_[l] = drawn;
    shadow_pending_.clear();
    FrameResult r;
    for (auto& [name, ms] : timer_.results()) r.timings.push_back({name, ms});
    r.frame_ms = timer_.frame_ms();
    return r;
}

FrameResult Renderer::render(const FramePlan& plan) {
    ctx_.submit_and_wait([&](VkCommandBuffer cmd) { record(cmd, plan); });
    return finish_frame(plan);
}

ImageRgba32f Renderer::read_resource(const std::string& name) {
    gpu::Image& img = image(name);
    const VkFormat f = img.desc().format;
    const auto bytes = gpu::read_image(ctx_, img, gpu::bytes_per_pixel(f));
    ImageRgba32f out;
    out.width = int(img.desc().width);
    out.height = int(img.desc().height);
    const size_t n = size_t(out.width) * out.height;
    out.rgba.resize(n * 4);
    if (f == vk_format(ImageFormat::Rgba16f)) {
        const uint16_t* h = reinterpret_cast<const uint16_t*>(bytes.data());
        for (size_t i = 0; i < n * 4; ++i) out.rgba[i] = glm::unpackHalf1x16(h[i]);
    } else if (f == vk_format(ImageFormat::Rgba32f)) {
        std::memcpy(out.rgba.data(), bytes.data(), n * 4 * sizeof(float));
    } else if (f == vk_format(ImageFormat::Depth32f)) {
        const float* d = reinterpret_cast<const float*>(bytes.data());
        for (size_t i = 0; i < n; ++i) out.rgba[4 * i] = out.rgba[4 * i + 1] = out.rgba[4 * i + 2] = d[i], out.rgba[4 * i + 3] = 1;
    } else {
        for (size_t i = 0; i < n * 4; ++i) out.rgba[i] = bytes[i] / 255.0f;
    }
    return out;
}

ImageRgba8 Renderer::read_ldr() {
    gpu::Image& img = image(ldr_name());
    ImageRgba8 out;
    out.width = int(img.desc().width);
    out.height = int(img.desc().height);
    out.rgba = gpu::read_image(ctx_, img, 4);
    return out;
}

}  // namespace render
