// Writes the fuzz targets' seed corpora, all made by the project: the shipped scenes and profiles
// (the embedded asset table), a layer file of the three-layer skin preset, and small glTF meshes
// (slab and sphere, binary and text, with and without indices' neighbours such as a node DAG).
//   fuzz-seeds OUT_DIR   ->  OUT_DIR/{scene,profile,layers,gltf}/...
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "scene/embedded_assets.h"
#include "scene/procedural_meshes.h"
#include "sss/diffusion.h"

namespace fs = std::filesystem;

namespace {

void write(const fs::path& p, std::string_view text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "fuzz-seeds: error: usage: fuzz-seeds OUT_DIR\n");
        return 1;
    }
    const fs::path out = argv[1];
    try {
        int n = 0;
        for (const auto& a : scene::embedded_assets()) {
            const std::string name(a.name);
            const std::string flat = fs::path(name).filename().string();
            if (name.rfind("scenes/", 0) == 0) write(out / "scene" / flat, a.content);
            if (name.rfind("profiles/", 0) == 0) write(out / "profile" / flat, a.content);
            ++n;
        }
        // Scenes that reach the embedded profiles from another directory and every procedural kind.
        write(out / "scene" / "procedural.json",
              R"({"schema": "skin-scene/1", "camera": {"position": [0, 0, 300], "projection": "orthographic", "ortho_height": 200},
 "lights": [{"type": "spot", "position": [0, 0, 200], "direction": [0, 0, -1], "cast_shadows": true, "shadow_map_size": 64}],
 "objects": [{"name": "a", "mesh": {"procedural": "slab", "subdivisions": 2, "thickness": 5},
              "material": {"profile": "embedded:profiles/marble.json", "roughness": 0.5}},
             {"name": "b", "mesh": {"procedural": "sphere", "segments": 8}, "transform": {"translation": [1, 2, 3], "scale": 2}},
             {"name": "c", "mesh": {"procedural": "bust", "resolution": 16}, "uv_flip_v": true}]})");
        write(out / "layers" / "skin3.json", sss::layer_stack_to_json(sss::skin_three_layer_preset()).dump(1));
        write(out / "layers" / "two.json",
              R"({"layers": [{"name": "top", "thickness_mm": 0.25, "eta": 1.4, "sigma_a": [0.1, 0.2, 0.3], "sigma_s": [10, 10, 10], "g": [0.8, 0.8, 0.8]},
 {"semi_infinite": true, "sigma_a": [0.01, 0.02, 0.03], "sigma_s_prime": [1, 1, 1]}]})");
        const scene::Mesh slab = scene::make_slab(10, 10, 0, {1, 1}, 1), sphere = scene::make_sphere(1, 4);
        scene::write_glb(slab, out / "gltf" / "slab.glb");
        scene::write_glb(sphere, out / "gltf" / "sphere.glb");
        scene::write_gltf_text(slab, out / "gltf" / "slab.gltf");
        std::printf("fuzz-seeds: wrote %d embedded assets and 7 generated seeds to %s\n", n, out.string().c_str());
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fuzz-seeds: error: %s\n", e.what());
        return 1;
    }
}
