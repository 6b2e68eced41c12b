// Issue 12: the irradiance of a static mesh from its baked surface atlas (a full-atlas pass over
// texels) equals the irradiance of the mesh rasterised into the atlas, texel by texel; the bake
// and the shadow maps are made once and kept; material textures are mipmapped.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "render_test_util.h"
#include "scene/scene_loader.h"
#include "sss/fresnel.h"

using namespace skin_test;

namespace {

bool has_pass(const render::FramePlan& p, const std::string& name) {
    return std::any_of(p.passes.begin(), p.passes.end(), [&](const auto& x) { return x.name == name; });
}
bool left_out(const render::FramePlan& p, const std::string& name) {
    return std::any_of(p.left_out.begin(), p.left_out.end(), [&](const auto& x) { return x.name == name; });
}
const render::PlannedPass& pass_named(const render::FramePlan& p, const std::string& name) {
    return *std::find_if(p.passes.begin(), p.passes.end(), [&](const auto& x) { return x.name == name; });
}

// The largest irradiance a texel can receive: every light at normal incidence, unshadowed, plus
// ambient, through the specular layer's Fresnel transmission (the scale of the "plateau" the
// comparison is measured against: a texel facing the key light).
double plateau_irradiance(const scene::Scene& s) {
    const auto& m = s.objects[0].material;
    const double s_spec = m.specular_intensity;
    double E = 0;
    for (const auto& l : s.lights) E += l.intensity * std::max({l.color.r, l.color.g, l.color.b}) *
                                        (1.0 - s_spec * sss::fresnel_dielectric(m.eta, 1.0));
    E += std::max({s.ambient.r, s.ambient.g, s.ambient.b}) * (1.0 - s_spec * sss::diffuse_fresnel_reflectance_exact(m.eta));
    return E;
}

struct Comparison {
    double max_diff = 0;       // largest |baked - rasterised| over texels and channels
    size_t covered = 0;        // texels with coverage in the rasterised atlas
    size_t coverage_mismatch = 0;
};

// Renders the irradiance of object 0 both ways with the same options and compares the atlases.
Comparison compare_baked_and_rasterised(const scene::Scene& scene, render::RenderOptions o) {
    const std::string name = render::irradiance_name(scene.objects[0]);
    render::Renderer baked(context(), scene);
    o.baked_surface = true;
    const auto plan = baked.plan(o);
    EXPECT_TRUE(has_pass(plan, "surface[" + scene.objects[0].name + "]"));
    EXPECT_EQ(pass_named(plan, name).kind, render::PassKind::IrradianceAtlas);
    baked.render(plan);
    baked.render(baked.plan(o));  // the second frame reads the kept bake and shadow maps
    const auto a = baked.read_resource(name);

    render::Renderer raster(context(), scene);
    o.baked_surface = false;
    const auto plan_r = raster.plan(o);
    EXPECT_EQ(pass_named(plan_r, name).kind, render::PassKind::Irradiance);
    raster.render(plan_r);
    const auto b = raster.read_resource(name);

    Comparison c;
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    for (size_t i = 0; i < a.rgba.size() && i < b.rgba.size(); i += 4) {
        if (b.rgba[i + 3] > 0) ++c.covered;
        if ((a.rgba[i + 3] > 0) != (b.rgba[i + 3] > 0)) ++c.coverage_mismatch;
        for (int k = 0; k < 4; ++k) c.max_diff = std::max(c.max_diff, double(std::abs(a.rgba[i + k] - b.rgba[i + k])));
    }
    return c;
}

}  // namespace

// Renders `scene` both ways at a 512^2 atlas and asserts the baked irradiance equals the
// rasterised one: same covered texels, within 1e-3 of the plateau.
static void expect_baked_equals_rasterised(const char* what, const scene::Scene& scene, uint32_t width, uint32_t height) {
    render::RenderOptions o;
    o.width = width;
    o.height = height;
    o.irradiance_size = 512;
    const auto c = compare_baked_and_rasterised(scene, o);
    const double plateau = plateau_irradiance(scene);
    std::printf("%s 512^2: %zu covered texels, %zu coverage mismatches, max |baked - rasterised| = %.3g of the plateau (%.4g)\n",
                what, c.covered, c.coverage_mismatch, c.max_diff / plateau, plateau);
    EXPECT_GT(c.covered, 512u * 512u / 4);
    EXPECT_EQ(c.coverage_mismatch, 0u);
    EXPECT_LE(c.max_diff, 1e-3 * plateau);
}

