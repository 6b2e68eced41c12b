// The frame plan's resource declarations (issue 9, passes as a registry): every image a pass reads
// or writes is declared with its format, size and use, and the renderer makes its images and
// barriers from those declarations alone. These tests check the declarations against rules that
// do not come from the planner (a reader needs an earlier writer, one format and size per image,
// attachments at the pass' size, depth formats for depth uses) and the images the renderer made
// against the declarations.
#include <map>
#include <set>

#include <algorithm>

#include "gpu/check.h"
#include "scene/scene_loader.h"
#include "render_test_util.h"

using namespace skin_test;

namespace {

render::RenderOptions small(uint32_t irradiance_size = 256) {
    render::RenderOptions o;
    o.width = 160;
    o.height = 120;
    o.irradiance_size = irradiance_size;
    return o;
}

struct Case {
    std::string what;
    scene::Scene scene;
    render::RenderOptions options;
};

std::vector<Case> cases() {
    const std::string dir = std::string(SKIN_SOURCE_DIR) + "/assets/scenes/";
    std::vector<Case> c;
    c.push_back({"default", scene::default_scene(), small()});
    auto o = small();
    o.exitance_pass = o.floor_pass = true;
    c.push_back({"default, exitance and floor passes", scene::default_scene(), o});
    o = small();
    o.baked_surface = false;
    c.push_back({"default, baking off", scene::default_scene(), o});
    scene::Scene deforming = scene::default_scene();
    deforming.objects[0].is_static = false;
    c.push_back({"deforming mesh", deforming, small()});
    o = small();
    o.transmission = render::Transmission::On;
    o.exitance_pass = true;
    c.push_back({"backlit, transmission on", scene::load_scene_file(dir + "backlit.json"), o});
    c.push_back({"no shadows", scene::load_scene_file(dir + "no-shadows.json"), small(512)});
    c.push_back({"no profile", scene::load_scene_file(dir + "no-profile.json"), small()});
    o = small();
    o.method = render::Method::Off;
    c.push_back({"method off", scene::default_scene(), o});
    return c;
}

std::string key(const render::ResourceDesc& r) {
    return std::string(render::image_format_name(r.format)) + " " + std::to_string(r.width) + "x" +
           std::to_string(r.height) + (r.kept ? " kept" : "");
}

// The rules a frame's declarations must follow, whoever planned them. `held`: images an earlier
// frame left (name -> declaration), which a kept read may use.
void expect_consistent(const render::FramePlan& plan, const std::map<std::string, render::ResourceDesc>& held,
                       const std::string& what) {
    using render::Access;
    using render::ImageFormat;
    std::map<std::string, render::ResourceDesc> first;  // name -> its first declaration in the frame
    std::set<std::string> written;
    auto same_everywhere = [&](const render::PlannedPass& p, const render::ResourceDesc& r) {
        auto [it, fresh] = first.try_emplace(r.name, r);
        EXPECT_EQ(key(r), key(it->second)) << what << ": " << p.name << " declares " << r.name << " unlike an earlier pass";
        // Depth uses need a depth format, colour targets a colour one.
        if (r.access == Access::DepthAttachment) {
            EXPECT_EQ(r.format, ImageFormat::Depth32f) << what << ": " << r.name;
        }
        if (r.access == Access::ColorAttachment) {
            EXPECT_NE(r.format, ImageFormat::Depth32f) << what << ": " << r.name;
        }
        EXPECT_GT(r.width, 0u) << what << ": " << r.name;
        EXPECT_GT(r.height, 0u) << what << ": " << r.name;
    };
    for (const auto& p : plan.passes) {
        for (const auto& r : p.reads) {
            same_everywhere(p, r);
            EXPECT_NE(r.access, Access::ColorAttachment) << what << ": " << p.name << " reads " << r.name << " as a target";
            if (written.count(r.name)) continue;
            // Not written earlier in this frame: only a kept image an earlier frame left as declared.
            EXPECT_TRUE(r.kept) << what << ": " << p.name << " reads " << r.name << " before any pass writes it";
            const auto it = held.find(r.name);
            ASSERT_NE(it, held.end()) << what << ": " << p.name << " reads kept " << r.name << ", which no earlier frame made";
            EXPECT_EQ(key(it->second), key(r)) << what << ": " << r.name << " kept from an earlier frame";
        }
        EXPECT_FALSE(p.writes.empty()) << what << ": " << p.name << " writes nothing";
        for (const auto& w : p.writes) {
            same_everywhere(p, w);
            // Written as an attachment: the render area is the target, so it is the pass' size.
            EXPECT_TRUE(w.access == Access::ColorAttachment || w.access == Access::DepthAttachment) << what << ": " << w.name;
            EXPECT_EQ(w.width, p.width) << what << ": " << p.name << " writes " << w.name;
            EXPECT_EQ(w.height, p.height) << what << ": " << p.name << " writes " << w.name;
            EXPECT_TRUE(written.insert(w.name).second) << what << ": " << w.name << " written twice in one frame";
        }
    }
}

// Every image the renderer holds after the frames matches the last declaration of its name, in
// Vulkan format, size and the usage flags its declared uses need.
void expect_images_as_declared(render::Renderer& r, const std::map<std::string, render::ResourceDesc>& declared,
                               const std::map<std::string, VkImageUsageFlags>& needed, const std::string& what) {
    for (const auto& name : r.resource_names()) {
        const auto it = declared.find(name);
        ASSERT_NE(it, declared.end()) << what << ": the renderer made " << name << ", which no plan declared";
        const auto& img = r.image(name).desc();
        EXPECT_EQ(img.format, render::vk_format(it->second.format)) << what << ": " << name;
        EXPECT_EQ(img.width, it->second.width) << what << ": " << name;
        EXPECT_EQ(img.height, it->second.height) << what << ": " << name;
        EXPECT_EQ(img.usage & needed.at(name), needed.at(name)) << what << ": " << name << " lacks a usage its uses need";
    }
    for (const auto& [name, d] : declared) EXPECT_NO_THROW(r.image(name)) << what << ": declared " << name << " was not made";
}

VkImageUsageFlags usage_of(render::Access a) {
    switch (a) {
        case render::Access::Sampled: return VK_IMAGE_USAGE_SAMPLED_BIT;
        case render::Access::ColorAttachment: return VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
        case render::Access::DepthAttachment: return VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
        case render::Access::Storage: return VK_IMAGE_USAGE_STORAGE_BIT;
        case render::Access::Transfer: return VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    }
    return 0;
}

}  // namespace

