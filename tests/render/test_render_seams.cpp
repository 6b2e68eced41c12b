// Light across UV seams (issue 8): the radiance of a smooth, lit surface is continuous, so where a
// seam crosses a lit region the frame must show no step there. Measured on the meridian seam of a
// 50 mm sphere seen from behind (orthographic), GPU Gems 3 skin, lit 37 degrees off the seam's
// normal: the step is the jump of the radiance between the two pixel columns either side of the
// seam, less the smooth trend (the median jump of the neighbouring column pairs). Issue 8 bounds it
// by 1 % of the plateau (the brightest radiance of the lit sphere, where the light falls at normal
// incidence); it is also printed against the local radiance, the stricter figure. The same measure
// 60 pixels away from the seam is the floor it is read against.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "render_test_util.h"

using namespace skin_test;

namespace {

scene::Scene seam_sphere() {
    scene::Scene s = slab_scene(gpugems3_profile(), {1, 1}, 56.0f);
    s.objects[0].name = "sphere";
    s.objects[0].mesh = scene::make_sphere(25.0f, 128);
    s.objects[0].material.specular_intensity = 0.0f;  // diffuse only: the step is the blur's
    s.camera.position = {0, 0, -200};                  // behind: the meridian seam (phi = 0, -z) faces it
    const float a = 37.0f * 3.14159265f / 180.0f;
    s.lights[0].direction = {-std::sin(a), 0.0f, std::cos(a)};  // travelling towards +z, 37 deg off -z
    return s;
}

// Worst step over the rows of the middle band, per channel, at the column boundary x0 | x0 + 1:
// against the local radiance, or (plateau > 0) against the plateau.
glm::dvec3 step_at(const scene::ImageRgba32f& img, int x0, const glm::dvec3& plateau = glm::dvec3(0)) {
    glm::dvec3 worst{0};
    for (int y = img.height / 2 - img.height / 8; y <= img.height / 2 + img.height / 8; ++y)
        for (int c = 0; c < 3; ++c) {
            const auto L = [&](int x) { return double(pixel(img, x, y)[c]); };
            std::vector<double> jumps;
            for (int k = 2; k <= 8; ++k) {
                jumps.push_back(L(x0 + k + 1) - L(x0 + k));
                jumps.push_back(L(x0 - k + 1) - L(x0 - k));
            }
            std::nth_element(jumps.begin(), jumps.begin() + jumps.size() / 2, jumps.end());
            const double trend = jumps[jumps.size() / 2];
            const double scale = plateau[c] > 0 ? plateau[c] : 0.5 * (L(x0) + L(x0 + 1));
            if (scale > 0) worst[c] = std::max(worst[c], std::abs(L(x0 + 1) - L(x0) - trend) / scale);
        }
    return worst;
}

}  // namespace

TEST_F(GpuTest, NoStepWhereAUvSeamCrossesALitRegion) {
    const auto scene = seam_sphere();
    render::Renderer r(context(), scene);
    render::RenderOptions o;
    o.width = o.height = 512;
    const auto plan = r.plan(o);
    std::printf("[seams] %s", plan.explain().c_str());
    ASSERT_TRUE(plan.objects[0].cross_seams);
    r.render(plan);
    const auto hdr = r.read_hdr();
    ASSERT_TRUE(all_finite(hdr));
    const int x0 = o.width / 2 - 1;  // the seam lies between columns x0 and x0 + 1
    glm::dvec3 plateau{0};
    for (int y = 0; y < hdr.height; ++y)
        for (int x = 0; x < hdr.width; ++x) plateau = glm::max(plateau, glm::dvec3(pixel(hdr, x, y)));
    const glm::dvec3 seam = step_at(hdr, x0, plateau), local = step_at(hdr, x0), away = step_at(hdr, x0 + 60, plateau);
    std::printf("[seams] step across the seam (r, g, b): %.4f %.4f %.4f of the plateau (%.4f %.4f %.4f of the local "
                "radiance); 60 px away: %.4f %.4f %.4f of the plateau\n",
                seam.r, seam.g, seam.b, local.r, local.g, local.b, away.r, away.g, away.b);
    for (int c = 0; c < 3; ++c) EXPECT_LT(seam[c], 0.01) << "channel " << c;
    // Without the seam map (each chart blurred alone) the same frame steps by several per cent:
    // the measure sees what the map fixes.
    o.cross_seams = false;
    const auto alone_plan = r.plan(o);
    EXPECT_FALSE(alone_plan.objects[0].cross_seams);
    r.render(alone_plan);
    const glm::dvec3 alone = step_at(r.read_hdr(), x0, plateau);
    std::printf("[seams] charts blurred alone: %.4f %.4f %.4f of the plateau\n", alone.r, alone.g, alone.b);
    EXPECT_GT(alone.r, 0.01);
}
