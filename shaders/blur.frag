#version 450
#extension GL_GOOGLE_include_directive : require
// One 1-D pass of the Gaussian chain: a weighted sum of taps whose offsets, given in mm on the
// surface, become UV offsets through the stretch map (d'Eon et al. 2007, stretch correction).
// The texels are area-premultiplied, (E J, J) with J the texel's surface area (irradiance.frag),
// so every tap counts with the area it reads; the output is scaled by a power of the local
// stretch that makes a u/v pair weight each tap by its cell's area (frame_plan.cpp, area weights).
#include "post_common.glsl"

layout(constant_id = 0) const int TAP_COUNT = 1;  // fixed per pipeline so the loop unrolls
layout(constant_id = 1) const bool CROSS_SEAMS = false;  // the object's mesh has UV seams (plan)
layout(constant_id = 2) const bool CURVATURE = false;    // the pass widens by its lines' curvature (plan)

// Where a tap at uv really reads: across the nearest seam when it falls outside a chart there.
vec2 tap_position(vec2 p) {
    vec4 m = textureLod(seam_tex, p, 0.0);
    if (m.x == 0.0 && m.y == 0.0) return p;
    return vec2(m.x * p.x - m.y * p.y, m.y * p.x + m.x * p.y) + m.zw;
}

layout(location = 0) out vec4 out_color;

void main() {
    vec2 uv = gl_FragCoord.xy / pc.target_size;
    vec4 stretch = texture(stretch_tex, uv);
    vec2 mm_per_uv = pc.use_stretch_map != 0 ? stretch.xy : pc.constant_stretch;
    float s_axis = dot(mm_per_uv, pc.direction);  // mm per uv along this pass' axis
    vec2 step_uv = pc.direction / max(s_axis, 1e-6);
    // The profile is a function of 3-D distance; along a line of normal curvature kappa the chord
    // 2 rho sin(s / 2 rho) is shorter than the arc s, so over the surface the kernel is wider than
    // the profile: to first order in x = v kappa^2 its variance is v (1 + x / 2) (frame_plan.cpp),
    // and level k adds v_k (1 + x_k / 2) - v_{k-1} (1 + x_{k-1} / 2) = dv (1 + (v_k + v_{k-1}) kappa^2 / 2).
    float v0 = pc.chord_variance.x, v1 = pc.chord_variance.y;
    float kappa_n = dot(stretch.zw, pc.direction);  // signed (concave < 0): squared, not pow (undefined for x < 0)
    float widening = 1.0 + 0.5 * (v0 + v1) * kappa_n * kappa_n;
    if (CURVATURE) {
        // Geodesic curvature of this pass' lines, kappa = d ln s_b / d a_mm, by central differences
        // of the stretch map one texel either side along the first pass' axis a; the variance
        // widens by 1 + (v_k + v_{k-1}) kappa^2 (frame_plan.cpp), capped at 2 (chart borders).
        vec2 d = pc.curvature_axis / pc.target_size;
        float s_plus = dot(texture(stretch_tex, uv + d).xy, pc.direction);
        float s_minus = dot(texture(stretch_tex, uv - d).xy, pc.direction);
        float kappa = log(max(s_plus, 1e-6) / max(s_minus, 1e-6)) / (2.0 * max(dot(mm_per_uv, pc.curvature_axis) / dot(pc.target_size, pc.curvature_axis), 1e-9));
        widening += pc.curvature_variance * kappa * kappa;
    }
    // A level the camera pass looks up as a cubic B-spline leaves the lookup's variance, s^2 h^2/3
    // along this axis at stretch s, out of its blur; the taps are made for it at the typical
    // stretch (frame_plan.cpp, PlannedPass::lookup_scale), so elsewhere they are rescaled.
    step_uv *= sqrt(max(min(widening, 2.0) * pc.lookup_scale - s_axis * s_axis * pc.lookup_compensation, 0.05));
    vec4 sum = vec4(0.0);
    // Taps reaching no farther than the nearest seam read where they land (most texels).
    bool near_seam = CROSS_SEAMS && textureLod(seam_distance_tex, uv, 0.0).x <= length(step_uv) * pc.tap_reach_mm;
    for (int i = 0; i < TAP_COUNT; ++i) {
        vec2 p = uv + step_uv * kernel.taps[i].x;
        if (near_seam) p = tap_position(p);
        sum += kernel.taps[i].y * textureLod(source_tex, p, 0.0);
    }
    vec2 rel = max(mm_per_uv / pc.constant_stretch, vec2(1e-6));  // constant_stretch: the atlas' typical
    out_color = sum * (pow(rel.x, pc.area_exponent.x) * pow(rel.y, pc.area_exponent.y));
    if (CURVATURE) {
        // The kernel's weight: over a curved surface the integral of R(3-D distance) is about
        // N(v (kappa_u - kappa_v)^2), N(x) = 1 + x/8 + x^2/8 (1 on a sphere, more on a cylinder;
        // frame_plan.cpp), the blur's is 1: the second pass of level k multiplies the radiance
        // (not the area in alpha) by N_k / N_{k-1}.
        float d2 = (stretch.z - stretch.w) * (stretch.z - stretch.w);
        float x0 = min(v0 * d2, 0.75), x1 = min(v1 * d2, 0.75);  // N's maximum on the circle, 1.17
        out_color.rgb *= (1.0 + x1 / 8.0 + x1 * x1 / 8.0) / (1.0 + x0 / 8.0 + x0 * x0 / 8.0);
    }
}