// Two frames per case (the second reads the kept shadow maps, stretch maps and bakes): the
// declarations follow the rules, and the renderer's images are what they declare.
TEST_F(GpuTest, PassesDeclareTheirImagesAndTheRendererMakesExactlyThose) {
    for (const auto& c : cases()) {
        render::Renderer r(context(), c.scene);
        std::map<std::string, render::ResourceDesc> held;  // as last declared
        std::map<std::string, VkImageUsageFlags> needed;
        bool kept_read = false;
        for (int frame = 0; frame < 2; ++frame) {
            const std::string what = c.what + ", frame " + std::to_string(frame);
            const auto plan = r.plan(c.options);
            expect_consistent(plan, held, what);
            std::set<std::string> written;
            for (const auto& p : plan.passes) {
                for (const auto& rd : p.reads) {
                    kept_read = kept_read || !written.count(rd.name);
                    held[rd.name] = rd;
                    needed[rd.name] |= usage_of(rd.access);
                }
                for (const auto& w : p.writes) {
                    written.insert(w.name);
                    held[w.name] = w;
                    needed[w.name] |= usage_of(w.access);
                }
            }
            r.render(plan);
            expect_images_as_declared(r, held, needed, what);
        }
        // Static shadowed scenes read at least one kept image in their second frame.
        if (c.what.rfind("default", 0) == 0) {
            EXPECT_TRUE(kept_read) << c.what;
        }
    }
}

// The renderer refuses declarations that break the rules instead of drawing from a stale or
// missing image: a read with no earlier writer (the irradiance pass dropped from the plan) and
// two sizes for one image.
TEST_F(GpuTest, RendererRefusesInconsistentDeclarations) {
    render::Renderer r(context(), scene::default_scene());
    const auto plan = r.plan(small());
    {
        auto broken = plan;
        const auto it = std::find_if(broken.passes.begin(), broken.passes.end(),
                                     [](const auto& p) { return p.name == "irradiance[bust]"; });
        ASSERT_NE(it, broken.passes.end());
        broken.passes.erase(it);
        try {
            r.render(broken);
            ADD_FAILURE() << "a plan reading an image no pass writes was rendered";
        } catch (const gpu::VulkanError& e) {
            EXPECT_NE(std::string(e.what()).find("irradiance[bust]"), std::string::npos) << e.what();
        }
    }
    {
        auto broken = plan;
        auto& fin = broken.passes[broken.passes.size() - 2];
        ASSERT_EQ(fin.kind, render::PassKind::Final);
        bool changed = false;
        for (auto& rd : fin.reads)
            if (rd.name.rfind("level[", 0) == 0) rd.width *= 2, changed = true;
        ASSERT_TRUE(changed) << "fixture: the camera pass must read a blurred level";
        EXPECT_THROW(r.render(broken), gpu::VulkanError);
    }
    r.render(plan);  // the renderer is still usable
}
