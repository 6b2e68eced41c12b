// Shared declarations of the mesh passes (irradiance, stretch, final). The host fills these
// blocks (src/render/gpu_types.h mirrors them); all physics constants arrive from the CPU.
#ifndef COMMON_GLSL
#define COMMON_GLSL

#define MAX_LIGHTS 4
#define MAX_LEVELS 8
#define EXIT_BINS 16   // kExitBins in src/render/gpu_types.h
#define TRANSMIT_ENTRIES 64  // kTransmitEntries in src/render/gpu_types.h
#define PI 3.14159265358979

// Shader features a scene may not need: specialisation constants, so unused code is compiled out.
layout(constant_id = 0) const int HAS_ALBEDO_TEX = 0;
layout(constant_id = 1) const int HAS_NORMAL_TEX = 0;
layout(constant_id = 2) const int HAS_SPECULAR_TEX = 0;
layout(constant_id = 3) const int SHADOW_COUNT = 0;
layout(constant_id = 4) const int DIFFUSE_TEXTURE_SPACE = 0;  // 1: levels from the blur chain
layout(constant_id = 5) const int LEVEL_COUNT = 0;
layout(constant_id = 6) const int SPECULAR = 1;
layout(constant_id = 7) const int OUTPUT_EXITANCE = 0;
layout(constant_id = 8) const int LIGHT_COUNT = 0;      // fixed loop bounds unroll (lavapipe: much faster)
// Shadow-map slot of each light (-1: unshadowed), so lookups are resolved when the pipeline is
// made: no texture fetch under a branch the compiler cannot see is uniform.
layout(constant_id = 9) const int SHADOW_SLOT_0 = -1;
layout(constant_id = 10) const int SHADOW_SLOT_1 = -1;
layout(constant_id = 11) const int SHADOW_SLOT_2 = -1;
layout(constant_id = 12) const int SHADOW_SLOT_3 = -1;   // final.frag in texture space: write M(x)
layout(constant_id = 13) const int TRANSMISSION = 0;     // 1: add transmitted_tex (light through thin parts)
// Camera pass in texture space: the unblurred Gaussians (narrower than a texel) drawn one by one
// with edge-resolved shadows (narrow_visibility); 0: the unblurred weight times E at the pixel.
layout(constant_id = 15) const int NARROW_COUNT = 0;
layout(constant_id = 16) const int NARROW_STEPS = 5;   // bisection steps of narrow_visibility's edge search
layout(constant_id = 17) const int LEVEL_BSPLINE = 0;  // bit k: level k is looked up as a cubic B-spline (frame plan)
layout(constant_id = 18) const int NARROW_RAMP_FROM = 0;  // the first unblurred Gaussian drawn with the terminator ramp (frame plan)
#define MAX_NARROW 4   // kMaxNarrow in src/render/gpu_types.h

struct LightData {
    vec4 color;          // rgb * intensity; w = type (0 directional, 1 point, 2 spot)
    vec4 position;       // xyz world; w = shadow slot (-1: none)
    vec4 direction;      // xyz direction of travel; w = cos(outer cone)
    vec4 params;         // x = cos(inner cone), y = world size of one shadow-map texel at the scene
    mat4 shadow_matrix;  // world -> light clip space
    mat4 shadow_inverse; // light clip space -> world
};

layout(set = 0, binding = 0) uniform FrameBlock {
    mat4 view_proj;
    vec4 camera_position;  // w = 1: xyz = eye position (perspective); w = 0: xyz = unit direction to the eye (orthographic)
    vec4 ambient;          // rgb uniform irradiance
    ivec4 counts;          // x = light count
    LightData lights[MAX_LIGHTS];
    vec4 camera_forward;   // xyz: unit view direction (screen-space depth along it)
} frame;

layout(set = 0, binding = 1) uniform ObjectBlock {
    mat4 model;
    mat4 normal_matrix;
    vec4 pre_albedo;        // rgb = albedo^mix (untextured, computed on the CPU), w = pre-scatter mix
    vec4 post_albedo;       // rgb = albedo^(1 - mix)
    vec4 material;          // x roughness, y specular intensity, z eta, w F_dr(eta) (exact, from the CPU)
    vec4 misc;              // x = mm per world unit, y = 1 / J_typ (texel_irradiance.glsl), z = object index + 1
    vec4 unblurred_weight;  // rgb: weight of the unblurred irradiance (local diffuse: total reflectance)
    vec4 level_weight[MAX_LEVELS];
    vec4 exit_factor[EXIT_BINS];  // rgb: L/M (1/sr) at mu_o = (j + 1/2)/EXIT_BINS, from sss::exit_radiance_factor
    vec4 transmit_step;     // rgb: mm between transmittance entries (0: none)
    vec4 transmit_lights;   // per light: 1 when the plan includes its transmission
    vec4 transmit_table[TRANSMIT_ENTRIES];  // rgb: T_c(j step_c) / R_c, from sss::make_transmittance_table
    vec4 area_weight;             // xy: 1 / typical mm per uv (u, v); zw: exponents of the relative stretch (irradiance.frag)
    vec4 narrow_term[MAX_NARROW]; // rgb: weight, a: drawn sigma (mm) of the unblurred Gaussians, narrowest first (NARROW_COUNT)
} object;

