// make-assets OUT_DIR [--preview DIR]
// Writes bust.glb, slab.glb and sphere.glb (the procedural meshes of the default scenes) to OUT_DIR.
// --preview also writes bust-uv.png (the UV atlas, charts shaded by normal) and bust-view.png (a
// software-rasterised 3/4 view), to check by eye that the bust looks like a head.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/image_io.h"
#include "scene/procedural_meshes.h"

namespace {

struct Canvas {
    int w, h;
    scene::ImageRgba8 img;
    std::vector<float> depth;
    Canvas(int w_, int h_, uint8_t bg) : w(w_), h(h_), depth(size_t(w_) * h_, 1e30f) {
        img.width = w;
        img.height = h;
        img.rgba.assign(size_t(w) * h * 4, bg);
        for (size_t p = 3; p < img.rgba.size(); p += 4) img.rgba[p] = 255;
    }
    // Fills the triangle (pixel coordinates, depth z) with a colour per pixel from barycentrics.
    template <class Shade>
    void triangle(glm::vec3 a, glm::vec3 b, glm::vec3 c, Shade shade) {
        const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if (area == 0.0f) return;
        const int x0 = std::max(0, int(std::floor(std::min({a.x, b.x, c.x})))), x1 = std::min(w - 1, int(std::ceil(std::max({a.x, b.x, c.x}))));
        const int y0 = std::max(0, int(std::floor(std::min({a.y, b.y, c.y})))), y1 = std::min(h - 1, int(std::ceil(std::max({a.y, b.y, c.y}))));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const glm::vec2 p(x + 0.5f, y + 0.5f);
                const float w0 = ((b.x - p.x) * (c.y - p.y) - (b.y - p.y) * (c.x - p.x)) / area;
                const float w1 = ((c.x - p.x) * (a.y - p.y) - (c.y - p.y) * (a.x - p.x)) / area;
                const float w2 = 1.0f - w0 - w1;
                if (w0 < 0 || w1 < 0 || w2 < 0) continue;
                const float z = w0 * a.z + w1 * b.z + w2 * c.z;
                float& d = depth[size_t(y) * w + x];
                if (z >= d) continue;
                d = z;
                const glm::vec3 col = glm::clamp(shade(w0, w1, w2), 0.0f, 1.0f);
                uint8_t* px = &img.rgba[(size_t(y) * w + x) * 4];
                for (int k = 0; k < 3; ++k) px[k] = uint8_t(std::lround(255.0f * std::pow(col[k], 1.0f / 2.2f)));
            }
    }
};

void preview(const scene::Mesh& mesh, const std::filesystem::path& dir) {
    const auto& V = mesh.vertices;
    const auto& I = mesh.indices;
    Canvas uv(1024, 1024, 0);
    for (size_t t = 0; t < I.size(); t += 3) {
        const scene::Vertex *a = &V[I[t]], *b = &V[I[t + 1]], *c = &V[I[t + 2]];
        const auto px = [](const scene::Vertex* v) { return glm::vec3(v->uv.x * 1024.0f, v->uv.y * 1024.0f, 0.0f); };
        uv.triangle(px(a), px(b), px(c), [&](float w0, float w1, float w2) {
            return 0.5f + 0.5f * glm::normalize(w0 * a->normal + w1 * b->normal + w2 * c->normal);
        });
    }
    scene::write_png(dir / "bust-uv.png", uv.img);

    Canvas view(768, 768, 20);
    const glm::mat4 vp = glm::perspective(glm::radians(30.0f), 1.0f, 100.0f, 2000.0f) *
                         glm::lookAt(glm::vec3(430, 90, 560), glm::vec3(0, 5, 0), glm::vec3(0, 1, 0));
    const glm::vec3 light = glm::normalize(glm::vec3(0.55f, 0.5f, 0.67f));  // toward the key light
    std::vector<glm::vec3> screen(V.size());
    for (size_t i = 0; i < V.size(); ++i) {
        const glm::vec4 clip = vp * glm::vec4(V[i].position, 1.0f);
        const glm::vec3 ndc = glm::vec3(clip) / clip.w;
        screen[i] = {(ndc.x * 0.5f + 0.5f) * view.w, (0.5f - ndc.y * 0.5f) * view.h, ndc.z};
    }
    for (size_t t = 0; t < I.size(); t += 3) {
        const scene::Vertex *a = &V[I[t]], *b = &V[I[t + 1]], *c = &V[I[t + 2]];
        view.triangle(screen[I[t]], screen[I[t + 1]], screen[I[t + 2]], [&](float w0, float w1, float w2) {
            const glm::vec3 n = glm::normalize(w0 * a->normal + w1 * b->normal + w2 * c->normal);
            const glm::vec2 st = w0 * a->uv + w1 * b->uv + w2 * c->uv;
            const bool checker = (int(st.x * 32) + int(st.y * 32)) % 2;  // shows UV stretch
            return glm::vec3(0.72f, 0.45f, 0.35f) * (0.08f + std::max(0.0f, glm::dot(n, light))) * (checker ? 1.0f : 0.85f);
        });
    }
    scene::write_png(dir / "bust-view.png", view.img);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2 && !(argc == 4 && std::string(argv[2]) == "--preview")) {
        std::fprintf(stderr, "usage: make-assets OUT_DIR [--preview DIR]\n");
        return 2;
    }
    try {
        const std::filesystem::path out = argv[1];
        std::filesystem::create_directories(out);
        // The parameters of the default scenes (assets/scenes/*.json), in mm.
        const scene::Mesh bust = scene::make_bust(128);
        scene::write_glb(bust, out / "bust.glb");
        scene::write_glb(scene::make_slab(100.0f, 100.0f, 0.0f, {1.0f, 1.0f}, 16), out / "slab.glb");
        scene::write_glb(scene::make_sphere(50.0f, 96), out / "sphere.glb");
        if (argc == 4) {
            std::filesystem::create_directories(argv[3]);
            preview(bust, argv[3]);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "make-assets: %s\n", e.what());
        return 1;
    }
    return 0;
}
