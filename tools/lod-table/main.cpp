// lod-table: the measurements behind method auto (src/render/lod.cpp). The default scene's bust is
// rendered with its camera moved along its line of sight to each factor of its distance, with
// texture space at the plan's size, screen space and local diffuse (specular off: diffuse radiance,
// as sss-bench measures it), and each cheaper method's frame is compared with texture space's:
// relative RMS of |a - b| / max(b, guard), worst channel, over the pixels both cover away from the
// silhouette (reference::compare_images, covered_interior). That is the jump a switch from texture
// space to the method shows at that footprint. Prints one lod.cpp row per factor:
//   {pixel_mm / sigma_w, local, screen},
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/cli.h"
#include "gpu/context.h"
#include "reference/metrics.h"
#include "render/lod.h"
#include "render/renderer.h"
#include "scene/scene_loader.h"

int main(int argc, char** argv) {
    CLI::App app{"lod-table: measure method auto's error table (local diffuse and screen space against texture space)"};
    std::string size = "320x180", device;
    std::vector<double> factors{0.25, 0.35, 0.5, 0.7, 1.0, 1.4, 2.0, 2.8, 4.0, 5.6, 8.0, 16.0};
    app.add_option("--size", size, "frame size WxH")->capture_default_str();
    app.add_option("--factors", factors, "camera distances as factors of the default scene's")->delimiter(',');
    app.add_option("--device", device, "Vulkan device: gpu | cpu | index | name substring");
    if (const auto rc = cli::parse(app, argc, argv, "lod-table")) return *rc;
    try {
        render::RenderOptions o;
        std::tie(o.width, o.height) = cli::parse_size(size, "--size");
        o.specular = false;
        gpu::ContextOptions co;
        co.device = device;
        gpu::Context ctx(co);
        for (double f : factors) {
            scene::Scene s = scene::default_scene();
            s.camera.position = s.camera.target + float(f) * (s.camera.position - s.camera.target);
            render::Renderer r(ctx, s);
            auto frame = [&](render::Method m, scene::ImageRgba32f& depth) {
                o.method = m;
                r.render(r.plan(o));
                depth = r.read_resource("depth");
                return r.read_hdr();
            };
            scene::ImageRgba32f dt, ds, dl;
            const auto tex = frame(render::Method::TextureSpace, dt);
            const auto scr = frame(render::Method::Screen, ds);
            const auto loc = frame(render::Method::Off, dl);
            const auto mask = reference::covered_interior(dt, ds);
            size_t n = 0;
            for (bool b : mask) n += b;
            const double e_screen = reference::compare_images(scr, tex, mask).worst_relative_rms();
            const double e_local = reference::compare_images(loc, tex, reference::covered_interior(dt, dl)).worst_relative_rms();
            const auto& st = r.stats()[0];
            const auto& obj = s.objects[0];
            const double pixel_mm = st.radius / obj.world_units_per_mm / render::screen_radius_px(s.camera, o, st.center, st.radius);
            std::printf("        {%.4f, %.4f, %.4f},  // factor %.2f: pixel %.3f mm, %zu pixels\n",
                        pixel_mm / render::profile_sigma_mm(*obj.material.profile), e_local, e_screen, f, pixel_mm, n);
        }
        return 0;
    } catch (const std::exception& e) {
        cli::print_error("lod-table", e.what());
        return 1;
    }
}