layout(set = 0, binding = 2) uniform sampler2D albedo_tex;
layout(set = 0, binding = 3) uniform sampler2D normal_tex;
layout(set = 0, binding = 4) uniform sampler2D specular_tex;
layout(set = 0, binding = 5) uniform sampler2DShadow shadow_maps[MAX_LIGHTS];
layout(set = 0, binding = 6) uniform sampler2D shadow_depth[MAX_LIGHTS];  // the same maps, depth values
layout(set = 0, binding = 7) uniform sampler2D level_tex[MAX_LEVELS];
layout(set = 0, binding = 9) uniform sampler2D transmitted_tex;  // transmission pass output

// Unpolarised Fresnel reflectance of a smooth dielectric, light arriving from outside
// (same formula as sss::fresnel_dielectric).
float fresnel_dielectric(float eta, float cos_i) {
    cos_i = clamp(cos_i, 0.0, 1.0);
    float sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0) return 1.0;
    float cos_t = sqrt(1.0 - sin2_t);
    float r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    float r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5 * (r_parl * r_parl + r_perp * r_perp);
}

// pow with pow(x, 0) = 1 also for x = 0 (GLSL leaves that undefined).
vec3 pow_safe(vec3 x, float e) { return e == 0.0 ? vec3(1.0) : pow(max(x, vec3(0.0)), vec3(e)); }

// Pre-scatter albedo^mix multiplies the light entering; post-scatter albedo^(1 - mix) the light
// leaving (d'Eon & Luebke 2007). Untextured materials get both from the CPU.
vec3 pre_scatter_albedo(vec2 uv) {
    if (HAS_ALBEDO_TEX != 0) return pow_safe(texture(albedo_tex, uv).rgb, object.pre_albedo.w);
    return object.pre_albedo.rgb;
}
vec3 post_scatter_albedo(vec2 uv) {
    if (HAS_ALBEDO_TEX != 0) return pow_safe(texture(albedo_tex, uv).rgb, 1.0 - object.pre_albedo.w);
    return object.post_albedo.rgb;
}

float specular_scale(vec2 uv) {
    float s = object.material.y;
    if (HAS_SPECULAR_TEX != 0) s *= texture(specular_tex, uv).r;
    return s;
}

vec3 shading_normal(vec3 n, vec4 t, vec2 uv) {
    vec3 N = normalize(n);
    if (HAS_NORMAL_TEX != 0) {
        vec3 T = normalize(t.xyz - N * dot(N, t.xyz));
        vec3 B = cross(N, T) * t.w;
        vec3 m = texture(normal_tex, uv).xyz * 2.0 - 1.0;
        N = normalize(T * m.x + B * m.y + N * m.z);
    }
    return N;
}

int shadow_slot(int i) {
    return i == 0 ? SHADOW_SLOT_0 : i == 1 ? SHADOW_SLOT_1 : i == 2 ? SHADOW_SLOT_2 : SHADOW_SLOT_3;
}

// Direction from P towards the eye: the camera's view direction for an orthographic camera (all
// rays parallel), towards the eye position for a perspective one.
vec3 view_vector(vec3 P) {
    return frame.camera_position.w > 0.5 ? normalize(frame.camera_position.xyz - P) : frame.camera_position.xyz;
}

// Unit direction from P towards light i.
vec3 light_direction(int i, vec3 P) {
    LightData light = frame.lights[i];
    return int(light.color.w) == 0 ? -normalize(light.direction.xyz) : normalize(light.position.xyz - P);
}

// Shadow taps per axis of the footprint filter (shadow_visibility): 3 in the camera pass, 2 in
// the irradiance pass (irradiance.frag defines it first; its texels feed blurs and the texture
// share, and its cost is per texel of a 1024^2 or larger atlas). frame_plan.cpp's edge model
// follows the same counts.
#ifndef SHADOW_TAPS
#define SHADOW_TAPS 3
#endif

