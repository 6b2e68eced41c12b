// The frame plan: which passes run this frame, at what size, and why the others do not.
// It is plain data, made on the CPU before any command is recorded; the renderer only executes
// it. Leaving a pass out or changing a resolution is a change here, never in draw code.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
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

// texture: texture-space diffusion for every object with a profile; off: local diffuse;
// screen: screen-space diffusion (issue 9) from the same profiles; auto: per object and frame the
// cheapest of the three whose error predicted from measurements (src/render/lod.h) stays under
// RenderOptions::error_budget.
enum class Method { TextureSpace, Off, Screen, Auto };
const char* method_name(Method m);
// "texture" | "off" | "screen" | "auto" (the command lines' --method); std::nullopt otherwise.
std::optional<Method> parse_method(const std::string& name);
// What the plan chose for one object.
enum class ObjectMethod { Local, TextureSpace, ScreenSpace };
const char* object_method_name(ObjectMethod m);
// Transmission through thin parts (issue 10): the plan's rule (Auto), or forced on / off (tests,
// benchmarks: On still needs a transmittance table and a shadowed light).
enum class Transmission { Auto, On, Off };

struct RenderOptions {
    uint32_t width = 1280, height = 720;
    Method method = Method::TextureSpace;
    uint32_t irradiance_size = 0;    // 0: follow the object's screen footprint
    bool stretch_correction = true;  // false: one constant mm-per-uv for the whole atlas (tests)
    bool specular = true;            // the specular layer (Fresnel terms stay either way)
    float exposure = 1.0f;
    bool floor_pass = false;         // benchmark: add a plain texelFetch copy of the irradiance
    bool exitance_pass = false;      // tests, --dump-passes: diffuse exitance M(x) in texture space
    Transmission transmission = Transmission::Auto;
    // Static meshes: bake the surface (position, normal, tangent frame, texel footprint) into the
    // atlas once and run the irradiance pass over its texels. false: rasterise the mesh into the
    // atlas every frame, as deforming meshes always do (tests compare the two).
    bool baked_surface = true;
    // Largest lookup error a reduced-resolution level may add, as a fraction of the channel's
    // total reflectance (see make_frame_plan).
    double level_error_budget = 0.005;
    // A level may be looked up as a cubic B-spline (4 bilinear fetches; its variance h^2/3 left out
    // of the level's blur) where that lets it run at a lower resolution than a bilinear lookup.
    // false: every level bilinear (comparison).
    bool bspline_levels = true;
    // Largest error at a hard shadow edge, against the physical response of the whole profile,
    // that the plan accepts without a note (see expected_edge_error).
    double edge_error_budget = 0.03;
    // Method auto: largest predicted error (relative RMS difference of the diffuse radiance from
    // texture space's, see src/render/lod.h) accepted per object.
    double error_budget = 0.02;
    // Blur taps that leave a chart next to a UV seam continue in the partner chart (the seam map,
    // src/scene/uv_seams.h). false: each chart is blurred alone (comparison).
    bool cross_seams = true;
};

