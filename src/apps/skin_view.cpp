// skin-view: the desktop viewer. It runs the same render::Renderer as skin-capture, blits the
// renderer's tone-mapped image (or an intermediate pass) into a GLFW window's swapchain and draws a
// Dear ImGui panel on top. One frame in flight: the renderer resets its descriptor pool in
// record(), so a frame is only recorded after the previous one has completed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

#include "apps/viewer/orbit.h"
#include "sss/profile_reduce.h"
#include "gpu/check.h"
#include "cli/cli.h"
#include "gpu/context.h"
#include "gpu/resources.h"
#include "gpu/swapchain.h"
#include "scene/embedded_assets.h"
#include "scene/image_io.h"
#include "render/renderer.h"
#include "scene/scene_loader.h"

namespace fs = std::filesystem;

namespace {

std::string g_glfw_error;  // last GLFW error, folded into our one-line messages

VkExtent2D parse_size(const std::string& s, const char* flag) {
    const auto [w, h] = cli::parse_size(s, flag);
    return {w, h};
}

struct ScriptedResize {
    int frame = 0;
    VkExtent2D size{};
};

ScriptedResize parse_resize(const std::string& s) {
    const auto colon = s.find(':');
    if (colon == std::string::npos || colon == 0)
        throw std::runtime_error("--resize-at: expected FRAME:WxH, got '" + s + "'");
    ScriptedResize r;
    const auto frame = cli::parse_int(std::string_view(s).substr(0, colon), 0, 1000000);
    if (!frame) throw std::runtime_error("--resize-at: expected FRAME:WxH with FRAME in 0..1000000, got '" + s + "'");
    r.frame = int(*frame);
    r.size = parse_size(s.substr(colon + 1), "--resize-at");
    return r;
}

// ---- RAII for what is not a Vulkan handle -------------------------------------------------------

struct GlfwSession {
    GlfwSession() {
        glfwSetErrorCallback([](int, const char* d) { g_glfw_error = d ? d : "unknown GLFW error"; });
        if (!glfwInit())
            throw std::runtime_error("no display: cannot initialise GLFW (" +
                                     (g_glfw_error.empty() ? std::string("no reason given") : g_glfw_error) + ")");
    }
    ~GlfwSession() { glfwTerminate(); }
};

struct WindowDeleter {
    void operator()(GLFWwindow* w) const { glfwDestroyWindow(w); }
};

// Dear ImGui context and its GLFW + Vulkan backends, shut down in reverse order.
struct ImGuiSession {
    bool glfw = false, vulkan = false;
    ImGuiSession() {
        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the working directory
        ImGui::StyleColorsDark();
    }
    ~ImGuiSession() {
        if (vulkan) ImGui_ImplVulkan_Shutdown();
        if (glfw) ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }
};

void imgui_check(VkResult r) { VK_CHECK(r); }

// ---- the viewer ---------------------------------------------------------------------------------

struct Options {
    std::string scene_path, device, method = "texture", screenshot, ui_screenshot, profile_dir, view, profile;
    int gaussians = 0;  // 0: all of the profile's
    std::optional<VkExtent2D> size;
    std::vector<ScriptedResize> resizes;
    int frames = 0;  // 0: run until the window closes
    bool validation = false, vsync = true, ui = true, explain = false;
    uint32_t irradiance_size = 0;
    float exposure = 1.0f;
};

struct ProfileChoice {
    std::string label, origin;  // origin: "embedded:profiles/x.json" or a path
    std::optional<sss::DiffusionProfile> profile;  // empty: no subsurface diffusion
};

struct ObjectEdit {
    int profile_choice = 0;
    int gaussians = 0;  // used of the chosen profile's terms
    float roughness = 0.35f, pre_scatter_mix = 0.5f;
};

class Viewer {
public:
    Viewer(const Options& o, GLFWwindow* window, gpu::Context& ctx, VkSurfaceKHR surface, scene::Scene scene)
        : opt_(o), window_(window), ctx_(ctx), surface_(surface), base_scene_(std::move(scene)) {
        camera_ = base_scene_.camera;
        lights_ = base_scene_.lights;
        view_ = o.view;
        render_options_.method = *render::parse_method(o.method);
        render_options_.irradiance_size = o.irradiance_size;
        render_options_.exposure = o.exposure;
        collect_profiles();
        for (const auto& obj : base_scene_.objects) {
            ObjectEdit e;
            e.roughness = obj.material.roughness;
            e.pre_scatter_mix = obj.material.pre_scatter_mix;
            e.profile_choice = choice_for(obj.material);
            e.gaussians = obj.material.profile ? int(obj.material.profile->gaussians.size()) : 0;
            edits_.push_back(e);
        }
        // --profile / --gaussians start from an edit, made the way the panel makes it.
        if (!o.profile.empty() || o.gaussians > 0) {
            int choice = -1;
            for (int i = 0; i < int(profiles_.size()); ++i)
                if (profiles_[i].label == o.profile || (o.profile == "none" && i == 0)) choice = i;
            if (!o.profile.empty() && choice < 0) {
                std::string names;
                for (size_t i = 1; i < profiles_.size(); ++i) names += (i > 1 ? ", " : "") + profiles_[i].label;
                throw std::runtime_error("--profile: no profile named '" + o.profile + "' (have: none, " + names + ")");
            }
            for (auto& e : edits_) {
                if (choice >= 0) e.profile_choice = choice;
                const auto& p = profiles_[e.profile_choice].profile;
                e.gaussians = p ? int(p->gaussians.size()) : 0;
                if (o.gaussians > 0 && p) e.gaussians = std::min(o.gaussians, e.gaussians);
            }
            rebuild_renderer();
            if (!rebuild_error_.empty()) throw std::runtime_error(rebuild_error_);
        } else {
            renderer_ = std::make_unique<render::Renderer>(ctx_, base_scene_);
        }

        int fw = 0, fh = 0;
        glfwGetFramebufferSize(window_, &fw, &fh);
        swapchain_ = std::make_unique<gpu::Swapchain>(ctx_, surface_, VkExtent2D{uint32_t(fw), uint32_t(fh)},
                                                      gpu::SwapchainOptions{o.vsync});
        VkDevice dev = ctx_.device();
        VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        pool.queueFamilyIndex = ctx_.queue_family();
        VkCommandPool cp = VK_NULL_HANDLE;
        VK_CHECK(vkCreateCommandPool(dev, &pool, nullptr, &cp));
        command_pool_ = gpu::Unique<VkCommandPool>(cp, [dev](VkCommandPool p) { vkDestroyCommandPool(dev, p, nullptr); });
        VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        ai.commandPool = command_pool_;
        ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        ai.commandBufferCount = 1;
        VK_CHECK(vkAllocateCommandBuffers(dev, &ai, &cmd_));  // freed with the pool
        VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        VkFence f = VK_NULL_HANDLE;
        VK_CHECK(vkCreateFence(dev, &fi, nullptr, &f));
        fence_ = gpu::Unique<VkFence>(f, [dev](VkFence h) { vkDestroyFence(dev, h, nullptr); });
        acquired_ = make_semaphore();
        make_swapchain_objects();
        // Our callbacks first: ImGui's GLFW backend chains to the ones installed before it.
        glfwSetWindowUserPointer(window_, this);
        glfwSetScrollCallback(window_, [](GLFWwindow* w, double, double y) { self(w)->scroll_ += float(y); });
        glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int mods) { self(w)->on_key(key, action, mods); });
        if (o.ui) init_ui();
    }

    ~Viewer() {
        if (ctx_.device()) vkDeviceWaitIdle(ctx_.device());
    }

    int run();