// Fraction of the sample's footprint that light i reaches (percentage-closer filtering). The
// footprint is a parallelogram in world units spanned by fx, fy: one irradiance texel in the
// texture-space passes, one pixel in the camera pass (screen derivatives of the position).
// Visibility is averaged over it: SHADOW_TAPS^2 taps at the centres of its sub-cells, each a
// hardware-bilinear depth compare (2 x 2 map texels), so the kernel is the footprint's box
// convolved with the map's bilinear tent. Where the footprint spans more than ~2 map texels per
// tap the taps no longer overlap and the 3 x 3 taps are a stratified estimate of the footprint's
// coverage; each axis is capped at 4 SHADOW_TAPS map texels (grazing pixels in the camera pass).
// Acne: a tap is moved towards the light, not along the normal. Along L its place in the map
// stays the same (exactly for a directional light, along the ray for a point light), so the
// shadow edge does not move; only its depth changes, by the map's depth error at a receiver
// tilted by theta from L: half a texel of rasterisation plus 1.5 texels of bilinear reach,
// times tan(theta). Lookups outside the map read the sampler's white border (lit); depth beyond
// the far plane is clamped to it.
float shadow_visibility(int i, vec3 P, vec3 Ngeom, vec3 fx, vec3 fy) {
    int slot = shadow_slot(i);
    if (SHADOW_COUNT == 0 || slot < 0) return 1.0;
    LightData light = frame.lights[i];
    vec3 L = light_direction(i, P);
    float texel = light.params.y;
    float cos_t = clamp(abs(dot(Ngeom, L)), 0.1, 1.0);
    float tan_t = sqrt(1.0 - cos_t * cos_t) / cos_t;
    float cap = 4.0 * float(SHADOW_TAPS) * texel;
    fx *= min(1.0, cap / max(length(fx), 1e-20)) / float(SHADOW_TAPS);
    fy *= min(1.0, cap / max(length(fy), 1e-20)) / float(SHADOW_TAPS);
    // Light clip coordinates are affine in the world position: transform the centre and the two
    // tap steps once, and each tap is c0 + a cx + b cy (divided by its own w).
    vec4 c0 = light.shadow_matrix * vec4(P + L * texel * (0.5 + 1.5 * tan_t), 1.0);
    vec4 cx = light.shadow_matrix * vec4(fx, 0.0), cy = light.shadow_matrix * vec4(fy, 0.0);
    float sum = 0.0;
    const float mid = 0.5 * float(SHADOW_TAPS - 1);
    for (int b = 0; b < SHADOW_TAPS; ++b)
        for (int a = 0; a < SHADOW_TAPS; ++a) {
            vec4 c = c0 + cx * (float(a) - mid) + cy * (float(b) - mid);
            c.xyz /= c.w;
            sum += texture(shadow_maps[slot], vec3(c.xy * 0.5 + 0.5, min(c.z, 1.0)));
        }
    return sum * (1.0 / float(SHADOW_TAPS * SHADOW_TAPS));
}

// ---- Edge-resolved shadows for the unblurred Gaussians (issue 8) ---------------------------------
// Standard normal CDF Phi(x) = (1 + erf(x / sqrt 2)) / 2, erf by Abramowitz & Stegun 7.1.26
// (|error| <= 1.5e-7).
// With it the standard normal density phi(x) = exp(-x^2 / 2) / sqrt(2 pi), from the same exp.
float std_normal_cdf_pdf(float x, out float pdf) {
    float z = abs(x) * 0.70710678;
    float t = 1.0 / (1.0 + 0.3275911 * z), e = exp(-z * z);
    float poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    pdf = 0.3989422804 * e;
    return 0.5 + 0.5 * sign(x) * (1.0 - poly * e);
}
float std_normal_cdf(float x) {
    float pdf;
    return std_normal_cdf_pdf(x, pdf);
}

// One bilinear depth compare at light clip coordinates c (implicit LOD: the taps run in uniform
// control flow, every one unconditional, and the maps have a single level).
float shadow_tap(int slot, vec4 c) {
    c.xyz /= c.w;
    return texture(shadow_maps[slot], vec3(c.xy * 0.5 + 0.5, min(c.z, 1.0)));
}

// Taps on the plane through P perpendicular to Ngeom, offset o in units of R, in light clip space
// (affine in the world position): c0 + cT o.x + cB o.y, moved towards the light by cK |o|^2. That
// last term keeps a curved surface from shadowing its own taps: a convex surface of radius rho
// lies r^2 / (2 rho) below its tangent plane at distance r, which near the terminator the light
// ray to a tap crosses; with rho = kMinCurvatureRadiusMm the tap is moved by r^2 / (2 rho cos)
// (on the head scan at 640x360, R = 4.2 mm: without it a dark jagged line ran along the nose).
const float kMinCurvatureRadiusMm = 4.0;
struct TapFrame {
    vec4 c0, cT, cB, cK;
};
float plane_tap(int slot, TapFrame f, vec2 o) {
    return shadow_tap(slot, f.c0 + f.cT * o.x + f.cB * o.y + f.cK * dot(o, o));
}

// The crossing of 1/2 inside a bracket [ta, tb] with values va, vb on either side of 1/2: a
// linear interpolation (the bilinear compare's ramp is linear within a map texel).
float bracket_crossing(float ta, float tb, float va, float vb) {
    return abs(vb - va) > 1e-6 ? ta + (0.5 - va) / (vb - va) * (tb - ta) : 0.5 * (ta + tb);
}