// The default bust (two lights, one casting a 2048^2 shadow map, ambient): shadow edges, the
// terminator and chart borders all appear in the atlas.
TEST_F(GpuTest, BakedSurfaceIrradianceEqualsRasterisedOnTheBust) {
    expect_baked_equals_rasterised("bust", scene::default_scene(), 160, 120);
}

// The head scan: albedo, normal and specular maps, a tangent frame, 17.7 k triangles.
TEST_F(GpuTest, BakedSurfaceIrradianceEqualsRasterisedOnTheHeadScan) {
    SKIP_WITHOUT_HEAD_SCAN();
    expect_baked_equals_rasterised(
        "head", scene::load_scene_file(std::string(SKIN_SOURCE_DIR) + "/assets/scenes/lee-perry-smith.json"), 128, 96);
}

// Static scene: the bake and the shadow map are made by the first frame and kept; moving the
// light re-renders its map; a deforming mesh keeps the rasterised irradiance pass and re-renders
// the shadow map (it may have moved) every frame.
TEST_F(GpuTest, BakeAndShadowMapsAreKeptUntilSomethingMoves) {
    auto scene = scene::default_scene();
    ASSERT_TRUE(scene.lights[0].cast_shadows) << "fixture: the key light casts shadows";
    render::RenderOptions o;
    o.width = 160;
    o.height = 120;
    o.irradiance_size = 256;
    render::Renderer r(context(), scene);
    const auto first = r.plan(o);
    EXPECT_TRUE(has_pass(first, "shadow[0]"));
    EXPECT_TRUE(has_pass(first, "surface[bust]"));
    r.render(first);
    const auto second = r.plan(o);
    EXPECT_FALSE(has_pass(second, "shadow[0]"));
    EXPECT_TRUE(left_out(second, "shadow[0]"));
    EXPECT_FALSE(has_pass(second, "surface[bust]"));
    EXPECT_TRUE(left_out(second, "surface[bust]"));
    EXPECT_TRUE(has_pass(second, "irradiance[bust]"));
    // The kept frame is the same image as the first.
    const auto img1 = r.read_hdr();
    const auto run = r.render(second);
    if (context().timestamps_supported()) {
        std::vector<std::string> ran;
        for (const auto& t : run.timings) ran.push_back(t.name);
        EXPECT_EQ(ran, second.pass_names());
    }
    const auto img2 = r.read_hdr();
    ASSERT_EQ(img1.rgba.size(), img2.rgba.size());
    for (size_t i = 0; i < img1.rgba.size(); ++i) ASSERT_EQ(img1.rgba[i], img2.rgba[i]) << "element " << i;

    // A new irradiance size re-bakes; the shadow map stays.
    o.irradiance_size = 512;
    const auto resized = r.plan(o);
    EXPECT_TRUE(has_pass(resized, "surface[bust]"));
    EXPECT_FALSE(has_pass(resized, "shadow[0]"));
    r.render(resized);

    // Moving the light re-renders its map (the image then matches a fresh renderer's).
    auto light = scene.lights[0];
    light.direction = glm::normalize(light.direction + glm::vec3(0.3f, 0, 0));
    r.set_light(0, light);
    const auto moved = r.plan(o);
    EXPECT_TRUE(has_pass(moved, "shadow[0]"));
    r.render(moved);
    const auto img_moved = r.read_hdr();
    auto scene_moved = scene;
    scene_moved.lights[0] = light;
    render::Renderer fresh(context(), scene_moved);
    fresh.render(fresh.plan(o));
    const auto img_fresh = fresh.read_hdr();
    ASSERT_EQ(img_moved.rgba.size(), img_fresh.rgba.size());
    for (size_t i = 0; i < img_moved.rgba.size(); ++i) ASSERT_EQ(img_moved.rgba[i], img_fresh.rgba[i]) << "element " << i;

    // A second shadowed light gets its own map and keeps the first's; when the first stops
    // casting, the second's map moves to slot 0 and is drawn again there.
    auto fill = scene.lights[1];
    ASSERT_FALSE(fill.cast_shadows) << "fixture: the fill light casts no shadows";
    fill.cast_shadows = true;
    r.set_light(1, fill);
    const auto two = r.plan(o);
    EXPECT_FALSE(has_pass(two, "shadow[0]"));
    EXPECT_TRUE(has_pass(two, "shadow[1]"));
    r.render(two);
    light.cast_shadows = false;
    r.set_light(0, light);
    const auto second_only = r.plan(o);
    EXPECT_TRUE(has_pass(second_only, "shadow[1]"));
    r.render(second_only);
    const auto img_slot = r.read_hdr();
    scene_moved.lights[0] = light;
    scene_moved.lights[1] = fill;
    render::Renderer fresh2(context(), scene_moved);
    fresh2.render(fresh2.plan(o));
    const auto img_fresh2 = fresh2.read_hdr();
    ASSERT_EQ(img_slot.rgba.size(), img_fresh2.rgba.size());
    for (size_t i = 0; i < img_slot.rgba.size(); ++i) ASSERT_EQ(img_slot.rgba[i], img_fresh2.rgba[i]) << "element " << i;

    // Deforming mesh: rasterised irradiance with the reason, shadow map every frame.
    auto deforming = scene;
    deforming.objects[0].is_static = false;
    render::Renderer d(context(), deforming);
    d.render(d.plan(o));
    const auto dplan = d.plan(o);
    EXPECT_TRUE(has_pass(dplan, "shadow[0]"));
    EXPECT_FALSE(has_pass(dplan, "surface[bust]"));
    const auto& irr = pass_named(dplan, "irradiance[bust]");
    EXPECT_EQ(irr.kind, render::PassKind::Irradiance);
    EXPECT_NE(irr.why.find("deforming"), std::string::npos) << irr.why;
}