private:
    gpu::Unique<VkSemaphore> make_semaphore() {
        VkDevice dev = ctx_.device();
        VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        VkSemaphore s = VK_NULL_HANDLE;
        VK_CHECK(vkCreateSemaphore(dev, &si, nullptr, &s));
        return gpu::Unique<VkSemaphore>(s, [dev](VkSemaphore h) { vkDestroySemaphore(dev, h, nullptr); });
    }

    void collect_profiles();
    int choice_for(const scene::Material& m);
    void on_key(int key, int action, int mods);
    void init_ui();
    void make_swapchain_objects();
    void recreate_swapchain();
    bool wait_for_window();
    void apply_scripted_resize(const ScriptedResize& r);
    void complete_frame();
    void rebuild_renderer();
    void update_view_image();
    void handle_input();
    void build_panel(const render::FramePlan& plan);
    void record_frame(uint32_t index, const render::FramePlan& plan, bool capture_ui);
    void save_frame(const fs::path& path);
    void save_window(const fs::path& path);
    std::string timestamped(const char* suffix) const;

    static Viewer* self(GLFWwindow* w) { return static_cast<Viewer*>(glfwGetWindowUserPointer(w)); }

    Options opt_;
    GLFWwindow* window_;
    gpu::Context& ctx_;
    VkSurfaceKHR surface_;
    scene::Scene base_scene_;
    scene::Camera camera_;
    std::vector<scene::Light> lights_;
    render::RenderOptions render_options_;
    std::vector<ProfileChoice> profiles_;
    std::vector<ObjectEdit> edits_;
    int edit_object_ = 0;
    bool rebuild_pending_ = false;
    std::string rebuild_error_;

    std::unique_ptr<render::Renderer> renderer_;
    std::unique_ptr<gpu::Swapchain> swapchain_;
    gpu::Unique<VkCommandPool> command_pool_;
    VkCommandBuffer cmd_ = VK_NULL_HANDLE;
    gpu::Unique<VkFence> fence_;
    gpu::Unique<VkSemaphore> acquired_;
    std::vector<gpu::Unique<VkSemaphore>> rendered_;  // per swapchain image: present waits on it
    bool swapchain_stale_ = false;

    gpu::Unique<VkDescriptorPool> ui_pool_;
    gpu::Unique<VkRenderPass> ui_pass_;
    std::vector<gpu::Unique<VkFramebuffer>> ui_framebuffers_;
    std::unique_ptr<ImGuiSession> imgui_;  // shut down before the objects above are destroyed
    bool ui_visible_ = true;

    // Frame in flight and what to do when it completes.
    bool in_flight_ = false;
    render::FramePlan flight_plan_;
    std::optional<fs::path> pending_frame_shot_;                    // saved when the frame in flight completes
    std::optional<fs::path> window_shot_request_, window_shot_in_flight_;  // next frame copies the window
    std::unique_ptr<gpu::Buffer> window_readback_;
    VkExtent2D window_readback_extent_{};

    // Live figures.
    render::FrameResult last_result_;
    std::map<std::string, double> smoothed_ms_;
    double smoothed_gpu_ms_ = 0, smoothed_cpu_ms_ = 0, last_time_ = 0;
    std::string status_;

    // View selector: "" is the final image; otherwise a renderer resource shown through the CPU.
    std::string view_;
    std::unique_ptr<gpu::Image> view_image_;
    std::string view_note_;

    // Mouse.
    double mouse_x_ = 0, mouse_y_ = 0;
    float scroll_ = 0;
};

void Viewer::collect_profiles() {
    profiles_.push_back({"none (local diffuse)", "", std::nullopt});
    for (const auto& a : scene::embedded_assets()) {
        if (a.name.rfind("profiles/", 0) != 0) continue;
        ProfileChoice c;
        c.label = std::string(a.name.substr(9));
        c.origin = std::string(scene::kEmbeddedPrefix) + std::string(a.name);
        c.profile = sss::parse_profile_json(a.content, c.origin);
        profiles_.push_back(std::move(c));
    }
    if (!opt_.profile_dir.empty()) {
        std::vector<fs::path> files;
        for (const auto& e : fs::directory_iterator(opt_.profile_dir))
            if (e.path().extension() == ".json") files.push_back(e.path());
        std::sort(files.begin(), files.end());
        for (const auto& f : files) profiles_.push_back({f.filename().string(), f.string(), sss::load_profile(f)});
    }
    std::sort(profiles_.begin() + 1, profiles_.end(), [](const auto& a, const auto& b) { return a.label < b.label; });
}

