// The frame plan: which passes run this frame, at what size, and why the others do not.
// It is plain data, made on the CPU before any command is recorded; the renderer only executes
// it. Leaving a pass out or changing a resolution is a change here, never in draw code.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "render/blur_kernel.h"
#include "scene/mesh_stats.h"
#include "scene/scene.h"

namespace render {

// The renderer draws the CPU scene (src/scene/) and names its types unqualified.
using namespace scene;

enum class Method { TextureSpace, Off };

struct RenderOptions {
    uint32_t width = 1280, height = 720;
    Method method = Method::TextureSpace;
    uint32_t irradiance_size = 0;    // 0: follow the object's screen footprint
    bool stretch_correction = true;  // false: one constant mm-per-uv for the whole atlas (tests)
    bool specular = true;            // the specular layer (Fresnel terms stay either way)
    float exposure = 1.0f;
    bool floor_pass = false;         // benchmark: add a plain texelFetch copy of the irradiance
    bool exitance_pass = false;      // tests, --dump-passes: diffuse exitance M(x) in texture space
    // Largest bilinear-lookup error a reduced-resolution level may add, as a fraction of the
    // channel's total reflectance (see make_frame_plan).
    double level_error_budget = 0.005;
};

enum class PassKind { Shadow, Stretch, StretchDilate, Irradiance, BlurU, BlurV, Exitance, Final, Tonemap, FloorCopy };
const char* pass_kind_name(PassKind kind);

// Powers of two from a real size in texels: the nearest in log2, and the smallest >= x. 1 for
// x <= 1 or NaN, 2^31 for x >= 2^31 (the plan clamps them to its own ranges afterwards).
uint32_t round_pow2(double x);
uint32_t ceil_pow2(double x);

struct PlannedPass {
    PassKind kind;
    std::string name;               // unique in the frame, e.g. "blur-u[bust][2]"
    int object = -1, light = -1, level = -1;
    uint32_t width = 0, height = 0;
    std::vector<std::string> reads, writes;  // resource names
    std::string why;
    std::vector<BlurTap> taps;      // blur passes
};

struct LeftOut {
    std::string name, why;
};

struct PlannedLevel {
    int gaussian = -1;              // index into the profile's (sorted) Gaussians
    double variance_mm2 = 0;        // total variance of this level
    double increment_mm2 = 0;       // variance added by this level's blur
    uint32_t size = 0;              // resolution of this level's textures
    sss::Rgb weight{0, 0, 0};
    int taps = 0;                   // bilinear fetches per texel, both passes
};

struct ObjectPlan {
    int object = -1;
    bool texture_space = false;
    uint32_t irradiance_size = 0;
    uint32_t stretch_size = 0;
    std::string size_why;
    double texel_mm = 0;            // representative texel size at irradiance_size
    std::vector<PlannedLevel> levels;
    sss::Rgb unblurred_weight{0, 0, 0};  // weight of the irradiance itself (sub-texel Gaussians)
    sss::Rgb total_reflectance{1, 1, 1}; // sum of all weights (local diffuse uses it)
    std::vector<std::string> notes;
};

struct FramePlan {
    RenderOptions options;
    std::vector<PlannedPass> passes;
    std::vector<LeftOut> left_out;
    std::vector<ObjectPlan> objects;
    std::vector<int> shadowed_lights;  // light index per shadow map slot

    std::vector<std::string> pass_names() const;
    std::string explain() const;       // the --explain text
    nlohmann::json to_json() const;
};

// Inputs that change between frames without changing the scene.
struct PlanState {
    std::vector<bool> stretch_ready;   // per object: a stretch map from an earlier frame is valid
};

FramePlan make_frame_plan(const Scene& scene, const std::vector<ObjectStats>& stats, const RenderOptions& options,
                          const PlanState& state);

// Resource names, shared by the plan and the renderer.
std::string shadow_map_name(int slot);
std::string stretch_name(const Object& o);
std::string irradiance_name(const Object& o);
std::string level_name(const Object& o, int level);
std::string blur_temp_name(const Object& o, int level);
std::string exitance_name(const Object& o);

}  // namespace render