// A texture of one-texel stripes (500^2, so its texels do not line up with the 128^2 atlas') on a
// slab at normal incidence, pre-scatter mix 1: the irradiance texels must all hold the stripes'
// average, E (1 - F(eta, 1)) x 1/2, as the mip chain gives (level ~2 averages 4 x 4 texels; sRGB
// levels are averaged in linear space). Sampling level 0 only aliases the stripes into texels
// anywhere between 0 and 1 of it.
TEST_F(GpuTest, MaterialTexturesAreMipmapped) {
    auto scene = slab_scene(test_profile(), {1, 1}, 100.0f);
    scene::Image8 img;
    img.width = img.height = 500;
    img.srgb = true;
    img.origin = "test:stripes";
    img.rgba.resize(size_t(500) * 500 * 4);
    for (int y = 0; y < 500; ++y)
        for (int x = 0; x < 500; ++x) {
            uint8_t* p = &img.rgba[(size_t(y) * 500 + x) * 4];
            p[0] = p[1] = p[2] = (x % 2) ? 255 : 0;
            p[3] = 255;
        }
    auto& m = scene.objects[0].material;
    m.albedo_texture = img;
    m.pre_scatter_mix = 1.0f;
    render::Renderer r(context(), scene);
    render::RenderOptions o;
    o.width = o.height = 128;
    o.irradiance_size = 128;
    o.specular = false;
    r.render(r.plan(o));
    const auto irr = r.read_resource("irradiance[slab]");
    const double expected = 0.5 * (1.0 - m.specular_intensity * sss::fresnel_dielectric(m.eta, 1.0));
    double lo = 1e30, hi = 0;
    // Interior texels (away from the slab's border, where the bilinear footprint leaves the chart).
    for (int y = 8; y < 120; ++y)
        for (int x = 8; x < 120; ++x) {
            const double v = pixel(irr, x, y).g;
            lo = std::min(lo, v), hi = std::max(hi, v);
        }
    std::printf("striped albedo through the mip chain: irradiance %.5f .. %.5f, expected %.5f\n", lo, hi, expected);
    // 8-bit sRGB levels: 0.5 is stored as 187 or 188 / 255 (0.497 or 0.503 in linear).
    EXPECT_NEAR(lo / expected, 1.0, 0.01);
    EXPECT_NEAR(hi / expected, 1.0, 0.01);
}