// One bisection step of the bracket [ta, tb] (values va, vb) at tm, where V = vm.
void bisect_step(float tm, float vm, inout float ta, inout float tb, inout float va, inout float vb) {
    bool lower = (vm - 0.5) * (va - 0.5) > 0.0;
    ta = lower ? tm : ta, va = lower ? vm : va;
    tb = lower ? tb : tm, vb = lower ? vb : vm;
}

// Visibility of light i for each unblurred Gaussian k: the light's shadow on the surface convolved
// with the Gaussian itself, V_k(x) = (G_sigma_k * V)(x) in the tangent plane, which is what the
// exitance sum_k w_k (G_k * E)(x) needs of a Gaussian too narrow for the irradiance texture. Lights
// here are points or directions, so shadows are hard: near x a shadow edge is a line, and for a
// line at signed distance d (into the lit side) the convolution is exactly Phi(d / sigma_k). So
// instead of filtering (a 0.02-0.4 mm Gaussian over a map of 0.04-0.15 mm texels would need
// 10^2-10^3 taps, and the one-pixel box of the footprint filter is not the Gaussian), the edge
// is located and Phi evaluated:
//  1. probe: 3 x 3 taps at spacing R = 3 sigma_max in the tangent plane; a straight edge closer
//     than R to x always separates two of them. All equal: no edge within reach, V_k = the centre.
//  2. the probe's first moment points into the lit side, n0, roughly along the edge's normal n: on
//     a 3 x 3 grid within 12 degrees (edges at 30 degrees: moment at 18), which lengthens the
//     distance below by 1/cos, 2 %. Along x + t n0 the crossing of 1/2 is found (step 2 below).
//     The bilinear compares make V continuous; it crosses 1/2 halfway between the last occluded
//     and the first lit map texel centre, so the edge is placed within half a map texel
//     (frame_plan.cpp's expected edge error).
//  2b. along a staircased edge (at 30 degrees to the map, say) that crossing follows each stair,
//     up to half a texel either way, while the physical convolution averages the edge along its
//     length over sigma_k. So the crossings on the parallel lines one map texel either side are
//     found too (5 taps each) and
//  3. V_k = sum_j g_k(y_j) Phi(d_j / sigma_k) / sum_j g_k(y_j), d_j = -t_j (or t_j where V falls
//     along n0), g_k the Gaussian along the edge at y_j = 0, -+1 texel: each slice across the
//     edge is a step, and the Gaussian's integral along the edge weights them. One line alone: a
//     ripple of 7.1 % of the plateau in blue (GPU Gems 3, edge at 30 degrees to a 4096^2 map);
//     three: 3.8 %.
// Where the line does not cross (a corner, a strip narrower than R) V_k is the centre's value.
// Taps lie on the plane through P perpendicular to Ngeom and are moved towards the light as in
// shadow_visibility (acne), and for curvature (plane_tap). llvmpipe runs both sides of a branch
// (and a loop's first pass, and code after a discard) for all lanes, so a skipped path saves
// nothing there, and it spills dynamically indexed arrays to memory: the probe's taps are
// unconditional, and the search after it is one loop of single taps that lanes leave together.
void narrow_visibility(int i, vec3 P, vec3 Ngeom, out float vis[MAX_NARROW]) {
    for (int k = 0; k < MAX_NARROW; ++k) vis[k] = 1.0;
    int slot = shadow_slot(i);
    if (SHADOW_COUNT == 0 || slot < 0 || NARROW_COUNT == 0) return;
    LightData light = frame.lights[i];
    vec3 L = light_direction(i, P);
    float texel = light.params.y;
    float cos_t = clamp(abs(dot(Ngeom, L)), 0.1, 1.0);
    float tan_t = sqrt(1.0 - cos_t * cos_t) / cos_t;
    vec3 T = normalize(abs(Ngeom.x) < 0.9 ? cross(Ngeom, vec3(1.0, 0.0, 0.0)) : cross(Ngeom, vec3(0.0, 1.0, 0.0)));
    vec3 B = cross(Ngeom, T);
    float mm = object.misc.x;  // mm per world unit
    float R = 3.0 * object.narrow_term[NARROW_COUNT - 1].a / mm;
    TapFrame f;
    f.c0 = light.shadow_matrix * vec4(P + L * texel * (0.5 + 1.5 * tan_t), 1.0);
    f.cT = light.shadow_matrix * vec4(T * R, 0.0);
    f.cB = light.shadow_matrix * vec4(B * R, 0.0);
    f.cK = light.shadow_matrix * vec4(L * (R * R * mm / (2.0 * kMinCurvatureRadiusMm * cos_t)), 0.0);
    // 1. probe
    float lo = 1.0, hi = 0.0, centre = 0.0;
    vec2 moment = vec2(0.0);
    for (int b = -1; b <= 1; ++b)
        for (int a = -1; a <= 1; ++a) {
            float v = plane_tap(slot, f, vec2(a, b));
            lo = min(lo, v), hi = max(hi, v);
            moment += v * vec2(a, b);
            if (a == 0 && b == 0) centre = v;
        }
    // 2. along n0, from the centre outwards: samples R/2 apart at t = -1, -1/2, 1/2, 1 (t in units
    // of R; the centre's value is known), the nearest bracket of 1/2 to the centre, then
    // NARROW_STEPS bisection steps (the plan's count: until the bracket is below half a map
    // texel, where the bilinear compare's ramp is linear) and a linear interpolation: t_star.
    // rising: +1 where V grows with t. No bracket: no crossing (a corner, a strip narrower than R).
    // 2b. the same crossing on the lines one map texel either side, e0 h: the two ends of
    // t_star +- 1.5 h, 3 bisection steps (the bracket ends below half a texel), a linear
    // interpolation; without a bracket there, t_star itself.
    // One tap per pass of a single loop, which runs only where the probe saw an edge: llvmpipe
    // leaves a loop once no lane goes on (after a first, masked pass), so far from any edge the
    // search costs one tap instead of 14 + NARROW_STEPS (the camera pass: 52 -> 20 ms measured
    // with the search left out on the default bust at 1280x720); a GPU skips it by the branch.
    vec2 n0 = length(moment) > 1e-4 ? normalize(moment) : vec2(1.0, 0.0), e0 = vec2(-n0.y, n0.x);
    float h = texel / R;  // one map texel, units of R
    const int kFirst = 4, kNear = kFirst + NARROW_STEPS, kSide = 5;  // taps: first samples, along n0, per side line
    bool probe_edge = hi - lo >= 1e-3;
    float v0 = 0.0, v1 = 0.0, v3 = 0.0, v4 = 0.0;
    float ta = 0.0, tb = 0.0, va = 0.0, vb = 0.0, t_star = 0.0, t_minus = 0.0, t_plus = 0.0, rising = 1.0;
    bool crossed = false, side_bracketed = false;
    vec2 o0 = vec2(0.0);
    int taps = probe_edge ? kNear + 2 * kSide : 0;
    for (int s = 0; s < taps; ++s) {
        if (s == kFirst) {
            // nearest bracket to the centre: [0, 1/2], [-1/2, 0], then [1/2, 1], [-1, -1/2]
            // (selects, no dynamically indexed array: llvmpipe spills those to memory)
            float v2 = centre;
            bool b2 = (v2 - 0.5) * (v3 - 0.5) <= 0.0 && v2 != v3, b1 = (v1 - 0.5) * (v2 - 0.5) <= 0.0 && v1 != v2;
            bool b3 = (v3 - 0.5) * (v4 - 0.5) <= 0.0 && v3 != v4, b0 = (v0 - 0.5) * (v1 - 0.5) <= 0.0 && v0 != v1;
            ta = b2 ? 0.0 : b1 ? -0.5 : b3 ? 0.5 : -1.0;
            va = b2 ? v2 : b1 ? v1 : b3 ? v3 : v0;
            vb = b2 ? v3 : b1 ? v2 : b3 ? v4 : v1;
            tb = ta + 0.5;
            rising = vb > va ? 1.0 : -1.0;
            crossed = b0 || b1 || b2 || b3;
        }
        if (s == kNear) t_star = bracket_crossing(ta, tb, va, vb), o0 = -e0 * h;
        if (s == kNear + kSide) t_minus = side_bracketed ? bracket_crossing(ta, tb, va, vb) : t_star, o0 = e0 * h;
        // where this pass' tap lies along o0 + n0 t
        int side = s - (s < kNear + kSide ? kNear : kNear + kSide);  // 0 .. kSide - 1 on a side line
        float t = s < kFirst ? (s == 0 ? -1.0 : s == 1 ? -0.5 : s == 2 ? 0.5 : 1.0)
                  : s >= kNear && side == 0 ? t_star - 1.5 * h
                  : s >= kNear && side == 1 ? t_star + 1.5 * h
                  : 0.5 * (ta + tb);
        float v = plane_tap(slot, f, o0 + n0 * t);
        if (s < kFirst) {
            v0 = s == 0 ? v : v0, v1 = s == 1 ? v : v1, v3 = s == 2 ? v : v3, v4 = s == 3 ? v : v4;
        } else if (s >= kNear && side == 0) {
            ta = t, va = v;
        } else if (s >= kNear && side == 1) {
            tb = t, vb = v;
            side_bracketed = (va - 0.5) * (vb - 0.5) <= 0.0 && va != vb;
        } else {
            bisect_step(t, v, ta, tb, va, vb);
        }
    }
    if (taps > 0) t_plus = side_bracketed ? bracket_crossing(ta, tb, va, vb) : t_star;
    // 3. per Gaussian, the three slices weighted by the Gaussian along the edge
    bool edge = probe_edge && crossed;
    for (int k = 0; k < NARROW_COUNT; ++k) {
        float sigma = object.narrow_term[k].a / (mm * R);  // units of R
        float w_side = exp(-0.5 * h * h / (sigma * sigma));
        float v = (std_normal_cdf(-rising * t_star / sigma) +
                   w_side * (std_normal_cdf(-rising * t_minus / sigma) + std_normal_cdf(-rising * t_plus / sigma))) /
                  (1.0 + 2.0 * w_side);
        vis[k] = edge ? v : centre;
    }
}

