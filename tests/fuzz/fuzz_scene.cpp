// libFuzzer target: the scene loader (JSON -> scene::Scene). Paths resolve in the embedded asset
// table, so a mutated scene reaches profiles and procedural meshes but no file of this machine.
// Contract under test: any input gives a Scene or a one-line scene::SceneError, in bounded time.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.h"
#include "scene/scene_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    try {
        const scene::Scene s = scene::parse_scene_json(text, "embedded:scenes", "fuzz.json");
        fuzz::require(!s.objects.empty(), "a scene without objects was accepted");
    } catch (const scene::SceneError& e) {
        fuzz::require_one_line(e.what());
    }
    return 0;
}
