// Helpers shared by the scene tests.
#pragma once

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "scene/scene.h"

namespace scene_test {

// A fresh directory under the system temp dir for one test.
inline std::filesystem::path temp_dir(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() / ("skin-scene-test-" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

// Edges (after welding vertices by exact position) -> number of triangles using them.
inline std::map<std::pair<uint32_t, uint32_t>, int> welded_edge_use(const scene::Mesh& mesh) {
    std::map<std::tuple<float, float, float>, uint32_t> ids;
    std::vector<uint32_t> weld(mesh.vertices.size());
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
        const auto& p = mesh.vertices[i].position;
        weld[i] = ids.emplace(std::make_tuple(p.x, p.y, p.z), uint32_t(ids.size())).first->second;
    }
    std::map<std::pair<uint32_t, uint32_t>, int> use;
    for (size_t t = 0; t < mesh.indices.size(); t += 3)
        for (int k = 0; k < 3; ++k) {
            uint32_t a = weld[mesh.indices[t + k]], b = weld[mesh.indices[t + (k + 1) % 3]];
            if (a > b) std::swap(a, b);
            ++use[{a, b}];
        }
    return use;
}

// The message must be one line and contain every `parts` string.
inline void expect_one_line_naming(const std::string& message, std::initializer_list<std::string> parts) {
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const auto& p : parts) EXPECT_NE(message.find(p), std::string::npos) << "expected \"" << p << "\" in: " << message;
}

}  // namespace scene_test