// Visibility of each light, filtered once per invocation and read by every lighting term:
// PREPARE_SHADOWS(P, Ngeom) in main(), in uniform control flow (a macro because the vertex
// shaders that include this file have no derivatives).
// With unblurred Gaussians drawn one by one (the camera pass in texture space) each light's
// visibility is resolved at the edge per Gaussian instead (narrow_visibility), and the specular
// layer sees the narrowest one's: the light at the point, the edge placed as the diffuse one.
float light_visibility[MAX_LIGHTS];
float narrow_light_visibility[MAX_LIGHTS * MAX_NARROW];  // [i * MAX_NARROW + k]
void prepare_light(int i, vec3 P, vec3 Ngeom, vec3 fx, vec3 fy) {
    if (NARROW_COUNT > 0) {
        float vis[MAX_NARROW];
        narrow_visibility(i, P, Ngeom, vis);
        for (int k = 0; k < MAX_NARROW; ++k) narrow_light_visibility[i * MAX_NARROW + k] = vis[k];
        light_visibility[i] = vis[0];
    } else {
        light_visibility[i] = shadow_visibility(i, P, Ngeom, fx, fy);
    }
}
// One call per light with a constant index, not a loop: a loop too long to unroll would index the
// shadow-map array with a variable (llvmpipe then samples lane by lane: the camera pass cost 3x).
void prepare_shadows(vec3 P, vec3 Ngeom, vec3 fx, vec3 fy) {
    if (LIGHT_COUNT > 0) prepare_light(0, P, Ngeom, fx, fy);
    if (LIGHT_COUNT > 1) prepare_light(1, P, Ngeom, fx, fy);
    if (LIGHT_COUNT > 2) prepare_light(2, P, Ngeom, fx, fy);
    if (LIGHT_COUNT > 3) prepare_light(3, P, Ngeom, fx, fy);
}
// For the unblurred Gaussians (narrow_exitance), from the screen derivatives of P (a = dP/dx,
// b = dP/dy) and of the interpolated normal (na, nb) through the surface metric
// G = [a.a a.b; a.b b.b]:
//   light_cosine_gradient[i] = |grad (Ngeom . L_i)| along the surface (1/mm), c^T G^-1 c with
//     c = (na . L, nb . L): how fast each light's cosine falls towards its terminator;
//   narrow_curvature2 = trace(S^T S) = kappa_1^2 + kappa_2^2 (1/mm^2) of the shape operator
//     S = dN/dP: |dN/ds_1|^2 + |dN/ds_2|^2 over any orthonormal pair, trace(J G^-1 J^T), J = [na nb].
float light_cosine_gradient[MAX_LIGHTS];
float narrow_curvature2 = 0.0;
void prepare_narrow_geometry(vec3 P, vec3 a, vec3 b, vec3 na, vec3 nb) {
    float aa = dot(a, a), ab = dot(a, b), bb = dot(b, b);
    float det = aa * bb - ab * ab, mm = object.misc.x;
    for (int i = 0; i < MAX_LIGHTS; ++i) light_cosine_gradient[i] = 0.0;
    narrow_curvature2 = 0.0;
    if (!(det > 1e-12 * aa * bb)) return;  // a degenerate footprint (silhouette): a plane, no terminator ramp
    // G^-1 = [bb -ab; -ab aa] / det, and mm^2 turns 1/world^2 into 1/mm^2
    float inv = 1.0 / (det * mm * mm);
    narrow_curvature2 = max(dot(na, na) * bb - 2.0 * dot(na, nb) * ab + dot(nb, nb) * aa, 0.0) * inv;
    for (int i = 0; i < LIGHT_COUNT; ++i) {
        vec3 L = light_direction(i, P);
        float cx = dot(na, L), cy = dot(nb, L);
        light_cosine_gradient[i] = sqrt(max(cx * cx * bb - 2.0 * cx * cy * ab + cy * cy * aa, 0.0) * inv);
    }
}
#define PREPARE_SHADOWS(P, Ngeom) \
    prepare_shadows(P, Ngeom, dFdx(P), dFdy(P)); \
    if (NARROW_COUNT > 0) prepare_narrow_geometry(P, dFdx(P), dFdy(P), dFdx(Ngeom), dFdy(Ngeom))

