// JSON assets compiled into the library (assets/scenes/*.json, assets/profiles/*.json), so the
// default scene works from any directory. Scenes refer to them as "embedded:profiles/x.json".
#pragma once

#include <optional>
#include <string_view>
#include <vector>

namespace scene {

struct EmbeddedAsset {
    std::string_view name;     // path relative to assets/, e.g. "scenes/default.json"
    std::string_view content;
};

const std::vector<EmbeddedAsset>& embedded_assets();  // generated at build time
std::optional<std::string_view> find_embedded_asset(std::string_view name);

inline constexpr std::string_view kEmbeddedPrefix = "embedded:";

}  // namespace scene