// The scene's own profile keeps its place in the list even when it is not one of ours.
int Viewer::choice_for(const scene::Material& m) {
    if (!m.profile) return 0;
    const std::string name = fs::path(m.profile_origin).filename().string();
    auto same_terms = [&](const sss::DiffusionProfile& p) {
        if (p.gaussians.size() != m.profile->gaussians.size()) return false;
        for (size_t k = 0; k < p.gaussians.size(); ++k)
            if (p.gaussians[k].variance_mm2 != m.profile->gaussians[k].variance_mm2 ||
                p.gaussians[k].weights != m.profile->gaussians[k].weights)
                return false;
        return true;
    };
    for (int i = 1; i < int(profiles_.size()); ++i)
        if (profiles_[i].origin == m.profile_origin || (profiles_[i].label == name && same_terms(*profiles_[i].profile)))
            return i;
    profiles_.push_back({name + " (scene)", m.profile_origin, m.profile});
    return int(profiles_.size()) - 1;
}

void Viewer::init_ui() {
    imgui_ = std::make_unique<ImGuiSession>();
    VkDevice dev = ctx_.device();
    VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16}};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    pi.maxSets = 16;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = sizes;
    VkDescriptorPool p = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorPool(dev, &pi, nullptr, &p));
    ui_pool_ = gpu::Unique<VkDescriptorPool>(p, [dev](VkDescriptorPool h) { vkDestroyDescriptorPool(dev, h, nullptr); });

    // ImGui 1.86's Vulkan backend needs a render pass (no dynamic rendering yet). It loads what
    // the blit wrote and leaves the image as a colour attachment; our own barriers do the rest.
    VkAttachmentDescription color{};
    color.format = swapchain_->format();
    color.samples = VK_SAMPLE_COUNT_1_BIT;
    color.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    color.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    color.finalLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.colorAttachmentCount = 1;
    sub.pColorAttachments = &ref;
    VkRenderPassCreateInfo ri{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    ri.attachmentCount = 1;
    ri.pAttachments = &color;
    ri.subpassCount = 1;
    ri.pSubpasses = &sub;
    VkRenderPass rp = VK_NULL_HANDLE;
    VK_CHECK(vkCreateRenderPass(dev, &ri, nullptr, &rp));
    ui_pass_ = gpu::Unique<VkRenderPass>(rp, [dev](VkRenderPass h) { vkDestroyRenderPass(dev, h, nullptr); });

    ImGui_ImplGlfw_InitForVulkan(window_, true);  // chains to the callbacks installed before it
    imgui_->glfw = true;
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = ctx_.instance();
    info.PhysicalDevice = ctx_.physical_device();
    info.Device = dev;
    info.QueueFamily = ctx_.queue_family();
    info.Queue = ctx_.queue();
    info.DescriptorPool = ui_pool_;
    info.MinImageCount = swapchain_->min_image_count();
    info.ImageCount = std::max(swapchain_->image_count(), info.MinImageCount);
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = imgui_check;
    if (!ImGui_ImplVulkan_Init(&info, ui_pass_)) throw std::runtime_error("cannot initialise the ImGui Vulkan backend");
    imgui_->vulkan = true;
    ctx_.submit_and_wait([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
    make_swapchain_objects();
}

void Viewer::make_swapchain_objects() {
    VkDevice dev = ctx_.device();
    rendered_.clear();
    for (uint32_t i = 0; i < swapchain_->image_count(); ++i) rendered_.push_back(make_semaphore());
    ui_framebuffers_.clear();
    if (!ui_pass_) return;
    for (uint32_t i = 0; i < swapchain_->image_count(); ++i) {
        VkImageView view = swapchain_->view(i);
        VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fi.renderPass = ui_pass_;
        fi.attachmentCount = 1;
        fi.pAttachments = &view;
        fi.width = swapchain_->extent().width;
        fi.height = swapchain_->extent().height;
        fi.layers = 1;
        VkFramebuffer fb = VK_NULL_HANDLE;
        VK_CHECK(vkCreateFramebuffer(dev, &fi, nullptr, &fb));
        ui_framebuffers_.emplace_back(fb, [dev](VkFramebuffer h) { vkDestroyFramebuffer(dev, h, nullptr); });
    }
}

void Viewer::recreate_swapchain() {
    complete_frame();
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window_, &fw, &fh);
    swapchain_->recreate({uint32_t(fw), uint32_t(fh)});
    if (opt_.frames > 0)  // scripted runs: tests read this
        std::printf("skin-view: swapchain recreated at %ux%u\n", swapchain_->extent().width, swapchain_->extent().height);
    if (imgui_) ImGui_ImplVulkan_SetMinImageCount(swapchain_->min_image_count());
    make_swapchain_objects();
    swapchain_stale_ = false;
}

// Minimised (0 x 0): wait for events until the window has an area again. False: closing.
bool Viewer::wait_for_window() {
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window_, &fw, &fh);
    while ((fw == 0 || fh == 0) && !glfwWindowShouldClose(window_)) {
        glfwWaitEvents();
        glfwGetFramebufferSize(window_, &fw, &fh);
    }
    if (glfwWindowShouldClose(window_)) return false;
    const VkExtent2D e = swapchain_->extent();
    if (swapchain_stale_ || uint32_t(fw) != e.width || uint32_t(fh) != e.height) recreate_swapchain();
    return true;
}