// Irradiance from light i at P (normal incidence, unshadowed), with the direction L towards the light.
vec3 light_irradiance_unshadowed(int i, vec3 P, out vec3 L) {
    LightData light = frame.lights[i];
    int type = int(light.color.w);
    vec3 E = light.color.rgb;
    L = light_direction(i, P);
    if (type != 0) {
        vec3 d = light.position.xyz - P;
        E /= max(dot(d, d), 1e-12);
        if (type == 2) {
            float c = dot(-L, normalize(light.direction.xyz));
            float c_outer = light.direction.w, c_inner = light.params.x;
            E *= c_inner > c_outer ? smoothstep(c_outer, c_inner, c) : step(c_outer, c);
        }
    }
    return E;
}
vec3 light_irradiance(int i, vec3 P, out vec3 L) { return light_irradiance_unshadowed(i, P, L) * light_visibility[i]; }

// ---- Transmission through thin parts (issue 10) -------------------------------------------------
// Thickness along light i (mm): P's place in the light's depth map gives the surface nearest the
// light on the ray through P; its depth, taken back to the world by the inverse light matrix, is
// the entry point (Jimenez et al. 2010, "Real-time realistic skin translucency", thickness from
// the shadow map). Nearest-texel depth: bilinear depth would blend across silhouettes.
float light_thickness_mm(int i, vec3 P) {
    int slot = shadow_slot(i);
    LightData light = frame.lights[i];
    vec4 c = light.shadow_matrix * vec4(P, 1.0);
    c.xyz /= c.w;
    float z = textureLod(shadow_depth[slot], c.xy * 0.5 + 0.5, 0.0).r;
    if (!(z < c.z)) return 0.0;  // P itself is the nearest surface
    vec4 q = light.shadow_inverse * vec4(c.xy, z, 1.0);
    return length(P - q.xyz / q.w) * object.misc.x;
}