// A pass kind: what a planned pass draws. Adding one: the kind and its name here, its plan entry
// in make_frame_plan (with its images declared, ResourceDesc) and its recorder in renderer.cpp
// (PassRecording, listed in its table); images, layouts and barriers follow from the declarations.
enum class PassKind {
    Shadow, Stretch, StretchDilate,
    Transmission,     // light through thin parts (issue 10), before the irradiance pass
    Surface,          // static mesh: bake position, normal, tangent frame and footprint per atlas texel (once)
    Irradiance,       // the mesh rasterised into its atlas (deforming meshes, or baking switched off)
    IrradianceAtlas,  // a full-atlas pass over the baked surface's texels (static meshes)
    BlurU, BlurV, Exitance, Final, Tonemap, FloorCopy,
    // Screen-space diffusion (issue 9): one 1-D pass of the Gaussian chain over the camera pass'
    // diffuse irradiance along x or y, scissored to one object's pixels, the downsample that starts
    // a level at a coarser pixel grid, and the composite that adds the object's diffuse radiance to
    // the HDR image.
    ScreenDownsample, ScreenBlurX, ScreenBlurY,
    ScreenAccumulate,  // the weighted sum of an object's levels, on its finest grid
    ScreenComposite
};
inline const char* pass_kind_name(PassKind kind) {
    switch (kind) {
        case PassKind::Shadow: return "shadow";
        case PassKind::Stretch: return "stretch";
        case PassKind::StretchDilate: return "stretch-dilate";
        case PassKind::Transmission: return "transmission";
        case PassKind::Surface: return "surface";
        case PassKind::Irradiance: return "irradiance";
        case PassKind::IrradianceAtlas: return "irradiance-atlas";
        case PassKind::BlurU: return "blur-u";
        case PassKind::BlurV: return "blur-v";
        case PassKind::Exitance: return "exitance";
        case PassKind::Final: return "final";
        case PassKind::Tonemap: return "tonemap";
        case PassKind::FloorCopy: return "floor-copy";
        case PassKind::ScreenDownsample: return "screen-downsample";
        case PassKind::ScreenBlurX: return "screen-blur-x";
        case PassKind::ScreenBlurY: return "screen-blur-y";
        case PassKind::ScreenAccumulate: return "screen-accumulate";
        case PassKind::ScreenComposite: return "screen-composite";
    }
    return "?";
}

// Powers of two from a real size in texels: the nearest in log2, and the smallest >= x. 1 for
// x <= 1 or NaN, 2^31 for x >= 2^31 (the plan clamps them to its own ranges afterwards).
uint32_t round_pow2(double x);
uint32_t ceil_pow2(double x);

// Formats of the images the plan declares; the renderer maps each to one VkFormat (vk_format).
enum class ImageFormat {
    Rgba16f,   // linear colour: irradiance, blur levels, stretch, HDR
    Rgba32f,   // the baked surface: positions and directions (matches 32-bit interpolants)
    Rgba8,     // the tone-mapped frame (sRGB-encoded by the shader)
    Depth32f,  // depth: shadow maps, the camera's depth, the bake's coverage mask
};
const char* image_format_name(ImageFormat format);

// How a pass uses an image. The renderer derives from it the image's usage flags, its layout
// during the pass and the barrier before it; a recorder binds what its pass declares.
//   Sampled          read in a shader through a sampler (texture, texelFetch)
//   ColorAttachment  written as a colour target (cleared first, or loaded by a pass that adds to
//                    what is there: the screen-space passes, within their object's rectangle)
//   DepthAttachment  written: depth target, cleared to 1; read: depth test only (loaded, not written)
//   Storage          image load/store (none of today's passes)
//   Transfer         copy source (read) or destination (write)
enum class Access { Sampled, ColorAttachment, DepthAttachment, Storage, Transfer };
const char* access_name(Access access);

// One image a pass reads or writes, described fully: the renderer creates images and orders
// their uses from these alone (no table of formats by name).
struct ResourceDesc {
    std::string name;               // unique in the frame, e.g. "level[bust][2]" (names below)
    ImageFormat format = ImageFormat::Rgba16f;
    uint32_t width = 0, height = 0;
    Access access = Access::Sampled;
    // Kept across frames: a later plan may read it without writing it (shadow maps, stretch maps
    // and baked surfaces of static meshes). Any other image is written earlier in every frame
    // that reads it.
    bool kept = false;
};

// A screen-space level as the accumulate or composite pass looks it up (shaders/screen_common.glsl,
// level_lookup): its grid, its weight, the weight of the pixel's own irradiance where none of its
// grid's pixels around shows the same surface, and the depth difference that makes another surface.
struct ScreenLookup {
    uint32_t scale = 1;
    sss::Rgb weight{0, 0, 0}, fallback_weight{0, 0, 0};
    double depth_tolerance_mm = 0;
};

