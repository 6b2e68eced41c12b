// libFuzzer target: the glTF reader (text .gltf and binary .glb, told apart by the "glTF" magic).
// External buffers resolve in a directory that does not exist, so only the input's own bytes
// (GLB chunk, data: URIs) are read. Any input gives a mesh whose indices are in range, or a
// one-line scene::SceneError.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.h"
#include "scene/scene_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    try {
        const scene::Mesh m = scene::parse_gltf_mesh(bytes, "fuzz.gltf", "/nonexistent-fuzz-dir", size % 2 == 1);
        fuzz::require(!m.indices.empty() && m.indices.size() % 3 == 0, "mesh without whole triangles accepted");
        for (uint32_t i : m.indices) fuzz::require(i < m.vertices.size(), "index out of range accepted");
    } catch (const scene::SceneError& e) {
        fuzz::require_one_line(e.what());
    }
    return 0;
}