// T_c(d) / R_c from the CPU's table (linear between entries, 0 beyond the last: there T < 0.1 %
// of R). Dividing by the channel's total reflectance R_c = sum_k w_k makes the Gaussian chain,
// whose weights sum to R_c, return exactly T_c(d) E on a uniform slab.
vec3 transmittance_over_reflectance(float d_mm) {
    vec3 T = vec3(0.0);
    for (int c = 0; c < 3; ++c) {
        float step_mm = object.transmit_step[c];
        if (step_mm <= 0.0) continue;
        float t = d_mm / step_mm;
        if (t >= float(TRANSMIT_ENTRIES - 1)) continue;
        int j = int(t);
        T[c] = mix(object.transmit_table[j][c], object.transmit_table[j + 1][c], t - float(j));
    }
    return T;
}

// Light that enters the far face and leaves at P, per unit of the profile's reflectance: for each
// shadowed light with planned transmission, E_l cos(theta_b) (1 - s F(eta, cos theta_b)) T(d)/R.
// d is the thickness along the light, but at least the part's thickness along the inward normal
// t_n: through a slab the chord along L is t_n / cos >= t_n anyway, while a short chord through a
// thick body (light grazing it near the terminator) is light the surface blur already carries
// from the lit side; counted as transmission it would be counted twice (the default bust, forced
// on: RMS against brute 5.9 -> 21.5 % in red). The far face's normal is taken as -Ngeom
// (parallel faces: exact for a slab, and for the chords of a sphere by symmetry); a face towards
// the light (cos theta_b <= 0) gets nothing, so the lit side is not counted twice either.
vec3 transmitted_back_irradiance(vec3 P, vec3 Ngeom, float s, float normal_thickness_mm) {
    vec3 sum = vec3(0.0);
    for (int i = 0; i < LIGHT_COUNT; ++i) {
        if (shadow_slot(i) < 0 || object.transmit_lights[i] <= 0.0) continue;
        vec3 L;
        vec3 E = light_irradiance_unshadowed(i, P, L);
        float cb = -dot(Ngeom, L);
        if (cb <= 0.0) continue;
        sum += E * cb * (1.0 - s * fresnel_dielectric(object.material.z, cb)) *
               transmittance_over_reflectance(max(light_thickness_mm(i, P), normal_thickness_mm));
    }
    return sum;
}

// Irradiance that enters the medium: sum_l E_l cos(theta_l) (1 - s F(eta, cos theta_l)), plus
// uniform ambient times its hemispherical transmission. The specular layer keeps the rest.
vec3 transmitted_irradiance(vec3 P, vec3 N, vec3 Ngeom, float s) {
    vec3 sum = frame.ambient.rgb * (1.0 - s * object.material.w);
    for (int i = 0; i < LIGHT_COUNT; ++i) {
        vec3 L;
        vec3 E = light_irradiance(i, P, L);
        float c = dot(N, L);
        if (c > 0.0) sum += E * c * (1.0 - s * fresnel_dielectric(object.material.z, c));
    }
    return sum;
}