struct PlannedPass {
    PassKind kind;
    std::string name;               // unique in the frame, e.g. "blur-u[bust][2]"
    int object = -1, light = -1, level = -1;
    uint32_t width = 0, height = 0;
    // What the pass reads and writes, in the order its recorder binds them (see renderer.cpp).
    std::vector<ResourceDesc> reads, writes;
    const ResourceDesc* find_read(const std::string& resource) const;  // nullptr: not read
    std::string why;
    std::vector<BlurTap> taps;      // blur passes
    // Blur passes: the output is scaled by (s_u / s_u_typ)^e[0] (s_v / s_v_typ)^e[1], s the stretch
    // map's mm per uv at the output texel, s_typ the atlas' typical one (see make_frame_plan).
    std::array<float, 2> area_exponent{0.0f, 0.0f};
    // Second blur pass of a pair: its lines' geodesic curvature kappa (measured along the first
    // pass' axis) widens its variance by 1 + curvature_variance_mm2 kappa^2 (see make_frame_plan).
    double curvature_variance_mm2 = 0;
    // Both passes: (v_{k-1}, v_k), the variances before and after the level, for the widening by the
    // normal curvature of the pass' lines and (second pass) the weight of the 3-D distance's
    // kernel on a curved surface (see make_frame_plan; zero: none).
    std::array<double, 2> chord_variance_mm2{0, 0};
    // Blur passes of a level looked up as a cubic B-spline (or after one): the lookup's variance
    // along this pass' axis changes by s^2 dD at stretch s (dD = D_k - D_{k-1} in uv^2, D = 1 / (3
    // size^2)), which the pass leaves out. Its taps are made for v_kernel = dv_k - s_typ^2 dD (s_typ
    // the atlas' typical stretch); at stretch s they are scaled to the variance
    // dv_k - s^2 dD = v_kernel (lookup_scale - s^2 lookup_compensation), lookup_scale = dv_k / v_kernel,
    // lookup_compensation = dD / v_kernel (see make_frame_plan).
    double lookup_compensation = 0;
    double lookup_scale = 1;
    // Screen-space passes: the pixels they touch (x, y, width, height; the object's projected
    // bounds, so the cost follows the pixels it covers; in the pixels of the images it writes) and
    // the depth difference beyond which a tap is not on the centre's surface (mm).
    std::array<uint32_t, 4> rect{0, 0, 0, 0};
    double depth_tolerance_mm = 0;
    // Screen-space passes: frame pixels per pixel of the images they read (the level's grid: 1, 2,
    // 4, ...; a downsample writes a grid twice as coarse).
    uint32_t read_scale = 1;
    // Screen accumulate and composite: the levels they look up, in the order of their reads.
    std::vector<ScreenLookup> lookups;
    // Camera pass with screen-space objects: its colour targets after the first (what only the
    // screen-space passes read, each within its object's rectangle) are cleared only within these
    // rectangles (x, y, width, height) and left undefined elsewhere, so they cost the pixels the
    // objects cover, not the frame (5 % bust: 10 ms of the camera pass' 50 at 1280x720).
    std::vector<std::array<uint32_t, 4>> clear_rects;
};

struct LeftOut {
    std::string name, why;
};

struct PlannedLevel {
    int gaussian = -1;              // index into the profile's (sorted) Gaussians
    double variance_mm2 = 0;        // total variance of this level
    double increment_mm2 = 0;       // variance added by this level's blur
    uint32_t width = 0, height = 0; // resolution of this level's textures along u and along v
    sss::Rgb weight{0, 0, 0};
    int taps = 0;                   // bilinear fetches per texel, both passes
    bool v_first = false;           // blur-v runs before blur-u (see make_frame_plan)
    bool bspline = false;           // the camera pass looks it up as a cubic B-spline (else bilinear)
    uint32_t screen_scale = 1;      // screen space: frame pixels per pixel of the level's images
};