// The window system applies a resize asynchronously; wait (bounded) until it has, so the frames
// that follow are rendered at the new size.
void Viewer::apply_scripted_resize(const ScriptedResize& r) {
    glfwSetWindowSize(window_, int(r.size.width), int(r.size.height));
    const double deadline = glfwGetTime() + 5.0;
    int fw = 0, fh = 0;
    do {
        glfwWaitEventsTimeout(0.01);
        glfwGetFramebufferSize(window_, &fw, &fh);
    } while ((uint32_t(fw) != r.size.width || uint32_t(fh) != r.size.height) && glfwGetTime() < deadline);
    if (uint32_t(fw) != r.size.width || uint32_t(fh) != r.size.height)
        std::fprintf(stderr, "skin-view: warning: window is %dx%d after asking for %ux%u\n", fw, fh, r.size.width,
                     r.size.height);
}

// Waits for the frame in flight, collects its timings and does what needed it finished.
void Viewer::complete_frame() {
    if (!in_flight_) return;
    VkFence f = fence_;
    VK_CHECK(vkWaitForFences(ctx_.device(), 1, &f, VK_TRUE, UINT64_MAX));
    in_flight_ = false;
    last_result_ = renderer_->finish_frame(flight_plan_);
    const double a = smoothed_ms_.empty() ? 1.0 : 0.1;
    for (const auto& t : last_result_.timings) {
        auto it = smoothed_ms_.find(t.name);
        smoothed_ms_[t.name] = it == smoothed_ms_.end() ? t.ms : it->second + a * (t.ms - it->second);
    }
    smoothed_gpu_ms_ += (smoothed_gpu_ms_ == 0 ? 1.0 : 0.1) * (last_result_.frame_ms - smoothed_gpu_ms_);
    if (pending_frame_shot_) save_frame(*std::exchange(pending_frame_shot_, std::nullopt));
    if (window_shot_in_flight_) save_window(*std::exchange(window_shot_in_flight_, std::nullopt));
}

// Material and profile edits rebuild the renderer from an edited copy of the scene: simple, and
// exactly what skin-capture would render for a scene file with those values.
void Viewer::rebuild_renderer() {
    rebuild_pending_ = false;
    scene::Scene s = base_scene_;
    s.camera = camera_;
    s.lights = lights_;
    for (size_t i = 0; i < s.objects.size(); ++i) {
        auto& m = s.objects[i].material;
        const ObjectEdit& e = edits_[i];
        const ProfileChoice& c = profiles_[e.profile_choice];
        m.roughness = e.roughness;
        m.pre_scatter_mix = e.pre_scatter_mix;
        m.profile_origin = c.origin;
        if (c.profile) m.profile = sss::reduce_gaussians(*c.profile, e.gaussians);
        else m.profile.reset();
    }
    try {
        auto next = std::make_unique<render::Renderer>(ctx_, s);
        renderer_ = std::move(next);
        rebuild_error_.clear();
        view_image_.reset();
        smoothed_ms_.clear();
    } catch (const std::exception& e) {
        rebuild_error_ = e.what();  // keep drawing with the previous renderer
    }
}

// Intermediate passes are read back after the frame and shown normalised: their values (mm per
// texel, irradiance) are not display values, so each is scaled by its 99.5th percentile.
void Viewer::update_view_image() {
    if (view_.empty()) return;
    const auto names = renderer_->resource_names();
    if (std::find(names.begin(), names.end(), view_) == names.end()) {
        view_note_ = "'" + view_ + "' is not in this frame's plan";
        view_image_.reset();
        return;
    }
    scene::ImageRgba32f img = renderer_->read_resource(view_);
    // Screen space's images hold this frame's values only within the screen-space objects'
    // rectangles (on the image's grid); elsewhere whatever an earlier frame left: shown black.
    if (view_.rfind("screen-", 0) == 0) {
        const uint32_t W = flight_plan_.options.width, H = flight_plan_.options.height;
        const uint32_t scale = std::max(1u, (W + uint32_t(img.width) - 1) / uint32_t(img.width));
        std::vector<bool> fresh(size_t(img.width) * img.height, false);
        for (const auto& op : flight_plan_.objects) {
            if (!op.screen_space()) continue;
            const auto r = render::screen_rect_at(op.screen_rect, scale, W, H);
            for (uint32_t y = r[1]; y < std::min(r[1] + r[3], uint32_t(img.height)); ++y)
                for (uint32_t x = r[0]; x < std::min(r[0] + r[2], uint32_t(img.width)); ++x) fresh[size_t(y) * img.width + x] = true;
        }
        for (size_t p = 0; p < fresh.size(); ++p)
            if (!fresh[p]) std::fill_n(&img.rgba[4 * p], 4, 0.0f);
    }
    std::vector<float> peaks;
    peaks.reserve(img.rgba.size() / 4);
    for (size_t p = 0; p < img.rgba.size() / 4; ++p) {
        const float m = std::max({img.rgba[4 * p], img.rgba[4 * p + 1], img.rgba[4 * p + 2]});
        if (std::isfinite(m) && m > 0) peaks.push_back(m);
    }
    float scale = 1.0f;
    if (!peaks.empty()) {
        auto nth = peaks.begin() + long(double(peaks.size() - 1) * 0.995);
        std::nth_element(peaks.begin(), nth, peaks.end());
        scale = *nth > 0 ? 1.0f / *nth : 1.0f;
    }
    const bool linear = view_.rfind("stretch", 0) != 0;  // radiometric images get sRGB encoding
    std::vector<uint8_t> px(img.rgba.size());
    for (size_t i = 0; i < img.rgba.size(); ++i) {
        float v = (i % 4 == 3) ? 1.0f : std::clamp(img.rgba[i] * scale, 0.0f, 1.0f);
        if (linear && i % 4 != 3) v = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
        px[i] = uint8_t(std::lround(v * 255.0f));
    }
    if (!view_image_ || view_image_->desc().width != uint32_t(img.width) || view_image_->desc().height != uint32_t(img.height))
        view_image_ = std::make_unique<gpu::Image>(
            ctx_, gpu::ImageDesc{"view", VK_FORMAT_R8G8B8A8_UNORM, uint32_t(img.width), uint32_t(img.height),
                                 VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                                     VK_IMAGE_USAGE_SAMPLED_BIT});
    gpu::upload_image(ctx_, *view_image_, px.data(), px.size());
    char note[160];
    std::snprintf(note, sizeof note, "%s: %dx%d, shown x%.3g%s", view_.c_str(), img.width, img.height, scale,
                  linear ? " (sRGB-encoded)" : " (linear)");
    view_note_ = note;
}