// The unblurred Gaussians' exitance at P, sum_k w_k (G_k * E)(P) (times the pre-scatter albedo
// outside): each light's irradiance entering the medium is smooth on their scale, its shadow is
// not, so each Gaussian sees the light through its own visibility (narrow_visibility); ambient is
// uniform.
vec3 narrow_exitance(vec3 P, vec3 N, vec3 Ngeom, float s) {
    vec3 ambient = frame.ambient.rgb * (1.0 - s * object.material.w);
    vec3 Ek[MAX_NARROW];
    float curvature[MAX_NARROW];  // exp(-v_k trace(S^T S) / 2), the same for every light
    for (int k = 0; k < NARROW_COUNT; ++k) {
        Ek[k] = ambient;
        float v = object.narrow_term[k].a * object.narrow_term[k].a;
        curvature[k] = exp(-0.5 * v * narrow_curvature2);
    }
    for (int i = 0; i < LIGHT_COUNT; ++i) {
        vec3 L;
        vec3 E = light_irradiance_unshadowed(i, P, L);
        float c = dot(N, L), g = light_cosine_gradient[i];
        // The light's cosine is clamped at its terminator, where it falls at g per mm: a Gaussian
        // of width sigma blurs the clamped ramp max(c, 0) into g sigma (u Phi(u) + phi(u)),
        // u = c / (g sigma), and puts Phi(u) of the light where a self-shadowing surface's shadow
        // edge lies (c = 0). So its edge-resolved visibility V_k is taken relative to that,
        // min(1, V_k / Phi(u)): 1 where the shadow edge is the terminator (the ramp already ends
        // there), V_k under a cast shadow (Phi(u) = 1). The Fresnel transmission is taken once,
        // at the widest Gaussian's blurred cosine (exact wherever c >> g sigma).
        float ramp[MAX_NARROW], share[MAX_NARROW];
        for (int k = 0; k < NARROW_COUNT; ++k) {
            if (k < NARROW_RAMP_FROM) {  // a ramp narrower than a pixel: the clamped cosine
                ramp[k] = max(c, 0.0);
                share[k] = narrow_light_visibility[i * MAX_NARROW + k];
                continue;
            }
            float sg = max(object.narrow_term[k].a * g, 1e-6), u = c / sg, pdf;
            float cdf = std_normal_cdf_pdf(u, pdf);
            ramp[k] = sg * (u * cdf + pdf);
            share[k] = min(1.0, narrow_light_visibility[i * MAX_NARROW + k] / max(cdf, 1e-3));
        }
        float widest = ramp[max(NARROW_COUNT - 1, 0)];
        if (!(widest > 0.0)) continue;
        vec3 Et = E * (1.0 - s * fresnel_dielectric(object.material.z, widest));
        for (int k = 0; k < NARROW_COUNT; ++k) Ek[k] += Et * (ramp[k] * share[k] * curvature[k]);
    }
    vec3 M = vec3(0.0);
    for (int k = 0; k < NARROW_COUNT; ++k) M += object.narrow_term[k].rgb * Ek[k];
    return M;
}

// Radiance of the diffuse exitance M leaving towards V: M times the exit factor L/M (1/sr),
// a table made on the CPU by sss::exit_radiance_factor (transport-tallied exit directions, or the
// diffusion formula (1 - F(eta, mu))/(pi (1 - F_dr)) for profiles without a table), read here by
// the same linear interpolation between bin centres. The specular scale s blends towards the
// Lambertian 1/pi (no boundary); both integrate to exactly M over the hemisphere.
vec3 diffuse_radiance(vec3 M, float cos_o, float s) {
    float t = clamp(cos_o, 0.0, 1.0) * float(EXIT_BINS) - 0.5;
    int i = clamp(int(floor(t)), 0, EXIT_BINS - 2);
    vec3 f = max(mix(object.exit_factor[i].rgb, object.exit_factor[i + 1].rgb, t - float(i)), vec3(0.0));
    return M * mix(vec3(1.0 / PI), f, s);
}

// GGX microfacet specular with the height-correlated Smith term and exact dielectric Fresnel.
vec3 specular_radiance(vec3 P, vec3 N, vec3 Ngeom, vec3 V, float s) {
    vec3 sum = vec3(0.0);
    if (SPECULAR == 0 || s <= 0.0) return sum;
    float a = max(object.material.x * object.material.x, 1e-4);
    float a2 = a * a;
    float NoV = max(dot(N, V), 1e-4);
    for (int i = 0; i < LIGHT_COUNT; ++i) {
        vec3 L;
        vec3 E = light_irradiance(i, P, L);
        float NoL = dot(N, L);
        if (NoL <= 0.0) continue;
        vec3 H = normalize(L + V);
        float NoH = max(dot(N, H), 0.0);
        float d = NoH * NoH * (a2 - 1.0) + 1.0;
        float D = a2 / (PI * d * d);
        float vis = 0.5 / (NoL * sqrt(NoV * NoV * (1.0 - a2) + a2) + NoV * sqrt(NoL * NoL * (1.0 - a2) + a2));
        float F = fresnel_dielectric(object.material.z, max(dot(V, H), 0.0));
        sum += E * NoL * D * vis * F * s;
    }
    return sum;
}

#endif
