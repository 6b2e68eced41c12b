// Reference frames computed once and kept on disk, keyed by the scene's content, the frame size,
// every reference option and the reference library's sources, so a rerun of sss-bench reads them
// back instead of recomputing (brute on the bust at 640x360 takes minutes on two cores).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "reference/frame.h"
#include "scene/scene.h"

namespace bench {

// FNV-1a over everything of the scene a frame depends on: camera, lights, ambient, background,
// every object's mesh, transform, units and material (textures and profile included).
uint64_t scene_hash(const scene::Scene& scene);

struct TimedReference {
    reference::ReferenceFrame frame;
    double seconds = 0;      // wall time of the run that made it (stored with the frame)
    bool from_cache = false;
};

class ReferenceCache {
public:
    // An empty directory turns caching off.
    explicit ReferenceCache(std::filesystem::path dir) : dir_(std::move(dir)) {}

    // The cached frame for (scene, options), or a fresh render_reference run that is then stored.
    // `name` only makes the file name readable.
    TimedReference get(const scene::Scene& scene, const std::string& name, const reference::ReferenceOptions& options);

    static std::string key(uint64_t scene_hash, const reference::ReferenceOptions& options);

private:
    std::filesystem::path dir_;
};

}  // namespace bench
