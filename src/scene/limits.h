// Input limits of the scene library: what a scene, mesh or texture may ask for before it is refused
// with a one-line SceneError naming the limit (README "Hardening"). Each bound is far above what the
// shipped scenes and the Lee Perry-Smith scan use (17.7 k triangles, 4096^2 textures, 22 MiB glb),
// and low enough that reading, decoding and rendering such an input ends in bounded time.
#pragma once

#include <cstdint>

#include "sss/input_file.h"

namespace scene {

inline constexpr std::uintmax_t kMaxSceneFileBytes = sss::kMaxJsonFileBytes;        // 16 MiB of JSON
inline constexpr std::uintmax_t kMaxMeshFileBytes = std::uintmax_t(512) << 20;      // .gltf/.glb and each .bin
inline constexpr std::uintmax_t kMaxImageFileBytes = std::uintmax_t(512) << 20;     // one texture file
inline constexpr int kMaxTextureSide = 16384;                                       // texels along u or v
inline constexpr std::uint64_t kMaxTextureTexels = std::uint64_t(1) << 26;          // 64 Mi (8192^2): 256 MiB RGBA8
inline constexpr int kMaxNodeDepth = 64;                                            // glTF node nesting
inline constexpr std::uint64_t kMaxNodeVisits = 1 << 16;                            // glTF nodes reached, DAGs expanded
inline constexpr std::uint64_t kMaxMeshInstances = 4096;                            // glTF primitives drawn
inline constexpr std::uint64_t kMaxTriangles = std::uint64_t(1) << 22;              // per scene, all objects: 4 Mi
inline constexpr int kMaxObjects = 256;
inline constexpr double kMaxCoordinate = 1e9;  // |position|, |translation|, |scale| in world units (1e9 mm = 1000 km)

}  // namespace scene