void Viewer::on_key(int key, int action, int mods) {
    if (action != GLFW_PRESS) return;
    if (imgui_ && ui_visible_ && ImGui::GetIO().WantCaptureKeyboard) return;
    switch (key) {
        case GLFW_KEY_R:  // reset view: the scene's camera and lights, exactly
            camera_ = base_scene_.camera;
            lights_ = base_scene_.lights;
            status_ = "view reset";
            break;
        case GLFW_KEY_H:
        case GLFW_KEY_TAB: ui_visible_ = !ui_visible_; break;
        case GLFW_KEY_F12:
        case GLFW_KEY_P:
            if ((mods & GLFW_MOD_SHIFT) && imgui_) window_shot_request_ = timestamped("-window.png");
            else pending_frame_shot_ = timestamped(".png");
            break;
        case GLFW_KEY_ESCAPE:
        case GLFW_KEY_Q: glfwSetWindowShouldClose(window_, GLFW_TRUE); break;
        default: break;
    }
}

void Viewer::handle_input() {
    double x = 0, y = 0;
    glfwGetCursorPos(window_, &x, &y);
    const float dx = float(x - mouse_x_), dy = float(y - mouse_y_);
    mouse_x_ = x, mouse_y_ = y;
    const bool ui_mouse = imgui_ && ui_visible_ && ImGui::GetIO().WantCaptureMouse;
    const float notches = std::exchange(scroll_, 0.0f);
    if (ui_mouse) return;
    const bool left = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    const bool right = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    const bool middle = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
    const bool shift = glfwGetKey(window_, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS || glfwGetKey(window_, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
    const bool ctrl = glfwGetKey(window_, GLFW_KEY_LEFT_CONTROL) == GLFW_PRESS || glfwGetKey(window_, GLFW_KEY_RIGHT_CONTROL) == GLFW_PRESS;
    if (dx != 0 || dy != 0) {
        if (right || (left && ctrl)) {
            if (!lights_.empty()) lights_[0].direction = viewer::turn_light(lights_[0].direction, camera_, dx, dy);
        } else if (middle || (left && shift)) {
            viewer::pan(camera_, dx, dy, float(swapchain_->extent().height));
        } else if (left) {
            viewer::orbit(camera_, dx, dy);
        }
    }
    if (notches != 0) viewer::zoom(camera_, notches);
}

std::string Viewer::timestamped(const char* suffix) const {
    char buf[64];
    const std::time_t t = std::time(nullptr);
    std::strftime(buf, sizeof buf, "skin-view-%Y%m%d-%H%M%S", std::localtime(&t));
    return std::string(buf) + suffix;
}

void Viewer::save_frame(const fs::path& path) {
    scene::write_png(path, renderer_->read_ldr());
    status_ = "saved " + path.string();
    std::printf("skin-view: saved %s (renderer frame)\n", path.string().c_str());
}

void Viewer::save_window(const fs::path& path) {
    if (!window_readback_) return;
    const VkExtent2D e = window_readback_extent_;
    scene::ImageRgba8 img{int(e.width), int(e.height), std::vector<uint8_t>(size_t(e.width) * e.height * 4)};
    const uint8_t* src = static_cast<const uint8_t*>(window_readback_->mapped());
    const bool bgra = swapchain_->format() == VK_FORMAT_B8G8R8A8_UNORM;
    for (size_t p = 0; p < size_t(e.width) * e.height; ++p) {
        img.rgba[4 * p + 0] = src[4 * p + (bgra ? 2 : 0)];
        img.rgba[4 * p + 1] = src[4 * p + 1];
        img.rgba[4 * p + 2] = src[4 * p + (bgra ? 0 : 2)];
        img.rgba[4 * p + 3] = 255;  // the window is opaque whatever the alpha the UI left
    }
    scene::write_png(path, img);
    window_readback_.reset();
    status_ = "saved " + path.string();
    std::printf("skin-view: saved %s (window with UI)\n", path.string().c_str());
}

void Viewer::build_panel(const render::FramePlan& plan) {
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    if (!ui_visible_) {
        ImGui::Render();
        return;
    }
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(360, float(swapchain_->extent().height) - 16), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.82f);
    ImGui::Begin("skin-view");
    ImGui::PushItemWidth(200);
    ImGui::TextDisabled("%s, %ux%u", ctx_.device_name().c_str(), plan.options.width, plan.options.height);

    // Same order as render::Method.
    int method = int(render_options_.method);
    const char* methods[] = {"texture-space", "off", "screen-space", "auto (per object)"};
    if (ImGui::Combo("method", &method, methods, 4)) render_options_.method = render::Method(method);
    if (render_options_.method == render::Method::Auto) {
        float budget = float(100 * render_options_.error_budget);
        if (ImGui::SliderFloat("error budget %", &budget, 0.1f, 20.0f, "%.1f", ImGuiSliderFlags_Logarithmic))
            render_options_.error_budget = budget / 100.0;
    }

    if (base_scene_.objects.size() > 1) {
        std::vector<const char*> names;
        for (const auto& o : base_scene_.objects) names.push_back(o.name.c_str());
        ImGui::Combo("object", &edit_object_, names.data(), int(names.size()));
    }
    if (!edits_.empty()) {
        ObjectEdit& e = edits_[edit_object_];
        const char* current = profiles_[e.profile_choice].label.c_str();
        if (ImGui::BeginCombo("profile", current)) {
            for (int i = 0; i < int(profiles_.size()); ++i)
                if (ImGui::Selectable(profiles_[i].label.c_str(), i == e.profile_choice) && i != e.profile_choice) {
                    e.profile_choice = i;
                    e.gaussians = profiles_[i].profile ? int(profiles_[i].profile->gaussians.size()) : 0;
                    rebuild_pending_ = true;
                }
            ImGui::EndCombo();
        }
        const auto& chosen = profiles_[e.profile_choice].profile;
        if (chosen && chosen->gaussians.size() > 1) {
            ImGui::SliderInt("gaussians", &e.gaussians, 1, int(chosen->gaussians.size()));
            if (ImGui::IsItemDeactivatedAfterEdit()) rebuild_pending_ = true;
            if (ImGui::IsItemHovered())
                ImGui::SetTooltip("neighbouring Gaussians merged (weights summed, variances weight-averaged):\n"
                                  "total reflectance is kept, detail of the profile's shape is lost");
        }
        ImGui::SliderFloat("roughness", &e.roughness, 0.05f, 1.0f);
        if (ImGui::IsItemDeactivatedAfterEdit()) rebuild_pending_ = true;
        ImGui::SliderFloat("pre-scatter mix", &e.pre_scatter_mix, 0.0f, 1.0f);
        if (ImGui::IsItemDeactivatedAfterEdit()) rebuild_pending_ = true;
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("albedo^mix before the blur, albedo^(1-mix) after it");
    }
    ImGui::Checkbox("specular", &render_options_.specular);
    ImGui::SliderFloat("exposure", &render_options_.exposure, 0.05f, 8.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
    int irr = render_options_.irradiance_size == 0 ? 0 : int(std::log2(render_options_.irradiance_size)) - 7;
    const char* irr_names[] = {"auto", "256", "512", "1024", "2048"};
    if (ImGui::Combo("irradiance size", &irr, irr_names, 5)) render_options_.irradiance_size = irr == 0 ? 0 : 1u << (irr + 7);
    if (!rebuild_error_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", rebuild_error_.c_str());

    // View selector: the final image or any image the last frame wrote.
    const std::string current = view_.empty() ? "final" : view_;
    if (ImGui::BeginCombo("view", current.c_str())) {
        if (ImGui::Selectable("final", view_.empty())) view_.clear();
        for (const auto& n : renderer_->resource_names())
            if (n != render::ldr_name() && ImGui::Selectable(n.c_str(), n == view_)) view_ = n;
        ImGui::EndCombo();
    }
    if (!view_.empty()) ImGui::TextWrapped("%s", view_note_.c_str());

    if (ImGui::CollapsingHeader("timings", ImGuiTreeNodeFlags_DefaultOpen)) {
        ImGui::Text("frame %.2f ms CPU (%.1f fps), %.2f ms GPU", smoothed_cpu_ms_,
                    smoothed_cpu_ms_ > 0 ? 1000.0 / smoothed_cpu_ms_ : 0.0, smoothed_gpu_ms_);
        if (ImGui::BeginTable("passes", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingStretchProp)) {
            for (const auto& t : last_result_.timings) {
                ImGui::TableNextRow();
                ImGui::TableNextColumn();
                ImGui::TextUnformatted(t.name.c_str());
                ImGui::TableNextColumn();
                ImGui::Text("%8.3f ms", smoothed_ms_.count(t.name) ? smoothed_ms_[t.name] : t.ms);
            }
            ImGui::EndTable();
        }
    }
    if (ImGui::CollapsingHeader("frame plan (--explain)")) {
        const std::string text = plan.explain();
        ImGui::BeginChild("explain", ImVec2(0, 260), true, ImGuiWindowFlags_HorizontalScrollbar);
        ImGui::TextUnformatted(text.c_str());
        ImGui::EndChild();
    }
    ImGui::TextDisabled("L drag orbit, shift+L/M pan, wheel zoom,\nR drag (ctrl+L) light, R key reset,\n"
                        "F12 frame PNG, shift+F12 window PNG, H panel");
    if (!status_.empty()) ImGui::TextDisabled("%s", status_.c_str());
    ImGui::PopItemWidth();
    ImGui::End();
    ImGui::Render();
}

void Viewer::record_frame(uint32_t index, const render::FramePlan& plan, bool capture_ui) {
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkResetCommandBuffer(cmd_, 0));
    VK_CHECK(vkBeginCommandBuffer(cmd_, &bi));
    renderer_->record(cmd_, plan);

    const VkImage target = swapchain_->image(index);
    const VkExtent2D te = swapchain_->extent();
    auto barrier = [&](VkImageLayout from, VkImageLayout to, VkPipelineStageFlags2 ss, VkAccessFlags2 sa,
                       VkPipelineStageFlags2 ds, VkAccessFlags2 da) {
        gpu::image_barrier(cmd_, target, VK_IMAGE_ASPECT_COLOR_BIT, from, to, ss, sa, ds, da);
    };
    // The acquire semaphore is waited on at ALL_TRANSFER, which this barrier's first scope chains to.
    barrier(VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, 0,
            VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);

    gpu::Image* source = &renderer_->image(render::ldr_name());
    if (!view_.empty() && view_image_) source = view_image_.get();
    const VkExtent2D se = source->extent();
    VkImageBlit blit{};
    blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.srcOffsets[1] = {int32_t(se.width), int32_t(se.height), 1};
    VkFilter filter = VK_FILTER_NEAREST;
    if (se.width == te.width && se.height == te.height) {
        blit.dstOffsets[1] = {int32_t(te.width), int32_t(te.height), 1};
    } else {
        // Letterboxed: the whole source, scaled to fit, centred on a cleared background.
        const VkClearColorValue grey{{0.08f, 0.08f, 0.09f, 1.0f}};
        const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        vkCmdClearColorImage(cmd_, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &grey, 1, &range);
        barrier(VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_BLIT_BIT,
                VK_ACCESS_2_TRANSFER_WRITE_BIT);
        const double s = std::min(double(te.width) / se.width, double(te.height) / se.height);
        const int32_t w = std::max(1, int32_t(se.width * s)), h = std::max(1, int32_t(se.height * s));
        const int32_t x0 = (int32_t(te.width) - w) / 2, y0 = (int32_t(te.height) - h) / 2;
        blit.dstOffsets[0] = {x0, y0, 0};
        blit.dstOffsets[1] = {x0 + w, y0 + h, 1};
        filter = VK_FILTER_LINEAR;
    }
    source->transition(cmd_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
    vkCmdBlitImage(cmd_, source->get(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                   1, &blit, filter);

    VkImageLayout layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    VkPipelineStageFlags2 stage = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
    VkAccessFlags2 access = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    if (imgui_) {
        barrier(layout, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, stage, access,
                VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
        VkRenderPassBeginInfo rb{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
        rb.renderPass = ui_pass_;
        rb.framebuffer = ui_framebuffers_.at(index);
        rb.renderArea = {{0, 0}, te};
        vkCmdBeginRenderPass(cmd_, &rb, VK_SUBPASS_CONTENTS_INLINE);
        ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd_);
        vkCmdEndRenderPass(cmd_);
        layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        stage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
        access = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
    }
    if (capture_ui) {
        window_readback_extent_ = te;
        window_readback_ = std::make_unique<gpu::Buffer>(ctx_, VkDeviceSize(te.width) * te.height * 4,
                                                         VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
        barrier(layout, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, stage, access, VK_PIPELINE_STAGE_2_COPY_BIT,
                VK_ACCESS_2_TRANSFER_READ_BIT);
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {te.width, te.height, 1};
        vkCmdCopyImageToBuffer(cmd_, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, window_readback_->get(), 1, &region);
        gpu::copy_to_host_barrier(cmd_);
        layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        stage = VK_PIPELINE_STAGE_2_COPY_BIT;
        access = 0;
    }
    // Presentation is ordered by the semaphore; the barrier only needs to make the writes available.
    barrier(layout, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, stage, access, VK_PIPELINE_STAGE_2_NONE, 0);
    VK_CHECK(vkEndCommandBuffer(cmd_));
}

int Viewer::run() {
    glfwSetWindowUserPointer(window_, this);
    last_time_ = glfwGetTime();
    glfwGetCursorPos(window_, &mouse_x_, &mouse_y_);
    int frame = 0;
    size_t next_resize = 0;
    std::sort(opt_.resizes.begin(), opt_.resizes.end(), [](const auto& a, const auto& b) { return a.frame < b.frame; });
    bool printed_plan = false;

    while (!glfwWindowShouldClose(window_)) {
        if (opt_.frames > 0 && frame >= opt_.frames) break;
        glfwPollEvents();
        while (next_resize < opt_.resizes.size() && opt_.resizes[next_resize].frame <= frame)
            apply_scripted_resize(opt_.resizes[next_resize++]);
        if (!wait_for_window()) break;

        complete_frame();
        if (rebuild_pending_) rebuild_renderer();
        update_view_image();
        handle_input();
        renderer_->set_camera(camera_);
        for (size_t l = 0; l < lights_.size(); ++l) renderer_->set_light(l, lights_[l]);

        uint32_t index = 0;
        const VkResult acquired = swapchain_->acquire(acquired_, index);
        if (acquired == VK_ERROR_OUT_OF_DATE_KHR) {
            swapchain_stale_ = true;
            continue;
        }
        render_options_.width = swapchain_->extent().width;
        render_options_.height = swapchain_->extent().height;
        const render::FramePlan plan = renderer_->plan(render_options_);
        if (opt_.explain && !printed_plan) std::fputs(plan.explain().c_str(), stdout), printed_plan = true;
        if (imgui_) build_panel(plan);

        const bool last = opt_.frames > 0 && frame + 1 == opt_.frames;
        if (last && !opt_.screenshot.empty()) pending_frame_shot_ = opt_.screenshot;
        if (last && !opt_.ui_screenshot.empty()) window_shot_request_ = opt_.ui_screenshot;
        const bool capture_ui = window_shot_request_.has_value();
        if (capture_ui) window_shot_in_flight_ = std::exchange(window_shot_request_, std::nullopt);
        record_frame(index, plan, capture_ui);

        VkFence f = fence_;
        VK_CHECK(vkResetFences(ctx_.device(), 1, &f));
        VkSemaphoreSubmitInfo wait{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
        wait.semaphore = acquired_;
        wait.stageMask = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
        VkSemaphoreSubmitInfo signal{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
        signal.semaphore = rendered_.at(index);
        signal.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        VkCommandBufferSubmitInfo cb{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
        cb.commandBuffer = cmd_;
        VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
        submit.waitSemaphoreInfoCount = 1;
        submit.pWaitSemaphoreInfos = &wait;
        submit.commandBufferInfoCount = 1;
        submit.pCommandBufferInfos = &cb;
        submit.signalSemaphoreInfoCount = 1;
        submit.pSignalSemaphoreInfos = &signal;
        VK_CHECK(vkQueueSubmit2(ctx_.queue(), 1, &submit, f));
        in_flight_ = true;
        flight_plan_ = plan;

        const VkResult presented = swapchain_->present(ctx_.queue(), rendered_.at(index), index);
        if (presented != VK_SUCCESS || acquired == VK_SUBOPTIMAL_KHR) swapchain_stale_ = true;

        const double now = glfwGetTime();
        const double ms = 1000.0 * (now - last_time_);
        last_time_ = now;
        smoothed_cpu_ms_ += (smoothed_cpu_ms_ == 0 ? 1.0 : 0.1) * (ms - smoothed_cpu_ms_);
        ++frame;
    }
    complete_frame();
    if (opt_.frames > 0) {
        const VkPresentModeKHR pm = swapchain_->present_mode();
        std::printf("device: %s, %ux%u, %d frame(s), present mode %s\n", ctx_.device_name().c_str(),
                    render_options_.width, render_options_.height, frame,
                    pm == VK_PRESENT_MODE_FIFO_KHR ? "FIFO" : pm == VK_PRESENT_MODE_MAILBOX_KHR ? "MAILBOX" : "IMMEDIATE");
        for (const auto& t : last_result_.timings) std::printf("  %-28s %9.3f ms\n", t.name.c_str(), t.ms);
        std::printf("  %-28s %9.3f ms\n", "frame (GPU)", last_result_.frame_ms);
    }
    return frame;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"skin-view: interactive viewer on the texture-space subsurface scattering renderer"};
    Options o;
    std::string size, method = "texture";
    std::vector<std::string> resizes;
    bool no_vsync = false, no_ui = false;
    app.add_option("--scene", o.scene_path, "scene JSON (default: the embedded default scene)");
    app.add_option("--size", size, "window size WxH (default 1280x720)");
    app.add_option("--method", o.method, "texture | off | screen | auto")
        ->check(CLI::IsMember({"texture", "off", "screen", "auto"}))
        ->capture_default_str();
    app.add_option("--irradiance-size", o.irradiance_size, "pin the irradiance texture size (power of two; 0 = auto)")
        ->check(cli::NonNegativeInteger);
    app.add_option("--exposure", o.exposure, "exposure multiplier before tone mapping")->check(cli::PositiveFinite)->capture_default_str();
    app.add_option("--device", o.device, "Vulkan device: gpu | cpu | index | name substring");
    app.add_flag("--validation", o.validation, "enable VK_LAYER_KHRONOS_validation; any message fails the run (exit 2)");
    app.add_flag("--no-vsync", no_vsync, "present with MAILBOX (or IMMEDIATE) instead of FIFO");
    app.add_flag("--no-ui", no_ui, "no panel (the window shows only the rendered frame)");
    app.add_flag("--explain", o.explain, "print the first frame's plan");
    app.add_option("--frames", o.frames, "render N frames, then exit")->check(CLI::Range(1, 1000000));
    app.add_option("--screenshot", o.screenshot, "with --frames: write the last frame (renderer output, no UI) as PNG");
    app.add_option("--ui-screenshot", o.ui_screenshot, "with --frames: write the last frame's window, UI included, as PNG");
    app.add_option("--resize-at", resizes, "FRAME:WxH: resize the window before that frame (repeatable; tests)");
    app.add_option("--view", o.view, "start on an intermediate pass, e.g. 'irradiance[bust]' (panel: view)");
    app.add_option("--profile", o.profile, "start with this profile of the picker (a file name, or 'none')");
    app.add_option("--gaussians", o.gaussians, "start with this many Gaussians (neighbours merged)")->check(CLI::Range(1, 64));
    app.add_option("--profile-dir", o.profile_dir, "more diffusion profiles (*.json) for the profile picker");
    if (const auto rc = cli::parse(app, argc, argv, "skin-view")) return *rc;

    try {
        o.vsync = !no_vsync;
        o.ui = !no_ui;
        if (!size.empty()) o.size = parse_size(size, "--size");
        for (const auto& r : resizes) o.resizes.push_back(parse_resize(r));
        if (o.irradiance_size && (o.irradiance_size & (o.irradiance_size - 1) || o.irradiance_size < 16 || o.irradiance_size > 8192))
            throw std::runtime_error("--irradiance-size: expected a power of two in 16..8192, got " +
                                     std::to_string(o.irradiance_size));
        if ((!o.screenshot.empty() || !o.ui_screenshot.empty()) && o.frames == 0)
            throw std::runtime_error("--screenshot and --ui-screenshot need --frames N");
        if (!o.ui_screenshot.empty() && !o.ui) throw std::runtime_error("--ui-screenshot needs the UI (drop --no-ui)");

        scene::Scene scene = o.scene_path.empty() ? scene::default_scene() : scene::load_scene_file(o.scene_path);

        GlfwSession glfw;
        if (!glfwVulkanSupported()) throw std::runtime_error("GLFW found no Vulkan loader (install libvulkan1)");
        glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
        glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
        const VkExtent2D wsize = o.size.value_or(VkExtent2D{1280, 720});
        std::unique_ptr<GLFWwindow, WindowDeleter> window(
            glfwCreateWindow(int(wsize.width), int(wsize.height), "skin-view", nullptr, nullptr));
        if (!window) throw std::runtime_error("cannot create a window (" + g_glfw_error + ")");

        uint32_t n_ext = 0;
        const char** ext = glfwGetRequiredInstanceExtensions(&n_ext);
        if (!ext)
            throw std::runtime_error("no presentation-capable Vulkan device: no driver offers the window-system "
                                     "surface extensions" + (g_glfw_error.empty() ? "" : " (" + g_glfw_error + ")"));
        gpu::ContextOptions co;
        co.validation = o.validation;
        co.device = o.device;
        co.instance_extensions.assign(ext, ext + n_ext);
        co.device_extensions = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
        co.queue_family_filter = [](VkInstance i, VkPhysicalDevice d, uint32_t f) {
            return glfwGetPhysicalDevicePresentationSupport(i, d, f) == GLFW_TRUE;
        };
        gpu::Context ctx(co);

        VkSurfaceKHR raw_surface = VK_NULL_HANDLE;
        VK_CHECK(glfwCreateWindowSurface(ctx.instance(), window.get(), nullptr, &raw_surface));
        VkInstance instance = ctx.instance();
        gpu::Unique<VkSurfaceKHR> surface(raw_surface, [instance](VkSurfaceKHR s) { vkDestroySurfaceKHR(instance, s, nullptr); });

        int frames = 0;
        {
            Viewer viewer(o, window.get(), ctx, surface, std::move(scene));
            frames = viewer.run();
        }
        (void)frames;
        if (o.validation && ctx.validation_message_count() > 0) {
            std::fprintf(stderr, "skin-view: error: %zu validation message(s)\n", ctx.validation_message_count());
            return 2;
        }
        return 0;
    } catch (const std::exception& e) {
        cli::print_error("skin-view", e.what());
        return 1;
    }
}
