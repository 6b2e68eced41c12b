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
    vec2 mm_per_uv = pc.use_stretch_map != 0 ? texture(stretch_tex, uv).xy : pc.constant_stretch;
    vec2 step_uv = pc.direction / max(dot(mm_per_uv, pc.direction), 1e-6);
    if (CURVATURE) {
        // Geodesic curvature of this pass' lines, kappa = d ln s_b / d a_mm, by central differences
        // of the stretch map one texel either side along the first pass' axis a; the variance
        // widens by 1 + (v_k + v_{k-1}) kappa^2 (frame_plan.cpp), capped at 2 (chart borders).
        vec2 d = pc.curvature_axis / pc.target_size;
        float s_plus = dot(texture(stretch_tex, uv + d).xy, pc.direction);
        float s_minus = dot(texture(stretch_tex, uv - d).xy, pc.direction);
        float kappa = log(max(s_plus, 1e-6) / max(s_minus, 1e-6)) / (2.0 * max(dot(mm_per_uv, pc.curvature_axis) / dot(pc.target_size, pc.curvature_axis), 1e-9));
        step_uv *= sqrt(min(1.0 + pc.curvature_variance * kappa * kappa, 2.0));
    }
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
}
