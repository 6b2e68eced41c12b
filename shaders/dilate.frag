#version 450
#extension GL_GOOGLE_include_directive : require
// Pads the stretch map: an empty texel takes the nearest covered texel within a few rings, and
// texels far from every chart take the atlas' typical stretch (and no curvature), so no lookup
// divides by zero. A covered texel has a positive stretch along u (stretch.frag).
#include "post_common.glsl"

layout(location = 0) out vec4 out_color;
const int RADIUS = 8;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 size = textureSize(source_tex, 0);
    vec4 c = texelFetch(source_tex, p, 0);
    if (c.x > 0.0) { out_color = c; return; }
    for (int r = 1; r <= RADIUS; ++r) {
        float best = 1e9;
        vec4 found = vec4(0.0);
        for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx) {
                if (max(abs(dx), abs(dy)) != r) continue;
                ivec2 q = clamp(p + ivec2(dx, dy), ivec2(0), size - 1);
                vec4 v = texelFetch(source_tex, q, 0);
                float d = float(dx * dx + dy * dy);
                if (v.x > 0.0 && d < best) { best = d; found = v; }
            }
        if (best < 1e9) { out_color = found; return; }
    }
    out_color = vec4(pc.constant_stretch, 0.0, 0.0);
}
