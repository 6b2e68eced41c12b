#include "render/frame_plan.h"

#include "render/gpu_types.h"
#include "render/lod.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>

namespace render {

namespace {

// Plan constants. Each says why it has its value.
constexpr uint32_t kMinIrradianceSize = 128;   // below this the atlas' charts lose their gutters
constexpr uint32_t kMaxIrradianceSize = 2048;  // 32 MiB per RGBA16F level; beyond it lavapipe crawls
constexpr uint32_t kMinLevelSize = 32;
constexpr uint32_t kStaticStretchSize = 1024;  // made once, sampled bilinearly at any level size
// Whatever the error budget allows, a level's texel stays within 1.5 sigma of its Gaussian, so
// the taps of the next level still resolve it.
constexpr double kMaxTexelPerSigma = 1.5;
// A level looked up as a cubic B-spline leaves the lookup's variance out of its blur, s^2 h_uv^2/3
// along an axis at a texel of stretch s: at most this share of the level's increment where s is one
// standard deviation of ln s above that axis' median (ObjectStats' ln-stretch spread), so the blur
// has variance left to give up over most of the surface (beyond, blur.frag clamps it).
constexpr double kMaxLookupVariance = 0.9;
constexpr int kMaxHalfTaps = 15;
// Kernels end at 2.5 sigma: the 1.2 % of a 1-D Gaussian's mass beyond is folded inside by the
// variance-matched weights (the chain's variances stay exact); 3 sigma would cost 2 more fetches
// per pass for the first level.
constexpr double kKernelHalfWidthSigmas = 2.5;
// Screen space ends its kernels at 3 sigma: truncated at 2.5 sigma, the variance-matched weights
// widen the kernel's core by ~5 % (a truncated unit Gaussian has variance 0.911), which the
// 25-75 % width of an edge seen through one level shows (test profile, green: +3.5 % at 2.5 sigma,
// ScreenSpaceEdgeSeenAt45DegreesKeepsItsWidthInMm); at 3 sigma the variance is 0.973.
constexpr double kScreenKernelHalfWidthSigmas = 3.0;
// The texture carries only Gaussians at least a texel wide (the narrower ones are evaluated at the
// pixel in the camera pass), so half a texel per pixel keeps every blurred level at >= 2 pixels.
constexpr double kTexelsPerPixel = 0.5;               // matches MAX_TAPS = 31 in shaders/blur.frag
// The coarsest screen-space grid: 8 x 8 frame pixels a pixel.
constexpr uint32_t kMaxScreenScale = 8;
// The unblurred term (drawn at the pixel, each Gaussian through its own edge-resolved shadow,
// shaders/common.glsl narrow_visibility) takes the surface within its edge search's reach, 3 sigma
// of its widest Gaussian, for a plane bent by a curvature radius of at least
// kMinCurvatureRadiusMm (4 mm, the same constant in shaders/common.glsl), and the irradiance on it
// as smooth apart from shadow edges. So besides every Gaussian narrower than a texel (the chain
// cannot blur those) it takes those whose reach is within that radius, sigma < 4/3 mm, however
// fine the texel: at the pixel such a Gaussian costs an erf or two per light (its terminator ramp,
// shaders/common.glsl narrow_exitance), as a level it costs two passes over an atlas at full
// resolution (the lookup budget allows no coarser texel). Against brute at 640x360 (sss-bench,
// README "Error against run time (sss-bench)", stop 23): the default bust with skin1's sigma
// 1.03 mm at the pixel, 4.55 / 2.47 / 2.45 % RMS at 512^2 against 4.69 / 2.51 / 2.40 % blurred;
// with sigma 2.37 mm (reach 7.1 mm) at the pixel too, 5.76 / 4.15 / 2.80 % at 256^2 against
// 4.54 / 2.64 / 2.60 %: beyond the radius the planar, smooth model fails.
constexpr double kMinCurvatureRadiusMm = 4.0;
constexpr double kNarrowReachSigmas = 3.0;  // the edge search's reach R, in sigmas of its widest Gaussian
constexpr double kPixelTermReachSigmaMm = kMinCurvatureRadiusMm / kNarrowReachSigmas;  // 4/3 mm
// The pixel term resolves only shadow edges; it leaves the object's irradiance unblurred wherever
// something else varies it on its scale: a pre-scatter albedo texture or a normal map (sharp edges
// of the one, fine relief of the other: an albedo edge through a 1 mm Gaussian drawn at the pixel
// errs by its whole weight, 23 % of the plateau in EdgeResponseMatchesErfSumAlongU), or a spot
// light's cone. Only objects whose irradiance is smooth but for shadows get the reach beyond a texel.
// What, besides its lights, varies the object's irradiance ("" when nothing does).
std::string irradiance_variation(const Scene& scene, const Object& obj) {
    const Material& m = obj.material;
    if (m.albedo_texture && m.pre_scatter_mix > 0) return "a pre-scatter albedo texture";
    if (m.normal_texture) return "a normal map";
    for (const auto& l : scene.lights)
        if (l.type == LightType::Spot) return "a spot light's cone";
    return "";
}

std::string fmt(double v, int precision = 3) {
    std::ostringstream s;
    s.precision(precision);
    s << v;
    return s.str();
}

// The pixel term of an object planned at `texel_mm` (texture space's texel; screen space's cell):
// every Gaussian narrower than the texel, and, where only the lights vary the irradiance
// (`variation` empty, irradiance_variation), every one below kPixelTermReachSigmaMm. Sets
// op.pixel_term_sigma_mm, notes why a textured object keeps the texel rule, and returns how
// chain_level names the bound in `--explain` (`texel`: "a texel", "the cell: ...").
std::string plan_pixel_term(ObjectPlan& op, double texel_mm, const std::string& variation, const std::string& texel) {
    op.pixel_term_sigma_mm = variation.empty() ? std::max(texel_mm, kPixelTermReachSigmaMm) : texel_mm;
    if (!variation.empty() && texel_mm < kPixelTermReachSigmaMm)
        op.notes.push_back("pixel term: only the Gaussians narrower than a texel are drawn at the pixel, not all those below " +
                           fmt(kPixelTermReachSigmaMm) + " mm: " + variation +
                           " varies the irradiance on their scale, which the pixel term would leave unblurred");
    return op.pixel_term_sigma_mm > texel_mm ? "the pixel term's reach, 3 sigma within a 4 mm curvature radius; " + texel : texel;
}

// An atlas' size as --explain writes it: "512^2" when square, "512x256" otherwise.
std::string atlas_size_str(uint32_t width, uint32_t height) {
    return width == height ? std::to_string(width) + "^2" : std::to_string(width) + "x" + std::to_string(height);
}

std::string rgb_str(const sss::Rgb& c) { return "(" + fmt(c[0]) + ", " + fmt(c[1]) + ", " + fmt(c[2]) + ")"; }

// Declarations of the images passes use (ResourceDesc): an image, then one use of it. Formats by
// what the image holds: linear colour RGBA16F, the baked surface RGBA32F (positions and
// directions, to match the rasterised pass' 32-bit interpolants), depth D32F.
ResourceDesc image_of(std::string name, ImageFormat format, uint32_t width, uint32_t height, bool kept = false) {
    return {std::move(name), format, width, height, Access::Sampled, kept};
}
ResourceDesc color_image(std::string name, uint32_t width, uint32_t height, bool kept = false) {
    return image_of(std::move(name), ImageFormat::Rgba16f, width, height, kept);
}
ResourceDesc used_as(ResourceDesc r, Access access) {
    r.access = access;
    return r;
}
ResourceDesc sampled(const ResourceDesc& r) { return used_as(r, Access::Sampled); }
ResourceDesc color_target(const ResourceDesc& r) { return used_as(r, Access::ColorAttachment); }
ResourceDesc depth_target(const ResourceDesc& r) { return used_as(r, Access::DepthAttachment); }  // written, or read by the depth test
// Screen space's images on the grid of scale s (s x s frame pixels a pixel) of a width x height
// frame: any named one, and the depth/id image every pass on that grid reads. At s = 1 they are
// the camera pass' targets (kScreenIrradiance, kScreenExit, kScreenDepth).
ResourceDesc screen_grid_image(const std::string& name, uint32_t s, uint32_t width, uint32_t height,
                               ImageFormat format = ImageFormat::Rgba16f) {
    return image_of(screen_image_name(name, s), format, (width + s - 1) / s, (height + s - 1) / s);
}
ResourceDesc screen_depth_image(uint32_t s, uint32_t width, uint32_t height) {
    return screen_grid_image(kScreenDepth, s, width, height, ImageFormat::Rgba32f);
}
}  // namespace

// Screen radius in pixels of a world-space sphere seen by the camera.
double screen_radius_px(const Camera& cam, const RenderOptions& o, glm::vec3 center, float radius) {
    if (cam.orthographic) return radius / (0.5 * cam.ortho_height) * 0.5 * o.height;
    const double d = std::max(double(glm::length(center - cam.position)), 1.01 * radius);
    const double t = std::tan(0.5 * double(cam.fov_y_deg) * std::numbers::pi / 180.0);
    return radius / (std::sqrt(d * d - double(radius) * radius) * t) * 0.5 * o.height;
}

// A surface patch facing the camera at the bounding sphere's distance gets kTexelsPerPixel texels
// per pixel along each axis: N^2 = area_mm2 * (kTexelsPerPixel r_px / R_mm)^2 / uv_coverage.
double footprint_irradiance_texels(const ObjectStats& st, double r_px, double radius_mm) {
    return std::sqrt(st.surface_area_mm2 / std::max(st.uv_coverage, 1e-3)) * kTexelsPerPixel * r_px / radius_mm;
}
uint32_t footprint_irradiance_size(double texels) {
    return std::clamp(round_pow2(texels), kMinIrradianceSize, kMaxIrradianceSize);
}
double atlas_texel_mm(const ObjectStats& st, uint32_t width, uint32_t height) {
    return std::sqrt(st.mm_per_uv_u / width * st.mm_per_uv_v / height);
}
double atlas_texel_mm(const ObjectStats& st, uint32_t size) { return atlas_texel_mm(st, size, size); }

namespace {

// The share of a Gaussian in the channel where it weighs most, max_c w_c / W_c (W_c the profile's
// total reflectance): the scale of its level's lookup error in that channel's plateau.
double level_share(const sss::Rgb& weights, const sss::Rgb& total) {
    double share = 0;
    for (int c = 0; c < 3; ++c)
        if (total[c] > 0) share = std::max(share, weights[c] / total[c]);
    return std::max(share, 1e-12);
}

// Level resolution from an error budget. For a blurred sharp edge a bilinear lookup errs by at
// most e(h / sigma) = 0.242 h^2 / (8 sigma^2) of the level's weight (lookup_edge_error); keeping
// that below budget x (channel's total reflectance) gives h <= sigma sqrt(8 budget / (0.242 share)),
// and h stays within kMaxTexelPerSigma sigma whatever the budget. So a wide or light Gaussian runs
// at 1/2, 1/4, ... resolution, a heavy narrow one at full (texture space's levels, screen space's grids).
double level_texel_limit_mm(double sigma, double share, double budget) {
    return sigma * std::min(kMaxTexelPerSigma, std::sqrt(8.0 * budget / (0.242 * share)));
}

// The irradiance size a texture-space chain needs: its first level's. The irradiance texture feeds
// only the chain (the Gaussians narrower than pixel_term_sigma_mm are drawn at the pixel), and the
// first level of the narrowest blurred Gaussian runs at the size its bilinear lookup's error budget
// allows along each axis (level_texel_limit_mm); a finer irradiance would only be downsampled by
// the first blur pass. Each axis takes its own size (the default bust at 1280x720: 512 x 256,
// half the texels of a square 512^2), within kMinIrradianceSize..footprint_size; 0 when no
// Gaussian is blurred.
struct FirstLevelSize {
    uint32_t width = 0, height = 0;
    int gaussian = -1;
    double texel_limit_mm = 0;
};
FirstLevelSize first_level_size(const sss::DiffusionProfile& profile, const ObjectStats& st, double pixel_term_sigma_mm,
                                double budget, uint32_t footprint_size) {
    const sss::Rgb total = profile.weight_sum();
    for (int g = 0; g < int(profile.gaussians.size()); ++g) {
        const auto& term = profile.gaussians[g];
        const double sigma = std::sqrt(term.variance_mm2);
        if (sigma < pixel_term_sigma_mm || term.weights[0] + term.weights[1] + term.weights[2] <= 0) continue;
        const double h = level_texel_limit_mm(sigma, level_share(term.weights, total), budget);
        const uint32_t hi = std::max(footprint_size, kMinIrradianceSize);
        return {std::clamp(ceil_pow2(st.mm_per_uv_u / h), kMinIrradianceSize, hi),
                std::clamp(ceil_pow2(st.mm_per_uv_v / h), kMinIrradianceSize, hi), g, h};
    }
    return {};
}

}  // namespace

namespace {

// Screen-space diffusion of one object (issue 9): the Gaussian chain of texture space, run over the
// camera pass' diffuse irradiance in screen space (the sum-of-Gaussians screen-space method of
// Jimenez et al. 2009, "Screen-space perceptual rendering of human skin").
//   M(x) = w_0 E(x) + sum_k w_k (G(v_k) * E)(x),   level k = G(v_k - v_{k-1}) * level k-1
// Gaussians narrower than a pixel at the object's distance (sigma < pixel_mm) join the unblurred
// weight w_0, evaluated at the pixel as texture space does with those narrower than a texel.
// Why a chain and not Jimenez et al. 2015's single separable kernel: a sum of Gaussians is not
// separable; the best separable kernel (the product of the profile's 1-D marginal with itself)
// reproduces edges along x and y exactly but at 45 degrees it is
// sum_jk w_j w_k Phi(d / sqrt((v_j + v_k) / 2)) / W^2, which misses sum_k w_k Phi(d / sigma_k) / W
// by up to 3.0 / 2.8 / 3.1 % (the render tests' profile), 7.4 / 4.4 / 2.7 % (GPU Gems 3) and
// 5.9 / 6.4 / 6.4 % (skin1) of the plateau (tests/render/test_render_kernel.cpp,
// SeparableProductKernelMissesTheEdgeAt45Degrees); each Gaussian of the chain is separable, so the
// chain is exact at every angle. Taps: the texture-space kernels (make_blur_taps: sampled
// Gaussian, discrete variance = the increment exactly) at one pixel's spacing at the object's
// distance, wider where 3 sigma needs more than 2 kMaxHalfTaps taps a side; the shader turns mm
// into pixels with each pixel's own surface mm per pixel (|dP/dx|, |dP/dy|: perspective and
// orthographic alike, and foreshortening, so the blur follows the surface) and rejects taps of
// another object or whose depth differs from the centre's by more than the level's reach
// (3 sigma_k, beyond which its kernel carries 0.3 % of its light), renormalising by the
// weights kept (the images carry (E a, a), a the coverage, as the texture-space atlas does).
std::string gaussian_name(const sss::DiffusionProfile& profile, int g) {
    return "gaussian " + std::to_string(g) + " (v = " + fmt(profile.gaussians[g].variance_mm2) + " mm^2)";
}

// Gaussian g of a profile as a level of the chain (texture or screen space), or nothing: a
// Gaussian narrower than the chain's cell (`cell`, a texel or a pixel, `cell_mm` wide) joins the
// unblurred term, one of zero weight is dropped; either is listed as left out (`pass` + tag).
std::optional<PlannedLevel> chain_level(FramePlan& plan, ObjectPlan& op, const sss::DiffusionProfile& profile, int g,
                                        double prev_var, double cell_mm, const std::string& cell, const std::string& pass) {
    const auto& term = profile.gaussians[g];
    const double sigma = std::sqrt(term.variance_mm2);
    const std::string name = pass + "[g" + std::to_string(g) + "]";
    const std::string gname = gaussian_name(profile, g);
    if (sigma < cell_mm) {
        for (int c = 0; c < 3; ++c) op.unblurred_weight[c] += term.weights[c];
        plan.left_out.push_back({name, gname + ": sigma " + fmt(sigma) + " mm is below " + fmt(cell_mm) + " mm (" + cell +
                                           "); its weight joins the unblurred term"});
        return std::nullopt;
    }
    if (term.weights[0] + term.weights[1] + term.weights[2] <= 0) {
        plan.left_out.push_back({name, gname + ": zero weight"});
        return std::nullopt;
    }
    PlannedLevel lv;
    lv.gaussian = g;
    lv.variance_mm2 = term.variance_mm2;
    lv.increment_mm2 = term.variance_mm2 - prev_var;
    lv.weight = term.weights;
    return lv;
}

// Sigma (mm) of the narrowest Gaussian marked in `unblurred`; 0 when none is.
double narrowest_unblurred_sigma_mm(const sss::DiffusionProfile& profile, const std::vector<bool>& unblurred) {
    double sigma = 0;
    for (size_t k = 0; k < profile.gaussians.size(); ++k)
        if (unblurred[k]) {
            const double s = std::sqrt(profile.gaussians[k].variance_mm2);
            sigma = sigma > 0 ? std::min(sigma, s) : s;
        }
    return sigma;
}

// The unblurred Gaussians (`unblurred`: narrower than a texel, or than a pixel in screen space) as
// the camera pass draws them, and what they cost at a hard shadow edge (--explain).
void plan_narrow_terms(const sss::DiffusionProfile& profile, const std::vector<bool>& unblurred, double map_texel_mm,
                       const RenderOptions& options, ObjectPlan& op) {
    // The unblurred Gaussians are drawn in the camera pass, each through its own edge-resolved
    // shadow (shaders/common.glsl narrow_visibility): at a hard shadow edge their sum follows
    // sum_k w_k Phi(d / sigma_k) but for the edge's placement in the shadow map (half a map texel).
    for (int g = 0; g < int(profile.gaussians.size()); ++g)
        if (unblurred[g] && profile.gaussians[g].weights != sss::Rgb{0, 0, 0})
            op.narrow.push_back({std::sqrt(profile.gaussians[g].variance_mm2), profile.gaussians[g].weights});
    // More than the shader holds: the narrowest two are merged (weights added, variance
    // weight-averaged) until they fit; both are far below a texel.
    while (op.narrow.size() > size_t(kMaxNarrow)) {
        auto& a = op.narrow[0];
        const auto& b = op.narrow[1];
        const double wa = a.weight[0] + a.weight[1] + a.weight[2], wb = b.weight[0] + b.weight[1] + b.weight[2];
        a.sigma_mm = std::sqrt((wa * a.sigma_mm * a.sigma_mm + wb * b.sigma_mm * b.sigma_mm) / std::max(wa + wb, 1e-30));
        for (int c = 0; c < 3; ++c) a.weight[c] += b.weight[c];
        op.narrow.erase(op.narrow.begin() + 1);
    }
    for (auto& t : op.narrow) t.drawn_sigma_mm = drawn_narrow_sigma_mm(t.sigma_mm, map_texel_mm);
    if (!op.narrow.empty() && map_texel_mm > 0)
        op.narrow_steps = std::clamp(int(std::ceil(std::log2(3.0 * op.narrow.back().drawn_sigma_mm / map_texel_mm))), 1, 8);
    // Each one's terminator ramp (shaders/common.glsl narrow_exitance) spans about 3 sigma either
    // side of the light's terminator: the narrower ones, whose span is below a pixel, are drawn
    // with the clamped cosine itself (the ramp costs an erf per light and Gaussian).
    op.narrow_ramp_from = 0;
    while (op.narrow_ramp_from < int(op.narrow.size()) &&
           kNarrowReachSigmas * op.narrow[op.narrow_ramp_from].drawn_sigma_mm < op.pixel_mm)
        ++op.narrow_ramp_from;
    op.edge_error = expected_edge_error(profile, unblurred, map_texel_mm);
    if (!op.narrow.empty())
        op.notes.push_back("unblurred Gaussians (sigma " + fmt(op.narrow.front().sigma_mm) + " to " +
                           fmt(op.narrow.back().sigma_mm) + " mm, weight " + rgb_str(op.unblurred_weight) +
                           "): drawn at the pixel, each with its own edge-resolved shadow (edge placed within half a "
                           "map texel, " + fmt(0.5 * map_texel_mm) + " mm; drawn widths " + fmt(op.narrow.front().drawn_sigma_mm) +
                           " to " + fmt(op.narrow.back().drawn_sigma_mm) + " mm)");
    const double worst_edge = std::max({op.edge_error[0], op.edge_error[1], op.edge_error[2]});
    if (worst_edge > options.edge_error_budget) {
        const double sigma_min = narrowest_unblurred_sigma_mm(profile, unblurred);
        // Error ~ delta sum_k w_k phi(0) / sigma_k: the map texel that meets the budget.
        const double scale = options.edge_error_budget / worst_edge;
        op.notes.push_back("expected error at a hard shadow edge " + rgb_str(op.edge_error) + " of the plateau exceeds the " +
                           fmt(100 * options.edge_error_budget) + " % budget: the shadow map places the edge within " +
                           fmt(0.5 * map_texel_mm) + " mm, against Gaussians down to sigma " + fmt(sigma_min) +
                           " mm; a map texel of about " + fmt(map_texel_mm * scale) + " mm would meet it");
    }
}

void plan_screen_object(const Scene& scene, const ObjectStats& st, const SceneBounds& bounds, const RenderOptions& options,
                        int oi, double map_texel_mm, ObjectPlan& op, FramePlan& plan, std::vector<PlannedPass>& passes) {
    const Object& obj = scene.objects[oi];
    const auto& profile = *obj.material.profile;
    const std::string tag = "[" + obj.name + "]";
    const double r_px = screen_radius_px(scene.camera, options, st.center, st.radius);
    const double radius_mm = st.radius / obj.world_units_per_mm;
    op.pixel_mm = r_px > 0 ? radius_mm / r_px : 0.0;
    op.screen_rect = object_screen_rect(scene, bounds, obj, st, options);
    const auto& rect = op.screen_rect;
    for (const char* k : {"stretch", "irradiance", "blur"})
        plan.left_out.push_back({k + tag, "screen-space diffusion: no texture atlas"});
    if (obj.material.profile->transmittance)
        plan.left_out.push_back({"transmission" + tag, "screen-space diffusion carries no light through thin parts "
                                                       "(texture space only)"});
    if (rect[2] == 0 || rect[3] == 0) {
        op.notes.push_back("screen space: the object covers no pixel");
        return;
    }
    double prev_var = 0;
    uint32_t prev_scale = 1;  // the previous level's grid (frame pixels per pixel)
    const uint32_t W = options.width, H = options.height;
    const sss::Rgb total = profile.weight_sum();
    // The images of the grid of scale s: any named one, the depth/id image and the mask of the
    // object's pixels every pass on that grid uses, and a level's.
    auto grid_image = [&](const std::string& name, uint32_t s, ImageFormat format = ImageFormat::Rgba16f) {
        return screen_grid_image(name, s, W, H, format);
    };
    auto grid_depth = [&](uint32_t s) { return screen_depth_image(s, W, H); };
    auto grid_mask = [&](uint32_t s) { return grid_image(kScreenMask, s, ImageFormat::Depth32f); };
    auto screen_level = [&](int level, uint32_t s) { return grid_image(screen_level_name(level), s); };
    // A level's reach, the depth difference beyond which a pixel shows another surface: 3 sigma.
    auto reach_mm = [](double variance_mm2) { return kScreenKernelHalfWidthSigmas * std::sqrt(variance_mm2); };
    // The chain's cell: the texel texture space would have at its plan size for this footprint
    // (footprint_irradiance_size; about 1 / kTexelsPerPixel pixels, within the power of two's
    // rounding), and at least a pixel. A Gaussian narrower than the cell, or within the pixel
    // term's reach (pixel_term_sigma_mm), joins the unblurred term, drawn at the pixel with its
    // edge-resolved shadow, as texture space does with those narrower than its texel or within that
    // reach. So both methods blur the same Gaussians, and a switch between them changes how those
    // are blurred, not which. The grids start at the largest power of two of pixels within the cell.
    const double cell_mm = std::max(op.pixel_mm, atlas_texel_mm(st, footprint_irradiance_size(footprint_irradiance_texels(st, r_px, radius_mm))));
    const std::string cell = plan_pixel_term(op, cell_mm, irradiance_variation(scene, obj),
                                             "the cell: " + fmt(cell_mm / op.pixel_mm) + " pixels, texture space's texel at its plan size");
    uint32_t min_scale = 1;
    while (2.0 * min_scale * op.pixel_mm <= cell_mm * (1 + 1e-9)) min_scale *= 2;
    std::vector<bool> unblurred(profile.gaussians.size(), false);
    for (int g = 0; g < int(profile.gaussians.size()); ++g) {
        unblurred[g] = std::sqrt(profile.gaussians[g].variance_mm2) < op.pixel_term_sigma_mm;
        std::optional<PlannedLevel> next =
            chain_level(plan, op, profile, g, prev_var, op.pixel_term_sigma_mm, cell, "screen-blur" + tag);
        if (!next) continue;
        PlannedLevel& lv = *next;
        const auto& term = profile.gaussians[g];
        const double sigma = std::sqrt(term.variance_mm2);
        const std::string gname = gaussian_name(profile, g);
        const int level = int(op.levels.size());
        // The level's grid: scale s (a power of two, s x s frame pixels a pixel), at least the
        // chain's cell's (min_scale: every blurred Gaussian is at least a grid pixel wide, and both
        // methods look their levels up from grids about that fine), coarser while its pixel, s pixel_mm, keeps the composite's bilinear
        // lookup within the level-error budget (level_texel_limit_mm, as texture space's level
        // sizes), never finer than the previous level's, at most kMaxScreenScale.
        // Variance the grid adds, along each axis in frame pixels^2 (grid_px2): a downsample
        // averages s x s frame pixels (point samples one pixel apart: (s^2 - 1) / 12), and the
        // composite's bilinear lookup adds t (1 - t) s^2 at phase t, s^2 / 6 on average over the
        // pixels (none at s = 1: the lookup is the pixel itself). The level's images hold its
        // variance less the lookup's mean, so the next level adds it back: going from scale s' to s
        // the blur leaves out grid_px2(s) - grid_px2(s') pixel^2 (0.6 of the frame pixel's mm^2 at the
        // bust's 45 degree edge would otherwise widen the edge by 7.5 %), taken only where that is at
        // most half the level's increment; screen_blur.frag rescales it by each pixel's own mm per
        // pixel (foreshortening).
        const double h_max = level_texel_limit_mm(sigma, level_share(term.weights, total), options.level_error_budget);
        auto grid_px2 = [](uint32_t scale) {
            const double s2 = double(scale) * scale;
            return (s2 - 1.0) / 12.0 + (scale > 1 ? s2 / 6.0 : 0.0);
        };
        const double px2 = op.pixel_mm * op.pixel_mm;
        uint32_t scale = std::max(prev_scale, min_scale);
        while (2 * scale <= kMaxScreenScale && 2.0 * scale * op.pixel_mm <= h_max &&
               (grid_px2(2 * scale) - grid_px2(prev_scale)) * px2 <= 0.5 * lv.increment_mm2)
            scale *= 2;
        const double left_out_px2 = grid_px2(scale) - grid_px2(prev_scale);
        const double kernel_mm2 = lv.increment_mm2 - left_out_px2 * px2;
        const double grid_mm = scale * op.pixel_mm;
        const auto rect_s = screen_rect_at(rect, scale, W, H);
        const double reach = reach_mm(term.variance_mm2);
        const ResourceDesc depth = grid_depth(scale);
        const uint32_t Ws = depth.width, Hs = depth.height;
        // The grid's mask (depth 0 where the object is, 1 elsewhere; written by the downsample):
        // the blur passes' depth test keeps them to the object's own pixels of the grid.
        const ResourceDesc mask = grid_mask(scale);
        ResourceDesc source = level == 0 ? grid_image(kScreenIrradiance, 1) : screen_level(level - 1, prev_scale);
        // Downsamples to the level's grid, one halving a pass (shaders/screen_downsample.frag).
        for (uint32_t from = prev_scale; from < scale; from *= 2) {
            const uint32_t to = 2 * from;
            PlannedPass d{PassKind::ScreenDownsample,
                          "screen-downsample" + tag + "[" + std::to_string(level) + "]" + (to < scale ? "/" + std::to_string(to) : "")};
            d.object = oi;
            d.level = level;
            d.rect = screen_rect_at(rect, to, W, H);
            d.read_scale = from;
            d.depth_tolerance_mm = reach;
            d.reads = {sampled(source), sampled(grid_depth(from))};
            source = grid_image(kScreenSource, to);
            d.writes = {color_target(source), color_target(grid_depth(to)), depth_target(grid_mask(to))};
            d.width = source.width;
            d.height = source.height;
            const std::string budget = fmt(h_max) + " mm for a " + fmt(100 * options.level_error_budget) + " % lookup-error budget";
            d.why = to < scale ? gname + ": halves the grid to " + std::to_string(to) + "x" + std::to_string(to) + " frame pixels, on the way to " +
                                     std::to_string(scale) + "x" + std::to_string(scale)
                               : gname + ": its grid is " + std::to_string(scale) + "x" + std::to_string(scale) + " frame pixels (" + fmt(grid_mm) +
                                     (grid_mm <= h_max ? " mm <= " + budget : " mm: the chain's finest grid, its cell; the budget asks " + budget) +
                                     "): averages the object's nearest surface under each pixel (the grid adds " +
                                     fmt(left_out_px2 * px2) + " mm^2 with its lookup, left out of the blur)";
            passes.push_back(d);
        }
        // Taps: level 0 blurs the raw irradiance, or its box average on a coarser grid: taps one
        // pixel of the grid apart, paired into bilinear fetches (the shader interpolates linearly
        // between the two pixels either side of a tap, so a pair is exact there, Rakos 2010). Sparser
        // taps would alias its sharp steps: each pixel would see its own sub-grid of an edge (a +-1 %
        // ripple of period 2 px, measured with 2-pixel taps). Level k > 0 blurs an image already
        // blurred by sigma_{k-1}, so taps m whole pixels apart, m h <= sigma_{k-1}, alias it by at
        // most exp(-2 pi^2 sigma^2 / (m h)^2) < 3e-9; they are not paired (pairs m pixels apart
        // would not be exact). Either way at most 2 kMaxHalfTaps taps a side (31 fetches).
        const double reach_px = kScreenKernelHalfWidthSigmas * std::sqrt(kernel_mm2) / grid_mm;
        const double m_smooth = std::floor(std::sqrt(prev_var) / grid_mm + 1e-9);
        const bool paired = m_smooth < 2;
        const double m = paired ? std::max(1.0, std::ceil(reach_px / (2 * kMaxHalfTaps) - 1e-9))
                                : std::max(m_smooth, std::ceil(reach_px / kMaxHalfTaps - 1e-9));
        const double spacing = grid_mm * m;
        if (level == 0 && m > 1)
            op.notes.push_back(gname + ": taps " + fmt(m) + " pixels apart (the kernel is " + fmt(2 * reach_px) +
                               " pixels wide): the unblurred irradiance is sampled sparsely and may alias");
        const auto texel_taps =
            make_blur_taps(kernel_mm2, spacing, paired ? 2 * kMaxHalfTaps : kMaxHalfTaps, kScreenKernelHalfWidthSigmas);
        const auto taps = paired ? pair_for_bilinear(texel_taps) : texel_taps;
        for (PassKind kind : {PassKind::ScreenBlurX, PassKind::ScreenBlurY}) {
            const bool x = kind == PassKind::ScreenBlurX;
            PlannedPass b{kind, std::string(pass_kind_name(kind)) + tag + "[" + std::to_string(level) + "]"};
            b.object = oi;
            b.level = level;
            b.width = Ws;
            b.height = Hs;
            b.rect = rect_s;
            b.read_scale = scale;
            b.depth_tolerance_mm = reach;
            // At a pixel of surface mm per frame pixel p the kernel's variance becomes
            // dv - left_out_px2 p^2 = kernel_mm2 (lookup_scale - p^2 lookup_compensation).
            b.lookup_scale = lv.increment_mm2 / kernel_mm2;
            b.lookup_compensation = left_out_px2 / kernel_mm2;
            const ResourceDesc temp = grid_image(kScreenTemp, scale);
            b.reads = {sampled(x ? source : temp), sampled(depth)};
            if (scale > 1) b.reads.push_back(depth_target(mask));
            b.writes = {color_target(x ? temp : screen_level(level, scale))};
            b.taps = taps;
            b.why = gname + ": adds " + fmt(kernel_mm2) + " mm^2, " + std::to_string(texel_taps.size()) + " taps " +
                    fmt(spacing) + " mm apart" + (paired ? " in " + std::to_string(taps.size()) + " bilinear fetches" : std::string()) +
                    ", over the object's " + std::to_string(rect_s[2]) + "x" + std::to_string(rect_s[3]) + " pixels" +
                    (scale > 1 ? " of the " + std::to_string(scale) + "x" + std::to_string(scale) + " grid" : std::string()) +
                    "; taps deeper or shallower than " + fmt(reach) + " mm (3 sigma) from the centre or of another object are left out";
            lv.taps += int(taps.size());
            passes.push_back(b);
        }
        lv.screen_scale = scale;
        lv.width = Ws;
        lv.height = Hs;
        op.levels.push_back(lv);
        prev_var = term.variance_mm2;
        prev_scale = scale;
    }
    // The sub-pixel Gaussians as in texture space: drawn by the camera pass, each through its own
    // edge-resolved shadow, into the object's HDR pixels (the composite adds only the levels).
    plan_narrow_terms(profile, unblurred, map_texel_mm, options, op);
    // The levels as the composite looks them up: each on its own grid, or, with two or more, their
    // weighted sum made on the finest grid by an accumulate pass (there a grid pixel, 1/4 or less
    // of a frame pixel, pays for the coarser levels' lookups once), so the composite looks up one
    // image per frame pixel (the 5 % bust: composite 4.3 -> 3.3 ms, accumulate 0.9 ms).
    // Reads: the levels, then their grids' depth/id images, as the lookups list them.
    std::vector<ScreenLookup> level_lookups;
    auto level_reads = [&](PlannedPass& p) {
        for (int l = 0; l < int(op.levels.size()); ++l) p.reads.push_back(sampled(screen_level(l, op.levels[l].screen_scale)));
        for (const auto& lv : op.levels) p.reads.push_back(sampled(grid_depth(lv.screen_scale)));
    };
    for (const auto& lv : op.levels) level_lookups.push_back({lv.screen_scale, lv.weight, lv.weight, reach_mm(lv.variance_mm2)});
    PlannedPass c{PassKind::ScreenComposite, "screen-composite" + tag};
    c.reads = {sampled(grid_image(kScreenIrradiance, 1)), sampled(grid_image(kScreenExit, 1)), sampled(grid_depth(1))};
    if (op.levels.size() >= 2) {
        const PlannedLevel& finest = op.levels[0];
        const uint32_t s0 = finest.screen_scale;
        PlannedPass a{PassKind::ScreenAccumulate, "screen-accumulate" + tag};
        a.object = oi;
        a.width = finest.width;
        a.height = finest.height;
        a.rect = screen_rect_at(rect, s0, W, H);
        a.read_scale = s0;
        a.reads = {sampled(grid_depth(s0))};
        level_reads(a);
        if (s0 > 1) a.reads.push_back(depth_target(grid_mask(s0)));
        a.lookups = level_lookups;
        const ResourceDesc sum = grid_image(kScreenLevelSum, s0);
        a.writes = {color_target(sum)};
        a.why = "sums the " + std::to_string(op.levels.size()) + " levels, each times its weight, on the finest grid (" +
                std::to_string(s0) + "x" + std::to_string(s0) + " frame pixels), so the composite looks up one image";
        passes.push_back(a);
        c.reads.push_back(sampled(sum));
        c.reads.push_back(a.reads[0]);
        sss::Rgb weights{0, 0, 0};
        for (const auto& lv : op.levels)
            for (int ch = 0; ch < 3; ++ch) weights[ch] += lv.weight[ch];
        c.lookups = {{s0, {1, 1, 1}, weights, reach_mm(finest.variance_mm2)}};
    } else {
        level_reads(c);
        c.lookups = level_lookups;
    }
    c.object = oi;
    c.width = options.width;
    c.height = options.height;
    c.rect = rect;
    // The camera's depth for the depth test that keeps the composite to covered pixels.
    c.reads.push_back(depth_target(image_of(camera_depth_name(), ImageFormat::Depth32f, W, H)));
    c.writes = {color_target(color_image(hdr_name(), W, H))};  // loaded: the composite adds to it
    c.why = "adds the diffuse radiance of the " + std::to_string(op.levels.size()) +
            " blurred levels times the exit factor to the object's pixels" +
            (op.narrow.empty() ? " (and of the unblurred term, weight " + rgb_str(op.unblurred_weight) + ")"
                               : " (the camera pass drew the unblurred term, weight " + rgb_str(op.unblurred_weight) + ")") +
            "; a level's grid is looked up bilinearly from its pixels of the same surface (same object, depth within the "
            "level's reach): nothing crosses a silhouette";
    passes.push_back(c);
    op.notes.push_back("screen space: pixel " + fmt(op.pixel_mm) + " mm, " + std::to_string(op.levels.size()) +
                       " blurred levels over " + std::to_string(rect[2]) + "x" + std::to_string(rect[3]) +
                       " pixels at (" + std::to_string(rect[0]) + ", " + std::to_string(rect[1]) + ")");
}

}  // namespace

double drawn_narrow_sigma_mm(double sigma_mm, double map_texel_mm) {
    return std::sqrt(sigma_mm * sigma_mm + map_texel_mm * map_texel_mm / 12.0);
}

sss::Rgb expected_edge_error(const sss::DiffusionProfile& profile, const std::vector<bool>& unblurred,
                             double map_texel_mm) {
    sss::Rgb e{0, 0, 0};
    const sss::Rgb total = profile.weight_sum();
    const double delta = 0.5 * map_texel_mm;  // the edge's worst placement error
    if (delta <= 0) return e;
    const double sigma_min = narrowest_unblurred_sigma_mm(profile, unblurred);
    if (sigma_min <= 0) return e;
    // The difference is largest within a few of the narrowest widths of the edge: scan d finely
    // there (the plan runs every frame: 1001 points, each truth term shared by both placements).
    constexpr int kSteps = 1000;
    const double reach = 2 * delta + 6 * drawn_narrow_sigma_mm(sigma_min, map_texel_mm);
    for (int i = 0; i <= kSteps; ++i) {
        const double d = reach * (2.0 * i / kSteps - 1.0);
        sss::Rgb diff_minus{0, 0, 0}, diff_plus{0, 0, 0};
        for (size_t k = 0; k < profile.gaussians.size(); ++k) {
            if (!unblurred[k]) continue;
            const double v = profile.gaussians[k].variance_mm2;
            const double s = std::numbers::sqrt2 * drawn_narrow_sigma_mm(std::sqrt(v), map_texel_mm);
            const double truth = 0.5 * std::erfc(-d / std::sqrt(2.0 * v));
            const double minus = 0.5 * std::erfc(-(d - delta) / s) - truth, plus = 0.5 * std::erfc(-(d + delta) / s) - truth;
            for (int c = 0; c < 3; ++c) {
                diff_minus[c] += profile.gaussians[k].weights[c] * minus;
                diff_plus[c] += profile.gaussians[k].weights[c] * plus;
            }
        }
        for (int c = 0; c < 3; ++c)
            if (total[c] > 0) e[c] = std::max({e[c], std::abs(diff_minus[c]) / total[c], std::abs(diff_plus[c]) / total[c]});
    }
    return e;
}

namespace {

// Cubic B-spline weight at t texels from a sample (support |t| < 2).
double cubic_bspline(double t) {
    t = std::abs(t);
    if (t < 1) return (4 - 6 * t * t + 3 * t * t * t) / 6;
    if (t < 2) return (2 - t) * (2 - t) * (2 - t) / 6;
    return 0;
}

// The scan behind lookup_edge_error for the B-spline: sigma = 1, samples at (i + phase) r of the
// edge blurred by s^2 = 1 - r^2/3, reconstructed at x in [-4, 4] (step 0.05) and compared with Phi(x).
double bspline_edge_scan(double r) {
    const double s2 = 1 - r * r / 3;
    if (!(s2 > 0)) return std::numeric_limits<double>::quiet_NaN();
    const double s = std::sqrt(2 * s2);
    double worst = 0;
    for (int p = 0; p < 16; ++p) {
        const double phase = p / 16.0;
        for (int j = -80; j <= 80; ++j) {
            const double x = 0.05 * j;
            const int i0 = int(std::floor(x / r - phase));
            double value = 0;
            for (int i = i0 - 1; i <= i0 + 2; ++i) {
                const double xi = (i + phase) * r;
                value += cubic_bspline((x - xi) / r) * 0.5 * std::erfc(-xi / s);
            }
            worst = std::max(worst, std::abs(value - 0.5 * std::erfc(-x / std::numbers::sqrt2)));
        }
    }
    return worst;
}

}  // namespace

double lookup_edge_error(double texel_per_sigma, bool bspline) {
    const double r = texel_per_sigma;
    if (!bspline) return 0.242 * r * r / 8;
    // The plan asks every frame: a table over r in [0, 1.72] (step 0.02, made once, kept monotone),
    // interpolated linearly.
    constexpr int kEntries = 87;
    constexpr double kStep = 0.02;
    static const std::array<double, kEntries> table = [] {
        std::array<double, kEntries> t{};
        for (int i = 1; i < kEntries; ++i) t[i] = std::max(t[i - 1], bspline_edge_scan(i * kStep));
        return t;
    }();
    if (!(r >= 0)) return std::numeric_limits<double>::quiet_NaN();
    if (r >= std::sqrt(3.0)) return std::numeric_limits<double>::quiet_NaN();
    const double x = r / kStep;
    const int i = int(x);
    if (i >= kEntries - 1) return bspline_edge_scan(r);
    return table[i] + (x - i) * (table[i + 1] - table[i]);
}

// The exponent is clamped to [0, 31] before the shift, so no finite or infinite input (a scale of
// 1e38, a field of view of 1e-30) shifts by a negative amount or by 32 or more bits; NaN gives 1.
uint32_t round_pow2(double x) {
    if (!(x > 1.0)) return 1;  // also NaN
    const double e = std::round(std::log2(x));
    return e >= 31.0 ? uint32_t(1) << 31 : uint32_t(1) << int(e);
}
uint32_t ceil_pow2(double x) {
    if (!(x > 1.0)) return 1;
    const double e = std::ceil(std::log2(x) - 1e-9);
    return e >= 31.0 ? uint32_t(1) << 31 : uint32_t(1) << int(std::max(e, 0.0));
}

const char* image_format_name(ImageFormat format) {
    switch (format) {
        case ImageFormat::Rgba16f: return "rgba16f";
        case ImageFormat::Rgba32f: return "rgba32f";
        case ImageFormat::Rgba8: return "rgba8";
        case ImageFormat::Depth32f: return "d32f";
    }
    return "?";
}

const char* access_name(Access access) {
    switch (access) {
        case Access::Sampled: return "sampled";
        case Access::ColorAttachment: return "color-attachment";
        case Access::DepthAttachment: return "depth-attachment";
        case Access::Storage: return "storage";
        case Access::Transfer: return "transfer";
    }
    return "?";
}

const ResourceDesc* PlannedPass::find_read(const std::string& resource) const {
    for (const auto& r : reads)
        if (r.name == resource) return &r;
    return nullptr;
}


std::string hdr_name() { return "hdr"; }
std::string ldr_name() { return "ldr"; }
std::string camera_depth_name() { return "depth"; }
std::string shadow_map_name(int slot) { return "shadow-map[" + std::to_string(slot) + "]"; }
std::string stretch_name(const Object& o) { return "stretch[" + o.name + "]"; }
std::string irradiance_name(const Object& o) { return "irradiance[" + o.name + "]"; }
std::string level_name(const Object& o, int level) { return "level[" + o.name + "][" + std::to_string(level) + "]"; }
std::string blur_temp_name(const Object& o, int level) { return "blur-temp[" + o.name + "][" + std::to_string(level) + "]"; }
std::string exitance_name(const Object& o) { return "exitance[" + o.name + "]"; }
std::string transmitted_name(const Object& o) { return "transmitted[" + o.name + "]"; }
std::string screen_image_name(const std::string& name, uint32_t scale) {
    return scale > 1 ? name + "/" + std::to_string(scale) : name;
}
std::string screen_level_name(int level) { return "screen-level[" + std::to_string(level) + "]"; }

const char* method_name(Method m) {
    switch (m) {
        case Method::TextureSpace: return "texture";
        case Method::Off: return "off";
        case Method::Screen: return "screen";
        case Method::Auto: return "auto";
    }
    return "?";
}
std::optional<Method> parse_method(const std::string& name) {
    for (Method m : {Method::TextureSpace, Method::Off, Method::Screen, Method::Auto})
        if (name == method_name(m)) return m;
    return std::nullopt;
}
const char* object_method_name(ObjectMethod m) {
    switch (m) {
        case ObjectMethod::Local: return "local diffuse";
        case ObjectMethod::TextureSpace: return "texture-space";
        case ObjectMethod::ScreenSpace: return "screen-space";
    }
    return "?";
}

std::array<uint32_t, 4> screen_rect(const Camera& cam, const SceneBounds& bounds, const glm::mat4& model, glm::vec3 lo,
                                    glm::vec3 hi, uint32_t width, uint32_t height) {
    const glm::mat4 vp = camera_view_proj(cam, bounds, width, height) * model;
    double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
    for (int i = 0; i < 8; ++i) {
        const glm::vec3 corner(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
        const glm::vec4 c = vp * glm::vec4(corner, 1.0f);
        if (!(c.w > 1e-6f * std::abs(c.x) + 1e-30f) && !cam.orthographic) return {0, 0, width, height};
        const double x = (c.x / c.w * 0.5 + 0.5) * width, y = (c.y / c.w * 0.5 + 0.5) * height;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    // Whole pixels whose centres may lie inside, one more each side (rasterisation rounding).
    const auto clampi = [](double v, uint32_t hi) { return uint32_t(std::clamp(v, 0.0, double(hi))); };
    const uint32_t ax = clampi(std::floor(x0) - 1, width), bx = clampi(std::ceil(x1) + 1, width);
    const uint32_t ay = clampi(std::floor(y0) - 1, height), by = clampi(std::ceil(y1) + 1, height);
    return {ax, ay, bx - ax, by - ay};
}

std::array<uint32_t, 4> screen_rect_at(const std::array<uint32_t, 4>& rect, uint32_t scale, uint32_t width, uint32_t height) {
    const uint32_t x0 = rect[0] / scale, y0 = rect[1] / scale;
    const uint32_t x1 = std::min((rect[0] + rect[2] + scale - 1) / scale, (width + scale - 1) / scale);
    const uint32_t y1 = std::min((rect[1] + rect[3] + scale - 1) / scale, (height + scale - 1) / scale);
    return {x0, y0, x1 > x0 ? x1 - x0 : 0, y1 > y0 ? y1 - y0 : 0};
}

std::array<uint32_t, 4> object_screen_rect(const Scene& scene, const SceneBounds& bounds, const Object& obj,
                                           const ObjectStats& st, const RenderOptions& options) {
    if (obj.mesh.vertices.empty()) return {0, 0, 0, 0};
    return screen_rect(scene.camera, bounds, obj.model, st.object_lo, st.object_hi, options.width, options.height);
}

namespace {
// Level k of an object's Gaussian chain, size^2 (PlannedLevel::size).
ResourceDesc level_image(const Object& o, int level, uint32_t width, uint32_t height) {
    return color_image(level_name(o, level), width, height);
}
}  // namespace

ThinPartsLit thin_parts_lit(const Scene& scene, const ObjectStats& st, int oi, int li) {
    ThinPartsLit lit;
    const Object& obj = scene.objects[oi];
    const auto& profile = obj.material.profile;
    if (!profile || !profile->transmittance || !st.thickness.caster) return lit;
    const sss::TransmittanceTable& table = *profile->transmittance;
    const double reach = table.reach_mm();
    const sss::Rgb R = profile->weight_sum();
    const Light& light = scene.lights[li];
    const Camera& cam = scene.camera;
    const double eps = 1e-4 * std::max(double(st.radius), 1e-6), none = std::numeric_limits<double>::infinity();
    sss::Rgb transmitted{0, 0, 0}, reflected{0, 0, 0};
    for (const ThicknessSample& v : st.thickness.samples) {
        const glm::dvec3 P(v.position), N(v.normal);
        const glm::dvec3 V = cam.orthographic ? glm::normalize(glm::dvec3(cam.position - cam.target))
                                              : glm::normalize(glm::dvec3(cam.position) - P);
        if (glm::dot(N, V) <= 0) continue;
        const bool directional = light.type == LightType::Directional;
        const glm::dvec3 L = directional ? -glm::normalize(glm::dvec3(light.direction)) : glm::normalize(glm::dvec3(light.position) - P);
        const double cos_b = -glm::dot(N, L);
        for (int c = 0; c < 3; ++c) reflected[c] += v.area_mm2 * R[c];
        if (!(cos_b > 0) || !(v.thickness_mm < reach)) continue;
        sss::Rgb through{0, 0, 0};
        bool above_cutoff = false;
        for (int c = 0; c < 3; ++c) {
            through[c] = cos_b * table.evaluate(c, v.thickness_mm);
            above_cutoff = above_cutoff || through[c] >= table.cutoff * R[c];
        }
        const double eye = cam.orthographic ? none : glm::length(glm::dvec3(cam.position) - P);
        if (st.thickness.caster->hit(P, V, eps, eye) < none) continue;  // the camera does not see it
        const glm::dvec3 Q = P - N * (double(v.thickness_mm) * obj.world_units_per_mm);  // entry point
        const double to_light = directional ? none : glm::length(glm::dvec3(light.position) - Q);
        if (st.thickness.caster->hit(Q, L, eps, to_light) < none) continue;  // the light does not reach it
        if (above_cutoff) lit.area_mm2 += v.area_mm2;
        for (int c = 0; c < 3; ++c) transmitted[c] += v.area_mm2 * through[c];
    }
    for (int c = 0; c < 3; ++c) lit.share[c] = reflected[c] > 0 ? transmitted[c] / reflected[c] : 0.0;
    return lit;
}

namespace {
// thin_parts_lit, kept in `memo` (when given) while the camera and the light stay where they were.
ThinPartsLit thin_parts_lit_kept(const Scene& scene, const ObjectStats& st, int oi, int li, ThinPartsMemo* memo) {
    if (!memo) return thin_parts_lit(scene, st, oi, li);
    const Camera& c = scene.camera;
    const Light& l = scene.lights[li];
    const std::vector<double> key{c.position.x,  c.position.y,  c.position.z,  c.target.x,    c.target.y,    c.target.z,
                                  double(c.orthographic),       double(int(l.type)),          l.direction.x, l.direction.y,
                                  l.direction.z, l.position.x,  l.position.y,  l.position.z};
    ThinPartsMemo::Entry& e = memo->entries[{oi, li}];
    if (e.key != key) {
        e.key = key;
        e.value = thin_parts_lit(scene, st, oi, li);
        ++memo->computed;
    }
    return e.value;
}
}  // namespace

std::string surface_name(const Object& o, int attachment) {
    static const char* const kParts[kSurfaceAttachments] = {"position", "normal", "tangent", "dpdx", "dpdy"};
    return "surface[" + o.name + "]." + kParts[attachment];
}
std::string surface_mask_name(const Object& o) { return "surface-mask[" + o.name + "]"; }

FramePlan make_frame_plan(const Scene& scene, const std::vector<ObjectStats>& stats, const RenderOptions& options,
                          const PlanState& state) {
    FramePlan plan;
    plan.options = options;

    // 1. Shadow maps: one per light that casts shadows.
    for (int l = 0; l < int(scene.lights.size()); ++l) {
        const Light& light = scene.lights[l];
        const std::string name = "shadow[" + std::to_string(l) + "]";
        if (!light.cast_shadows) {
            plan.left_out.push_back({name, "light " + std::to_string(l) + " casts no shadows"});
            continue;
        }
        const int slot = int(plan.shadowed_lights.size());
        plan.shadowed_lights.push_back(l);
        // The map depends only on the light's matrix, its size and the casters: kept while none of
        // them changed (the renderer compares them with the frame that drew it; deforming casters
        // are never "unchanged").
        if (l < int(state.shadow_ready.size()) && state.shadow_ready[l]) {
            plan.left_out.push_back({name, "kept: light " + std::to_string(l) +
                                               " and every shadow caster are unchanged since an earlier frame drew its map"});
            continue;
        }
        PlannedPass p{PassKind::Shadow, name};
        p.light = l;
        p.width = p.height = uint32_t(light.shadow_map_size);
        p.writes = {depth_target(image_of(shadow_map_name(slot), ImageFormat::Depth32f, p.width, p.height, true))};
        p.why = "light " + std::to_string(l) + " casts shadows";
        plan.passes.push_back(p);
    }
    // The finest shadow-map texel at the scene (world units), as the renderer's light matrices make
    // them (directional: 2.1 R across the map; spot/point: the map's width at the scene's centre,
    // taken as the same), for the edge-error model.
    double map_texel_world = 0;
    {
        const SceneBounds b = scene_bounds(stats);
        for (int l : plan.shadowed_lights) {
            const double t = 2.0 * 1.05 * b.radius / scene.lights[l].shadow_map_size;
            map_texel_world = map_texel_world > 0 ? std::min(map_texel_world, t) : t;
        }
    }
    std::vector<ResourceDesc> shadow_reads;  // drawn this frame or kept from an earlier one
    for (int s = 0; s < int(plan.shadowed_lights.size()); ++s) {
        const uint32_t size = uint32_t(scene.lights[plan.shadowed_lights[s]].shadow_map_size);
        shadow_reads.push_back(image_of(shadow_map_name(s), ImageFormat::Depth32f, size, size, true));
    }

    // 2. Texture-space diffusion per object with a profile (or screen space, planned after the
    // camera pass whose images it blurs, or local diffuse).
    const SceneBounds bounds = scene_bounds(stats);
    std::vector<PlannedPass> screen_passes;
    // Method auto: what screen and texture space would cost each object this frame, from plans of
    // the frame made with each (fetches of the object's own passes, pass_fetches).
    std::vector<std::array<double, 2>> auto_cost(scene.objects.size(), {0.0, 0.0});
    if (options.method == Method::Auto) {
        for (int k = 0; k < 2; ++k) {
            RenderOptions forced = options;
            forced.method = k == 0 ? Method::Screen : Method::TextureSpace;
            const FramePlan forced_plan = make_frame_plan(scene, stats, forced, state);
            for (const auto& p : forced_plan.passes)
                if (p.object >= 0) auto_cost[p.object][k] += pass_fetches(p);
            for (const auto& op : forced_plan.objects) auto_cost[op.object][k] += camera_lookup_fetches(op);
        }
    }
    for (int oi = 0; oi < int(scene.objects.size()); ++oi) {
        const Object& obj = scene.objects[oi];
        const ObjectStats& st = stats[oi];
        ObjectPlan op;
        op.object = oi;
        const auto& profile = obj.material.profile;
        if (profile) op.total_reflectance = profile->weight_sum();
        const std::string tag = "[" + obj.name + "]";
        ObjectMethod chosen = options.method == Method::Off      ? ObjectMethod::Local
                              : options.method == Method::Screen ? ObjectMethod::ScreenSpace
                                                                 : ObjectMethod::TextureSpace;
        if (profile && options.method == Method::Auto) {
            const LodChoice lod = choose_lod(scene, st, options, oi, auto_cost[oi][0], auto_cost[oi][1]);
            chosen = lod.method;
            op.predicted_error = lod.predicted_error;
            op.predicted_cost = lod.predicted_cost;
            op.lod_why = lod.why;
            op.notes.push_back("auto: " + lod.why);
        }
        if (profile && chosen == ObjectMethod::ScreenSpace) {
            op.method = ObjectMethod::ScreenSpace;
            plan_screen_object(scene, st, bounds, options, oi, map_texel_world / obj.world_units_per_mm, op, plan, screen_passes);
            plan.objects.push_back(op);
            continue;
        }
        if (!profile || chosen == ObjectMethod::Local) {
            const std::string why = !profile ? "object '" + obj.name + "' has no diffusion profile"
                                  : options.method == Method::Auto ? "auto: local diffuse"
                                                                   : "method off: diffuse is evaluated locally";
            for (const char* k : {"stretch", "irradiance", "blur"}) plan.left_out.push_back({k + tag, why});
            op.notes.push_back(why + (profile ? ", scaled by the profile's total reflectance" : ""));
            plan.objects.push_back(op);
            continue;
        }
        op.texture_space = true;
        op.method = ObjectMethod::TextureSpace;
        op.screen_rect = object_screen_rect(scene, bounds, obj, st, options);

        // Irradiance size: pinned, or matched to the object's pixel density on screen. A surface
        // patch facing the camera at the bounding sphere's distance gets kTexelsPerPixel texels
        // per pixel along each axis: N^2 = area_mm2 * (kTexelsPerPixel r_px / R_mm)^2 / uv_coverage.
        const double r_px = screen_radius_px(scene.camera, options, st.center, st.radius);
        const double radius_mm = st.radius / obj.world_units_per_mm;
        // The pinned or the footprint's size says which Gaussians are drawn at the pixel; unpinned,
        // the irradiance is rendered at the size the first blurred one needs (first_level_size).
        const double n = footprint_irradiance_texels(st, r_px, radius_mm);
        const uint32_t footprint_size = footprint_irradiance_size(n);
        const double plan_texel_mm = atlas_texel_mm(st, options.irradiance_size ? options.irradiance_size : footprint_size);
        const std::string texel_bound =
            plan_pixel_term(op, plan_texel_mm, irradiance_variation(scene, obj), "a texel, " + fmt(plan_texel_mm) + " mm");
        uint32_t Nu = options.irradiance_size, Nv = options.irradiance_size;  // texels along u and v
        if (options.irradiance_size) {
            op.size_why = "pinned by --irradiance-size";
        } else {
            op.size_why = "screen footprint: radius " + fmt(r_px, 4) + " px needs about " + fmt(n, 4) +
                          " texels across (nearest power of two, clamped to " + std::to_string(kMinIrradianceSize) +
                          ".." + std::to_string(kMaxIrradianceSize) + "): " + std::to_string(footprint_size) +
                          "^2; Gaussians narrower than " + fmt(op.pixel_term_sigma_mm) + " mm are drawn at the pixel";
            Nu = Nv = footprint_size;
            const FirstLevelSize first = first_level_size(*profile, st, op.pixel_term_sigma_mm, options.level_error_budget, footprint_size);
            if (first.width && uint64_t(first.width) * first.height < uint64_t(footprint_size) * footprint_size) {
                Nu = first.width;
                Nv = first.height;
                op.size_why += "; the irradiance only feeds the blur chain, so it is rendered at its first level's size, " +
                               atlas_size_str(Nu, Nv) + " (" + gaussian_name(*profile, first.gaussian) + ": texels <= " +
                               fmt(first.texel_limit_mm) + " mm along u and along v for a " +
                               fmt(100 * options.level_error_budget) + " % lookup-error budget)";
            }
        }
        op.irradiance_width = Nu;
        op.irradiance_height = Nv;
        op.irradiance_size = std::max(Nu, Nv);
        op.texel_mm = atlas_texel_mm(st, Nu, Nv);
        op.stretch_size = obj.is_static ? kStaticStretchSize : op.irradiance_size;
        // The images of the object's chain (levels: level_image below).
        const ResourceDesc irradiance = color_image(irradiance_name(obj), Nu, Nv);
        const ResourceDesc transmitted = color_image(transmitted_name(obj), Nu, Nv);
        const ResourceDesc stretch = color_image(stretch_name(obj), op.stretch_size, op.stretch_size, obj.is_static);
        const ResourceDesc stretch_raw = color_image(stretch_name(obj) + "-raw", op.stretch_size, op.stretch_size);

        // Stretch map: static meshes keep the one from an earlier frame.
        const bool stretch_ready = oi < int(state.stretch_ready.size()) && state.stretch_ready[oi];
        if (stretch_ready) {
            plan.left_out.push_back({"stretch" + tag, "static mesh: stretch map made in an earlier frame"});
        } else {
            PlannedPass s{PassKind::Stretch, "stretch" + tag};
            s.object = oi;
            s.width = s.height = op.stretch_size;
            s.writes = {color_target(stretch_raw)};
            s.why = obj.is_static ? "static mesh: made once, kept for later frames" : "deforming mesh: every frame";
            plan.passes.push_back(s);
            PlannedPass d{PassKind::StretchDilate, "stretch-dilate" + tag};
            d.object = oi;
            d.width = d.height = op.stretch_size;
            d.reads = {sampled(stretch_raw)};
            d.writes = {color_target(stretch)};
            d.why = "pads chart borders so blur taps near seams see a valid stretch";
            plan.passes.push_back(d);
        }

        op.pixel_mm = r_px > 0 ? radius_mm / r_px : 0.0;
        std::vector<bool> unblurred(profile->gaussians.size(), false);

        // Gaussian chain: level k = blur(level k-1, v_k - v_{k-1}), since G(a) * G(b) = G(a + b).
        const size_t first_blur_pass = plan.passes.size();
        double prev_var = 0;
        uint32_t prev_w = Nu, prev_h = Nv;  // the previous level's size along u and v
        bool prev_bspline = false;
        // Blur order and the irradiance pass' row weight follow from the object's stretch alone,
        // the same for every level (see the area weights below).
        const bool v_first = options.stretch_correction && st.ln_stretch_spread_v < st.ln_stretch_spread_u - 1e-3;
        const int first_axis = v_first ? 1 : 0, second_axis = 1 - first_axis;
        ResourceDesc prev = irradiance;
        for (int g = 0; g < int(profile->gaussians.size()); ++g) {
            const auto& term = profile->gaussians[g];
            const double sigma = std::sqrt(term.variance_mm2);
            const std::string gname = gaussian_name(*profile, g);
            unblurred[g] = sigma < op.pixel_term_sigma_mm;
            std::optional<PlannedLevel> next =
                chain_level(plan, op, *profile, g, prev_var, op.pixel_term_sigma_mm, texel_bound, "blur" + tag);
            if (!next) continue;
            PlannedLevel& lv = *next;
            // Level resolution from the error budget (level_texel_limit_mm).
            const double share = level_share(term.weights, op.total_reflectance);
            const double h_bilinear = level_texel_limit_mm(sigma, share, options.level_error_budget);
            // Sizes along u and along v, each from its own axis' typical texel h_a = s_a / size (s_a:
            // ObjectStats' median mm per uv along a), so the budget holds along both: the geometric
            // mean of the two, used before, let the coarser axis exceed it (the bust's widest level
            // had 5.0 mm texels along u against 4.75 allowed) and gave the other more texels than it
            // needs. Powers of two, never above the previous level's.
            const std::array<double, 2> s_typ{st.mm_per_uv_u, st.mm_per_uv_v};
            const std::array<double, 2> spread{st.ln_stretch_spread_u, st.ln_stretch_spread_v};
            const std::array<uint32_t, 2> prev_dims{prev_w, prev_h};
            std::array<uint32_t, 2> bilinear_dims{}, bspline_dims{};
            for (int a = 0; a < 2; ++a)
                bilinear_dims[a] = std::clamp(ceil_pow2(s_typ[a] / h_bilinear), std::min(kMinLevelSize, prev_dims[a]), prev_dims[a]);
            // A cubic B-spline lookup (4 bilinear fetches instead of 1) errs far less at the same h,
            // since the level leaves its variance h^2/3 to the lookup. A size fits an axis when, at
            // its typical texel, the lookup error is within the budget, h_a <= 1.5 sigma, and the
            // variance the blur gives up, (h_a^2 - h_a,prev^2) / 3 (less the previous level's lookup
            // variance, if it has one), is at most kMaxLookupVariance of the increment even where the
            // stretch is one standard deviation of ln s_a above its median. The smallest size that
            // fits each axis; the level takes it if that has fewer texels than the bilinear sizes.
            // D = 1 / (3 size^2): the variance in uv^2 a cubic B-spline lookup adds along an axis of
            // that size (a bilinear one: 0, as the budget above counts its error instead).
            auto lookup_uv2 = [](bool bspline, uint32_t size) { return bspline ? 1.0 / (3.0 * double(size) * size) : 0.0; };
            auto bspline_fits = [&](int a, uint32_t size) {
                const double h = s_typ[a] / size;
                const double given_up_mm2 = s_typ[a] * s_typ[a] * (lookup_uv2(true, size) - lookup_uv2(prev_bspline, prev_dims[a]));
                return lookup_edge_error(h / sigma, true) * share <= options.level_error_budget &&
                       h <= kMaxTexelPerSigma * sigma &&
                       given_up_mm2 * std::exp(2 * spread[a]) <= kMaxLookupVariance * lv.increment_mm2;
            };
            for (int a = 0; a < 2 && options.bspline_levels; ++a)
                for (uint32_t size = prev_dims[a]; size >= std::min(kMinLevelSize, prev_dims[a]) && bspline_fits(a, size); size /= 2)
                    bspline_dims[a] = size;
            lv.bspline = bspline_dims[0] > 0 && bspline_dims[1] > 0 &&
                         uint64_t(bspline_dims[0]) * bspline_dims[1] < uint64_t(bilinear_dims[0]) * bilinear_dims[1];
            const std::array<uint32_t, 2> dims = lv.bspline ? bspline_dims : bilinear_dims;
            lv.width = dims[0];
            lv.height = dims[1];
            const int level = int(op.levels.size());
            auto dims_str = [](std::array<uint32_t, 2> d) { return std::to_string(d[0]) + "x" + std::to_string(d[1]); };
            const std::string texels = "texel " + fmt(s_typ[0] / dims[0]) + " x " + fmt(s_typ[1] / dims[1]) + " mm along u x v";
            const std::string size_note =
                lv.bspline ? "reduced to " + dims_str(dims) + " (" + texels + "), looked up as a cubic B-spline (4 fetches; bilinear: " +
                                 dims_str(bilinear_dims) + " for the " + fmt(100 * options.level_error_budget) +
                                 " % lookup-error budget), its variance h^2/3 left out of the blur"
                : dims[0] == Nu && dims[1] == Nv ? std::string("full resolution")
                                               : "reduced to " + dims_str(dims) + " (" + texels + " <= " + fmt(h_bilinear) + " mm for a " +
                                                     fmt(100 * options.level_error_budget) + " % lookup-error budget)";
            // The pass along axis a leaves out the change of the camera pass' lookup variance from the
            // previous level's, s_a^2 (D_k - D_k-1) mm^2 at stretch s_a. Its kernel is made for the
            // increment less that at the typical stretch (exact discrete variance, as every kernel
            // here), and blur.frag rescales it where the stretch differs.
            auto lookup_delta_uv2 = [&](int a) {
                return lookup_uv2(lv.bspline, dims[a]) - lookup_uv2(prev_bspline, prev_dims[a]);
            };
            // Each 1-D pass downsamples only along its own axis: the first (blur-u, say) goes from
            // prev_w x prev_h to width x prev_h, the second from there to width x height. Taps sit on
            // the source's texel grid (spacing: the atlas' typical mm per source texel along that
            // axis); when the pass reduces its axis the output sample lies on a texel boundary, so
            // the taps are offset by half a texel and still each read whole texels.
            // Area weights (energy-conserving stretch correction). The irradiance texels hold
            // (E J, J), J = |dP/du x dP/dv| / J_typ the surface area of the texel (alpha is coverage
            // times area), and every lookup divides by alpha: each tap counts with the area of the
            // surface it reads, M(x) = sum w E(y) dA(y) / sum w dA(y), the discrete form of the
            // convolution over the surface instead of over the uv plane.
            // A separable pair on a product grid: tap (i, j) of the pass along a (first, at the
            // intermediate texel z_j) and along b (second, at x) stands for a uv cell
            // (h / s_a(z_j)) x (h / s_b(x)), whose surface area is h^2 J(y) / (s_a(z_j) s_b(x)).
            // So the first pass divides its output by s_a(z) (its own axis' stretch) and the second
            // multiplies by s_a(x), which cancels s_b(x)'s constant and returns alpha ~ J(x) for the
            // next level of the chain. The stretch of the first axis is read at z_j, a second-pass
            // tap away from x: exact where s_a does not vary along b. The first axis is therefore the
            // steadier one over the atlas (ObjectStats' ln-stretch spread): on a latitude-longitude
            // sphere |dP/dv| is constant and |dP/du| = 2 pi r sin(theta), so blur-v runs first and the
            // along-u width is set at each row by the row's own s_u.
            // Rows of different s_b: where s_b varies along a, the b-lines are curved (geodesic
            // curvature d ln s_b / d a_mm; near a pole they are circles of radius rho around it), and
            // the surface distance between rows rho_x and rho_y at a b-offset is
            // d^2 ~ (rho_x - rho_y)^2 + rho_x rho_y dphi^2: the kernel's b-width at row x is
            // sigma sqrt(rho_x / rho_y) and its integral over the row ~ sqrt(s_b(x) / s_b(y)). The
            // second pass gives each row the width sigma at x (right to first order in
            // sigma / rho); the row integral is the first pass' job: each of its taps is weighted by
            // (s_b(y) / s_b(x))^(-1/2). That weight is carried in the texels: the chain's textures
            // hold alpha ~ J s_b^(-1/2) (the irradiance pass multiplies by s_b^(-1/2)), the first
            // pass multiplies by s_b(z)^(1/2) (alpha ~ J / s_a for the second pass) and the second
            // by s_b(x)^(-1/2) again. Without it the exitance's centroid moves towards the pole by
            // sigma^2 / (2 rho) (0.26 mm for sigma 3 mm, 20 degrees from the pole of a 50 mm sphere).
            // The same distance gives the width at second order: averaged over the rows y the
            // kernel's b-variance at x is sigma^2 E[rho_x / rho_y] = sigma^2 (1 + sigma^2 kappa^2),
            // kappa = 1 / rho = d ln s_b / d a_mm the geodesic curvature of the b-lines. The second pass
            // of level k therefore adds v_k (1 + v_k kappa^2) - v_{k-1} (1 + v_{k-1} kappa^2)
            // = dv_k (1 + (v_k + v_{k-1}) kappa^2): its offsets are scaled by
            // sqrt(1 + (v_k + v_{k-1}) kappa^2), kappa from the stretch map at x (blur.frag).
            // Normal curvature (extrinsic: the chord, not the arc). The profile is a function of 3-D
            // distance, M(x) = int R(|x_i - x|) E dA, and texture space blurs by the distance along
            // the surface. Along a line of normal curvature kappa = 1 / rho (stretch map z, w: the
            // u- and v-lines' kappa_n from the interpolated normal) the chord to a point at arc s is
            // c = 2 rho sin(s / 2 rho) = s - kappa^2 s^3 / 24 + ..., so a Gaussian of the chord,
            // exp(-c^2 / 2v) = exp(-s^2 / 2v) (1 + kappa^2 s^4 / (24 v) + ...), is wider along the
            // surface: its variance is v (1 + x / 2) to first order in x = v kappa^2 (Gaussian
            // moments <s^4> = 3 v^2, <s^6> = 15 v^3; the exact ratio on a circle is 1.057 at x = 0.1,
            // 1.26 at 0.3: the second-order term was tried and made the 8 mm sphere worse against
            // brute and the bust no better, the chord kernel's tail being heavier than a Gaussian's).
            // Level k adds v_k (1 + x_k / 2) - v_{k-1} (1 + x_{k-1} / 2): both passes scale their
            // offsets by sqrt(1 + (v_k + v_{k-1}) kappa_n^2 / 2), kappa_n of their own lines
            // (chord_variance_mm2 = (v_{k-1}, v_k)). Its integral: on a sphere of radius rho exactly
            // the plane's (c dc = rho^2 sin t dt), but 1 + v kappa^2 / 8 + ... on a cylinder (the
            // circle's N(x), 1 + x/8 + x^2/8 to 1 % up to x = 0.75, its maximum 1.17 near x = 1);
            // to first order 1 + v (kappa_1 - kappa_2)^2 / 8 in the principal curvatures, which the
            // blur's normalised weights (integral 1) leave out. The second pass of level k multiplies
            // the radiance (not alpha, the area) by N(v_k d2) / N(v_{k-1} d2), d2 = (kappa_u - kappa_v)^2
            // (the twist kappa_uv, UV lines oblique to the principal directions, is left out).
            lv.v_first = v_first;
            const std::array<PassKind, 2> order = lv.v_first ? std::array{PassKind::BlurV, PassKind::BlurU}
                                                             : std::array{PassKind::BlurU, PassKind::BlurV};
            ResourceDesc temp;  // the first pass' output, the second's input
            for (int pass_index = 0; pass_index < 2; ++pass_index) {
                const PassKind kind = order[pass_index];
                const bool u = kind == PassKind::BlurU, first = pass_index == 0;
                // Taps on the source's texels, h apart, paired into bilinear fetches, up to 2 kMaxHalfTaps
                // a side (2 kMaxHalfTaps + 1 fetches). A wider kernel (2.5 sigma beyond that: a level
                // whose size drops far below its source's, a small object's atlas) takes every m-th
                // texel, unpaired, kMaxHalfTaps a side: clamping the count instead cut the kernel
                // (an 8 mm sphere at 1024^2: 0.77 of the 0.93 mm^2 asked, taps to 1.5 sigma).
                const int axis = u ? 0 : 1;
                const bool halves = dims[axis] < prev_dims[axis];
                const double h = s_typ[axis] / prev_dims[axis];
                const double delta_uv2 = lookup_delta_uv2(axis);
                const double kernel_mm2 = lv.increment_mm2 - s_typ[axis] * s_typ[axis] * delta_uv2;
                const double reach_texels = kKernelHalfWidthSigmas * std::sqrt(kernel_mm2) / h;
                const bool strided = reach_texels > 2 * kMaxHalfTaps + 1e-9;
                const double stride = strided ? std::ceil(reach_texels / kMaxHalfTaps - 1e-9) : 1.0;
                const double spacing = h * stride;
                if (strided && stride * h > std::sqrt(prev_var))
                    op.notes.push_back(gname + ": " + pass_kind_name(kind) + " taps " + fmt(stride) +
                                       " texels apart, farther than the source's blur (sigma " + fmt(std::sqrt(prev_var)) +
                                       " mm): it is sampled sparsely and may alias");
                const auto texel_taps = make_blur_taps(kernel_mm2, spacing, strided ? kMaxHalfTaps : 2 * kMaxHalfTaps,
                                                       kKernelHalfWidthSigmas, halves);
                PlannedPass b{kind, std::string(pass_kind_name(kind)) + tag + "[" + std::to_string(level) + "]"};
                b.object = oi;
                b.level = level;
                // The first pass reduces its own axis only; the second gives width x height.
                b.width = first && !u ? prev_w : lv.width;
                b.height = first && u ? prev_h : lv.height;
                const ResourceDesc out = first ? color_image(blur_temp_name(obj, level), b.width, b.height)
                                               : level_image(obj, level, lv.width, lv.height);
                b.reads = {sampled(first ? prev : temp), sampled(stretch)};
                b.writes = {color_target(out)};
                if (first) temp = out;
                b.taps = strided ? texel_taps : pair_for_bilinear(texel_taps);
                b.area_exponent[first_axis] = first ? -1.0f : 1.0f;       // s_a^-1 at z, s_a^+1 at x
                b.area_exponent[second_axis] = first ? 0.5f : -0.5f;      // s_b^(1/2) at z, s_b^(-1/2) at x
                if (options.stretch_correction) {  // both curvature terms belong to the stretch correction
                    if (!first) b.curvature_variance_mm2 = term.variance_mm2 + prev_var;
                    b.chord_variance_mm2 = {prev_var, term.variance_mm2};
                }
                b.lookup_compensation = delta_uv2 / kernel_mm2;
                b.lookup_scale = lv.increment_mm2 / kernel_mm2;
                b.why = gname + ": adds " + fmt(kernel_mm2) + " mm^2" +
                        (delta_uv2 > 0 ? " (its lookup adds " + fmt(lv.increment_mm2 - kernel_mm2) + ")"
                         : delta_uv2 < 0 ? " (with the " + fmt(kernel_mm2 - lv.increment_mm2) + " the previous level left to its lookup)"
                                         : std::string()) +
                        ", " + std::to_string(texel_taps.size()) +
                        (strided ? "-tap kernel " + fmt(stride) + " texels apart in " : "-texel kernel in ") +
                        std::to_string(b.taps.size()) + " bilinear fetches, " + size_note;
                if (first && lv.v_first)
                    b.why += "; runs before blur-u: |dP/dv| varies less over the atlas (ln spread " +
                             fmt(st.ln_stretch_spread_v, 2) + ") than |dP/du| (" + fmt(st.ln_stretch_spread_u, 2) + ")";
                lv.taps += int(b.taps.size());
                plan.passes.push_back(b);
            }
            op.levels.push_back(lv);
            prev_var = term.variance_mm2;
            prev_w = lv.width;
            prev_h = lv.height;
            prev_bspline = lv.bspline;
            prev = level_image(obj, level, lv.width, lv.height);
        }
        // Seams (issue 8): a blur tap that leaves a chart next to a seam edge reads the partner
        // chart across it (uv_seams.h: the seam map, made once from the UVs), so light crosses the
        // seam as it crosses the surface. Meshes without seams (or without blurred levels) pay
        // nothing: the blur shader's seam lookup is a specialisation constant.
        if (!op.levels.empty()) {
            if (st.uv_seam_edges() == 0)
                op.notes.push_back("seams: none (every mesh edge joins triangles of one chart): blur taps need no seam map");
            else if (!options.cross_seams)
                op.notes.push_back("seams: switched off by the options: each of the charts meeting at the mesh's " +
                                   std::to_string(st.uv_seam_edges()) + " seam edges is blurred alone");
            else {
                op.cross_seams = true;
                op.notes.push_back("seams: blur taps cross the mesh's " + std::to_string(st.uv_seam_edges()) +
                                   " UV seam edges into the partner chart (seam map " + std::to_string(kSeamMapSize) + "^2, made once)");
            }
        }
        if (const size_t buried = st.buried_triangle_count(); buried > 0)
            op.notes.push_back("buried surface: " + std::to_string(buried) + " of " + std::to_string(obj.mesh.indices.size() / 3) +
                               " triangles lie inside another closed part of the mesh (not on the boundary of its volume): no "
                               "light enters there, so they are left out of the irradiance atlas");
        // The chain's textures carry the row weight s_b^(-1/2) of the second blur axis from the
        // irradiance pass on (the area weights above); without a blurred level there is none.
        if (!op.levels.empty()) op.irradiance_area_exponent[second_axis] = -0.5f;
        plan_narrow_terms(*profile, unblurred, map_texel_world / obj.world_units_per_mm, options, op);

        // Transmission through thin parts (issue 10): light entering the far face of a part thinner
        // than the distance at which the profile's transmittance falls below `cutoff` (0.1 %) of its
        // reflectance leaves on the near face. It runs when (a) the profile has a transmittance
        // table (a medium in its source), (b) the mesh has a part that thin (inward-normal
        // thickness, measured once), and (c) a shadowed light (the thickness comes from its depth
        // map) reaches the far face of thin parts the camera sees, adding at least `cutoff` of what
        // the camera-facing surface reflects lit at normal incidence (thin_parts_lit's share). The
        // rule weighs the transmission against the whole object: a front light grazing the
        // bust's thin parts from just behind (the default scene: 275 mm^2 of them) adds 6e-5.
        // Forced on/off by the options.
        {
            const std::string name = "transmission" + tag;
            std::string skip;
            const auto& table = profile->transmittance;
            const double thinnest = st.thickness.min_thickness_mm;
            if (options.transmission == Transmission::Off) {
                skip = "switched off by the options";
            } else if (!table || !(table->reach_mm() > 0)) {
                skip = "profile has no transmittance table (its source names no medium)";
            } else if (plan.shadowed_lights.empty()) {
                skip = "no light casts shadows: the thickness along a light comes from its shadow map";
            } else if (options.transmission == Transmission::Auto && !(thinnest < table->reach_mm())) {
                skip = "no part thinner than " + fmt(table->reach_mm()) + " mm, where the transmittance falls below " +
                       fmt(100 * table->cutoff) + " % of the reflectance (thinnest: " +
                       (std::isfinite(thinnest) ? fmt(thinnest) + " mm" : std::string("none measured, open mesh")) + ")";
            } else {
                std::string shares;
                for (int l : plan.shadowed_lights) {
                    const ThinPartsLit lit = thin_parts_lit_kept(scene, st, oi, l, state.thin_parts);
                    const double worst = std::max({lit.share[0], lit.share[1], lit.share[2]});
                    shares += (shares.empty() ? "" : "; ") + std::string("light ") + std::to_string(l) + " adds " +
                              rgb_str(lit.share) + " of the camera-facing reflectance through " + fmt(lit.area_mm2) +
                              " mm^2 of thin parts transmitting >= " + fmt(100 * table->cutoff) + " % of their reflectance";
                    if (options.transmission == Transmission::On || worst >= table->cutoff) op.transmission_lights.push_back(l);
                }
                const std::string facts = "thinnest part " + fmt(thinnest) + " mm < " + fmt(table->reach_mm()) +
                                          " mm reach; " + shares;
                if (op.transmission_lights.empty())
                    skip = "no shadowed light reaches the far side of a thin part the camera sees with at least " +
                           fmt(100 * table->cutoff) + " % of the camera-facing reflectance (" + facts + ")";
                else
                    op.notes.push_back("transmission: " + facts);
                if (!op.transmission_lights.empty()) {
                    PlannedPass t{PassKind::Transmission, name};
                    t.object = oi;
                    t.width = Nu;  // the irradiance pass reads it texel for texel
                    t.height = Nv;
                    t.reads = shadow_reads;
                    t.writes = {color_target(transmitted)};
                    t.why = (options.transmission == Transmission::On ? "forced on by the options; " : std::string()) +
                            "light through thin parts from the shadow maps' depth and the profile's transmittance table (" +
                            facts + ")";
                    plan.passes.insert(plan.passes.begin() + first_blur_pass, t);
                }
            }
            if (!skip.empty()) plan.left_out.push_back({name, skip});
        }
        const size_t irradiance_at = first_blur_pass + (op.transmission() ? 1 : 0);

        // The irradiance texture only feeds the chain: without a blurred level it is not needed.
        if (op.levels.empty()) {
            plan.left_out.push_back({"irradiance" + tag, "no Gaussian is wider than a texel: all diffuse light is "
                                                         "evaluated at the pixel"});
        } else {
            // Static meshes: the surface is baked into the atlas once (position, normal, tangent
            // frame and the texel footprint the shadow filter needs, object space) and the pass runs
            // over the atlas' texels, so its cost follows the texel count and the lights, not the
            // triangle count. Deforming meshes rasterise the mesh into the atlas every frame.
            const bool baked = obj.is_static && options.baked_surface;
            PlannedPass irr{baked ? PassKind::IrradianceAtlas : PassKind::Irradiance, "irradiance" + tag};
            irr.object = oi;
            irr.width = Nu;
            irr.height = Nv;
            irr.reads = shadow_reads;
            if (op.transmission()) irr.reads.push_back(sampled(transmitted));
            irr.writes = {color_target(irradiance)};
            std::vector<PlannedPass> passes;
            if (baked) {
                // Kept: baked once per irradiance size. The irradiance pass samples the attachments
                // (texelFetch) and reads the mask by its depth test.
                std::vector<ResourceDesc> surface;
                for (int a = 0; a < kSurfaceAttachments; ++a)
                    surface.push_back(image_of(surface_name(obj, a), ImageFormat::Rgba32f, Nu, Nv, true));
                const ResourceDesc mask = image_of(surface_mask_name(obj), ImageFormat::Depth32f, Nu, Nv, true);
                const bool ready = oi < int(state.surface_size.size()) && state.surface_size[oi] == std::array{Nu, Nv};
                if (ready) {
                    plan.left_out.push_back({"surface" + tag, "static mesh: surface atlas at " + atlas_size_str(Nu, Nv) +
                                                                  " baked in an earlier frame"});
                } else {
                    PlannedPass bake{PassKind::Surface, "surface" + tag};
                    bake.object = oi;
                    bake.width = Nu;
                    bake.height = Nv;
                    for (const auto& a : surface) bake.writes.push_back(color_target(a));
                    bake.writes.push_back(depth_target(mask));
                    bake.why = "static mesh: position, normal, tangent frame and texel footprint per texel (object space), "
                               "rasterised once and kept (again only if the irradiance size changes)";
                    passes.push_back(bake);
                }
                irr.reads.insert(irr.reads.end(), surface.begin(), surface.end());
                irr.reads.push_back(depth_target(mask));
                irr.why = op.size_why + "; over the baked surface's texels: " + std::to_string(obj.mesh.indices.size() / 3) +
                          " triangles are not rasterised per frame; the " + fmt(100 * (1 - st.uv_coverage)) +
                          " % of texels outside every chart are skipped (the bake's depth mask)";
            } else {
                irr.why = op.size_why + (obj.is_static ? "; mesh rasterised into the atlas (baked surface switched off)"
                                                       : "; deforming mesh: rasterised into the atlas every frame "
                                                         "(a baked surface would be stale)");
            }
            passes.push_back(irr);
            plan.passes.insert(plan.passes.begin() + irradiance_at, passes.begin(), passes.end());
            op.notes.push_back("irradiance runs on every covered texel, also those off screen or facing away from every "
                               "light: blur taps of visible texels reach them (up to 2.5 sigma of the widest level), and "
                               "ambient light reaches them too");
        }
        if (options.exitance_pass) {
            PlannedPass e{PassKind::Exitance, "exitance" + tag};
            e.object = oi;
            e.width = e.height = op.irradiance_size;  // square, as the energy checks integrate it
            e.reads = shadow_reads;
            if (op.transmission()) e.reads.push_back(sampled(transmitted));
            for (int l = 0; l < int(op.levels.size()); ++l) e.reads.push_back(level_image(obj, l, op.levels[l].width, op.levels[l].height));
            e.writes = {color_target(color_image(exitance_name(obj), e.width, e.height))};
            e.why = "requested: diffuse exitance in texture space (energy checks, --dump-passes)";
            plan.passes.push_back(e);
        }
        plan.objects.push_back(op);
    }

    // 3. Camera pass: diffuse from the levels (or local) plus the specular layer, linear HDR.
    PlannedPass fin{PassKind::Final, "final"};
    fin.width = options.width;
    fin.height = options.height;
    fin.reads = shadow_reads;
    for (const auto& op : plan.objects) {
        if (!op.texture_space) continue;
        const Object& obj = scene.objects[op.object];
        for (int l = 0; l < int(op.levels.size()); ++l) fin.reads.push_back(level_image(obj, l, op.levels[l].width, op.levels[l].height));
        if (op.transmission()) fin.reads.push_back(color_image(transmitted_name(obj), op.irradiance_width, op.irradiance_height));
    }
    const ResourceDesc hdr = color_image(hdr_name(), options.width, options.height);
    fin.writes = {color_target(hdr),
                  depth_target(image_of(camera_depth_name(), ImageFormat::Depth32f, options.width, options.height))};
    fin.why = options.specular ? "diffuse + specular into linear HDR" : "diffuse only (specular layer off)";
    const bool any_screen = std::any_of(plan.objects.begin(), plan.objects.end(), [](const ObjectPlan& op) { return op.screen_space(); });
    if (any_screen) {
        const uint32_t W = options.width, H = options.height;
        fin.writes.insert(fin.writes.end(), {color_target(screen_grid_image(kScreenIrradiance, 1, W, H)),
                                             color_target(screen_grid_image(kScreenExit, 1, W, H)),
                                             color_target(screen_depth_image(1, W, H))});
        for (const auto& op : plan.objects)
            if (op.screen_space()) fin.clear_rects.push_back(op.screen_rect);
        fin.why += "; screen-space objects: specular only into HDR, their diffuse irradiance (times the pre-scatter "
                   "albedo), exit factor, depth and id into separate images, cleared within their rectangles only";
    }
    plan.passes.push_back(fin);
    plan.passes.insert(plan.passes.end(), screen_passes.begin(), screen_passes.end());
    if (!options.specular) plan.left_out.push_back({"specular", "switched off by the options"});

    PlannedPass tm{PassKind::Tonemap, "tonemap"};
    tm.width = options.width;
    tm.height = options.height;
    tm.reads = {sampled(hdr)};
    tm.writes = {color_target(image_of(ldr_name(), ImageFormat::Rgba8, options.width, options.height))};
    tm.why = "exposure, filmic curve, sRGB encoding for PNG and display";
    plan.passes.push_back(tm);

    if (options.floor_pass) {
        for (const auto& op : plan.objects) {
            if (!op.texture_space) continue;
            const Object& obj = scene.objects[op.object];
            PlannedPass f{PassKind::FloorCopy, "floor-copy[" + obj.name + "]"};
            f.object = op.object;
            f.width = op.irradiance_width;
            f.height = op.irradiance_height;
            f.reads = {color_image(irradiance_name(obj), f.width, f.height)};
            f.writes = {color_target(color_image("floor-copy-target[" + obj.name + "]", f.width, f.height))};
            f.why = "benchmark floor: one texelFetch per texel of the irradiance texture";
            plan.passes.push_back(f);
            break;
        }
    }
    return plan;
}

std::vector<std::string> FramePlan::pass_names() const {
    std::vector<std::string> n;
    for (const auto& p : passes) n.push_back(p.name);
    return n;
}

std::string FramePlan::explain() const {
    std::ostringstream s;
    s << "frame plan: " << options.width << "x" << options.height << ", method "
      << method_name(options.method) << ", " << passes.size() << " passes\n";
    for (const auto& p : passes) {
        s << "  run  " << p.name << "  " << p.width << "x" << p.height << "  -- " << p.why << "\n";
    }
    for (const auto& l : left_out) s << "  skip " << l.name << "  -- " << l.why << "\n";
    for (const auto& op : objects) {
        s << "  object " << op.object << ": "
          << (op.texture_space ? "texture-space, irradiance " + atlas_size_str(op.irradiance_width, op.irradiance_height) +
                                     ", texel " +
                                     fmt(op.texel_mm) + " mm, " + std::to_string(op.levels.size()) + " blurred levels"
                               : op.screen_space() ? "screen-space, " + std::to_string(op.levels.size()) + " blurred levels"
                                                   : std::string("local diffuse"))
          << ", unblurred weight " << rgb_str(op.unblurred_weight) << ", total reflectance "
          << rgb_str(op.total_reflectance);
        if (op.texture_space)
            s << ", pixel " << fmt(op.pixel_mm) << " mm, expected error at a hard shadow edge " << rgb_str(op.edge_error)
              << " of the plateau";
        if (op.screen_space()) s << ", pixel " << fmt(op.pixel_mm) << " mm";
        if (op.predicted_error >= 0)
            s << "; auto chose " << object_method_name(op.method) << ": predicted error " << fmt(100 * op.predicted_error)
              << " % (budget " << fmt(100 * options.error_budget) << " %), predicted cost " << fmt(op.predicted_cost)
              << " ms";
        s << "\n";
        for (const auto& n : op.notes) s << "    note: " << n << "\n";
    }
    return s.str();
}

nlohmann::json FramePlan::to_json() const {
    nlohmann::json j;
    j["width"] = options.width;
    j["height"] = options.height;
    j["passes"] = nlohmann::json::array();
    auto names = [](const std::vector<ResourceDesc>& rs) {
        std::vector<std::string> n;
        for (const auto& r : rs) n.push_back(r.name);
        return n;
    };
    auto described = [](const std::vector<ResourceDesc>& rs) {
        nlohmann::json a = nlohmann::json::array();
        for (const auto& r : rs)
            a.push_back({{"name", r.name}, {"format", image_format_name(r.format)}, {"width", r.width},
                         {"height", r.height}, {"access", access_name(r.access)}, {"kept", r.kept}});
        return a;
    };
    for (const auto& p : passes)
        j["passes"].push_back({{"name", p.name}, {"kind", pass_kind_name(p.kind)}, {"width", p.width},
                               {"height", p.height}, {"reads", names(p.reads)}, {"writes", names(p.writes)},
                               {"read_images", described(p.reads)}, {"written_images", described(p.writes)},
                               {"why", p.why}, {"taps", p.taps.size()}, {"rect", p.rect}, {"fetches", pass_fetches(p)}});
    j["objects"] = nlohmann::json::array();
    for (const auto& op : objects)
        j["objects"].push_back({{"object", op.object}, {"texture_space", op.texture_space},
                                {"irradiance_size", op.irradiance_size}, {"irradiance_width", op.irradiance_width},
                                {"irradiance_height", op.irradiance_height}, {"texel_mm", op.texel_mm},
                                {"pixel_mm", op.pixel_mm}, {"unblurred_weight", op.unblurred_weight},
                                {"narrow_sigma_mm", [&] {
                                     std::vector<double> v;
                                     for (const auto& t : op.narrow) v.push_back(t.sigma_mm);
                                     return v;
                                 }()},
                                {"transmission_lights", op.transmission_lights},
                                {"expected_edge_error", op.edge_error},
                                {"method", object_method_name(op.method)}, {"screen_rect", op.screen_rect},
                                {"predicted_error", op.predicted_error}, {"predicted_cost", op.predicted_cost}});
    j["left_out"] = nlohmann::json::array();
    for (const auto& l : left_out) j["left_out"].push_back({{"name", l.name}, {"why", l.why}});
    return j;
}

}  // namespace render