struct ObjectPlan {
    int object = -1;
    ObjectMethod method = ObjectMethod::Local;
    bool texture_space = false;     // method == TextureSpace
    bool screen_space() const { return method == ObjectMethod::ScreenSpace; }
    // Screen and texture space: the pixels (x, y, width, height) the object may cover, from its
    // projected mesh bounds (object_screen_rect).
    std::array<uint32_t, 4> screen_rect{0, 0, 0, 0};
    // Method auto: the choice, its predicted error and cost, and why (see src/render/lod.h).
    double predicted_error = -1;    // < 0: not predicted (method not auto)
    double predicted_cost = 0;      // GPU ms per frame (src/render/lod.h)
    std::string lod_why;
    // Irradiance texels along u and v (a pinned size is square; unpinned, each axis takes what the
    // first blurred level needs along it) and the larger of the two.
    uint32_t irradiance_width = 0, irradiance_height = 0;
    uint32_t irradiance_size = 0;
    uint32_t stretch_size = 0;
    std::string size_why;
    double texel_mm = 0;            // representative texel size (geometric mean of u and v)
    // Gaussians narrower than this (sigma, mm) are not blurred: their weight joins the unblurred
    // term, drawn at the pixel (frame_plan.cpp, plan_pixel_term: the texel, or screen space's cell,
    // or 4/3 mm where only the lights vary the irradiance).
    double pixel_term_sigma_mm = 0;
    // The irradiance texels are premultiplied by J (s_u / s_u_typ)^e[0] (s_v / s_v_typ)^e[1]
    // (area weights, see make_frame_plan).
    std::array<float, 2> irradiance_area_exponent{0.0f, 0.0f};
    std::vector<PlannedLevel> levels;
    sss::Rgb unblurred_weight{0, 0, 0};  // weight of the irradiance itself (sub-texel Gaussians)
    sss::Rgb total_reflectance{1, 1, 1}; // sum of all weights (local diffuse uses it)
    // The unblurred Gaussians (those of unblurred_weight), narrowest first: the camera pass draws
    // each with its own edge-resolved shadow (at most kMaxNarrow; the narrowest merged beyond).
    struct NarrowTerm {
        double sigma_mm = 0;
        sss::Rgb weight{0, 0, 0};
        // The width the camera pass draws it with: sqrt(sigma^2 + h^2/12), h the finest map texel
        // (the edge's place in the map is uncertain by a uniform +-h/2; see expected_edge_error).
        double drawn_sigma_mm = 0;
    };
    std::vector<NarrowTerm> narrow;
    // Bisection steps of their edge search: until its bracket (R/2, R = 3 sigma of the widest)
    // is below half a shadow-map texel, where the bilinear compare's ramp is linear.
    int narrow_steps = 1;
    // The first of them drawn with the terminator ramp (3 sigma at least a pixel); those before it
    // take the clamped cosine as it is.
    int narrow_ramp_from = 0;
    int camera_level_count() const { return int(levels.size()); }
    double pixel_mm = 0;                 // surface width of a pixel at the object's distance
    // Expected largest error at a hard shadow edge, per channel, as a fraction of the plateau:
    // the unblurred Gaussians' share (expected_edge_error).
    sss::Rgb edge_error{0, 0, 0};
    // Transmission through thin parts: the pass transmission[o] runs (light through the far face,
    // from the shadow maps' depth and the profile's transmittance table) for these lights.
    std::vector<int> transmission_lights;
    bool transmission() const { return !transmission_lights.empty(); }
    bool cross_seams = false;  // the blur passes read across the mesh's UV seams (seam map)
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
// Side of the seam map the blur passes read (uv_seams.h): texel-centre coverage at this size.
inline constexpr int kSeamMapSize = 512;

struct ThinPartsMemo;

struct PlanState {
    std::vector<bool> stretch_ready;   // per object: a stretch map from an earlier frame is valid
    std::vector<std::array<uint32_t, 2>> surface_size;  // per object: width, height of the surface atlas baked in an earlier frame (0: none)
    std::vector<bool> shadow_ready;    // per light: its shadow map from an earlier frame is still valid
                                       // (the light and every shadow caster unchanged since)
    ThinPartsMemo* thin_parts = nullptr;  // optional: answers of the transmission rule kept between frames
};

// Error of the unblurred Gaussians at a straight, hard shadow edge, per channel, as a fraction of
// the plateau W_c = sum_k w_kc. Physically the exitance across the edge is
//   M(d) / W_c = sum_k w_kc Phi(d / sigma_k) / W_c          (all Gaussians; d: distance to the edge)
// The blurred levels reproduce their terms. The unblurred ones are drawn in the camera pass, each
// with its own edge-resolved shadow, where d' is the distance to the edge as the shadow map places
// it: its bilinear compares cross 1/2 halfway between the last occluded and the first lit texel
// centre, so d' - d is uniform in [-delta, delta], delta = h/2 (h = map_texel_mm; 0: exact
// visibility). Each is drawn as Phi(d' / s_k) with s_k^2 = sigma_k^2 + h^2/12 (the Gaussian
// convolved with that uncertainty: for sigma_k << h the best guess is a ramp, not a step at d').
// The error is the worst placement's,
//   max_{d, u = +-delta} | sum_{k unblurred} w_kc (Phi((d + u) / s_k) - Phi(d / sigma_k)) | / W_c.
sss::Rgb expected_edge_error(const sss::DiffusionProfile& profile, const std::vector<bool>& unblurred,
                             double map_texel_mm);
// s_k above.
double drawn_narrow_sigma_mm(double sigma_mm, double map_texel_mm);

// A blurred level of total variance sigma^2 stored at texel h and looked up at the pixel: the
// largest error of its response to a sharp edge, Phi(x / sigma), as a fraction of its weight, over
// every x and every phase of the texel grid, at r = h / sigma.
// - bilinear: the linear-interpolation bound h^2/8 max|f''| = 0.242 r^2 / 8 (the texels hold the
//   level exactly);
// - cubic B-spline (Sigg & Hadwiger 2005, GPU Gems 2 ch. 20): the texels hold the level blurred by
//   sigma^2 - h^2/3 only, since a cubic B-spline of texel h adds variance h^2/3 at every phase (its
//   second moment is phase-independent, Marsden's identity; the tent's is not). What is left is the
//   B-spline's fourth-moment deviation from a Gaussian and the aliasing of the coarser samples,
//   measured by a scan of the reconstruction (0.27 % at r = 1 against 2.9 % bilinear). NaN for
//   r >= sqrt(3), where nothing is left for the blur.
double lookup_edge_error(double texel_per_sigma, bool bspline);

// Screen radius in pixels of a world bounding sphere, and the texture-space irradiance size the
// plan gives an object of that footprint (texels across, and the power of two it is rounded to).
double screen_radius_px(const Camera& cam, const RenderOptions& o, glm::vec3 center, float radius);
double footprint_irradiance_texels(const ObjectStats& st, double r_px, double radius_mm);
uint32_t footprint_irradiance_size(double texels);
// The representative texel (mm: the geometric mean of the two axes' median mm per uv over size) of
// an atlas of size^2 texels.
double atlas_texel_mm(const ObjectStats& st, uint32_t size);

FramePlan make_frame_plan(const Scene& scene, const std::vector<ObjectStats>& stats, const RenderOptions& options,
                          const PlanState& state);

// Resource names, shared by the plan and the renderer.
std::string hdr_name();            // the camera pass' linear HDR target
std::string ldr_name();            // the tone-mapped frame (PNG, swapchain)
std::string camera_depth_name();   // the camera pass' depth buffer
std::string shadow_map_name(int slot);
std::string stretch_name(const Object& o);
std::string irradiance_name(const Object& o);
std::string level_name(const Object& o, int level);
std::string blur_temp_name(const Object& o, int level);
std::string exitance_name(const Object& o);
std::string transmitted_name(const Object& o);
// Screen-space diffusion's images, shared by every screen-space object of the frame (each pass
// writes only its own object's pixels): the camera pass' diffuse irradiance times the
// pre-scatter albedo (a = coverage), the per-pixel exit factor (post-scatter albedo times L/M),
// depth and id (x: depth along the view axis in mm, y: object index + 1, 0 for anything else,
// z, w: surface mm per pixel along x and y), the blur's intermediate and the chain's levels.
// Levels on a coarser grid (scale s: s x s frame pixels a pixel) use images named "<name>/s"
// (screen_image_name): depth, id and mm per pixel, and the level's source, both written by a
// downsample pass over the object's rectangle; objects run their chains one after another.
inline constexpr const char* kScreenIrradiance = "screen-irradiance";
inline constexpr const char* kScreenExit = "screen-exit";
inline constexpr const char* kScreenDepth = "screen-depth";
inline constexpr const char* kScreenTemp = "screen-temp";
inline constexpr const char* kScreenSource = "screen-source";
inline constexpr const char* kScreenMask = "screen-mask";            // depth 0 on the object's pixels of a grid
inline constexpr const char* kScreenLevelSum = "screen-level-sum";  // the accumulate pass' weighted sum
std::string screen_image_name(const std::string& name, uint32_t scale);
std::string screen_level_name(int level);
// The pixels of a grid of scale x scale frame pixels (a width x height frame) that hold any of
// rect's frame pixels.
std::array<uint32_t, 4> screen_rect_at(const std::array<uint32_t, 4>& rect, uint32_t scale, uint32_t width, uint32_t height);
// Pixels (x, y, width, height) that an object-space box [lo, hi] placed by `model` may cover in a
// width x height frame of the camera (its 8 corners projected, a pixel more each side; the whole
// frame if a corner is behind the eye).
std::array<uint32_t, 4> screen_rect(const Camera& cam, const SceneBounds& bounds, const glm::mat4& model, glm::vec3 lo,
                                    glm::vec3 hi, uint32_t width, uint32_t height);
// screen_rect of an object's mesh bounds (ObjectStats' object-space box; {0, 0, 0, 0} without vertices).
std::array<uint32_t, 4> object_screen_rect(const Scene& scene, const SceneBounds& bounds, const Object& obj,
                                           const ObjectStats& st, const RenderOptions& options);

// What light `light` sends through the object's thin parts towards the camera (the plan's
// transmission rule, see make_frame_plan). Over vertices v facing the camera, a vertex is a lit
// thin part when it is thinner than the table's reach (t_v < reach), the light reaches its far
// face (cos_b = -N.L > 0 and the ray from the entry point P - t N towards the light leaves the
// mesh) and the camera sees it (the ray towards the eye leaves the mesh).
struct ThinPartsLit {
    sss::Rgb share{0, 0, 0};  // their transmission as a share of what the camera-facing surface
                              // reflects lit at normal incidence: sum_lit A_v cos_b T_c(t_v) / sum_v A_v R_c
    double area_mm2 = 0;      // area of those where cos_b T_c(t_v) >= cutoff R_c in some channel (--explain)
};
ThinPartsLit thin_parts_lit(const Scene& scene, const ObjectStats& stats, int object, int light);

// The rule above casts two rays per vertex. The renderer keeps its answers per (object, light)
// while the camera and the light stay where they were (the mesh is fixed for the renderer's life).
struct ThinPartsMemo {
    struct Entry {
        std::vector<double> key;  // camera and light placement the value was computed for
        ThinPartsLit value;
    };
    std::map<std::pair<int, int>, Entry> entries;
    int computed = 0;  // how many times the rays were cast (tests)
};

// The baked surface atlas of a static mesh (PassKind::Surface): kSurfaceAttachments float
// images, object space, one texel per irradiance texel:
//   0 position (w: 1 where a chart covers the texel), 1 normal, 2 tangent (w: handedness),
//   3, 4 dP/dx, dP/dy: the position's step to the next texel along u and v (the shadow filter's footprint)
// and a depth mask (0 where covered, 1 elsewhere) that lets the irradiance pass skip empty texels.
inline constexpr int kSurfaceAttachments = 5;
std::string surface_name(const Object& o, int attachment);
std::string surface_mask_name(const Object& o);

}  // namespace render
