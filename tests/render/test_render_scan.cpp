// The real head scan from ../shared (CC BY 3.0, never copied into the repository): renders
// through the whole texture-space path with validation on, or skips when it is absent.
#include <filesystem>

#include "scene/scene_loader.h"
#include "render_test_util.h"

using namespace skin_test;

TEST_F(GpuTest, LeePerrySmithScanRendersFiniteAndLit) {
    SKIP_WITHOUT_HEAD_SCAN();
    const auto scene = scene::load_scene_file(std::string(SKIN_SOURCE_DIR) + "/assets/scenes/lee-perry-smith.json");
    render::Renderer r(context(), scene);
    render::RenderOptions o;
    o.width = 256;
    o.height = 192;
    o.irradiance_size = 512;
    const auto plan = r.plan(o);
    ASSERT_FALSE(plan.objects[0].levels.empty());
    r.render(plan);
    const auto hdr = r.read_hdr();
    ASSERT_TRUE(all_finite(hdr));
    // The head covers the middle of the frame and is lit: its mean radiance is well above the
    // background's, and no pixel is negative.
    double centre = 0;
    int n = 0;
    for (int y = hdr.height / 3; y < 2 * hdr.height / 3; ++y)
        for (int x = hdr.width / 3; x < 2 * hdr.width / 3; ++x, ++n) centre += pixel(hdr, x, y).r;
    for (float v : hdr.rgba) ASSERT_GE(v, 0.0f);
    EXPECT_GT(centre / n, 10.0 * scene.background.r + 0.02);
}
