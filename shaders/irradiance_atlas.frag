#version 450
#extension GL_GOOGLE_include_directive : require
// Irradiance of a static mesh as a full-atlas pass (fullscreen.vert): each texel reads the baked
// surface (surface.frag, object space) instead of rasterising the mesh, so the cost follows the
// texel count and the lights, not the triangle count. Texels outside every chart fail the depth
// test against the bake's mask before this shader runs and keep the cleared (0, 0, 0, 0).
#include "texel_irradiance.glsl"

layout(early_fragment_tests) in;  // the depth mask decides before shading
layout(set = 0, binding = 8) uniform sampler2D surface_tex[5];  // render::kSurfaceAttachments
layout(location = 0) out vec4 out_irradiance;

void main() {
    ivec2 t = ivec2(gl_FragCoord.xy);
    mat3 m = mat3(object.model);
    vec3 P = (object.model * vec4(texelFetch(surface_tex[0], t, 0).xyz, 1.0)).xyz;
    vec3 n = mat3(object.normal_matrix) * texelFetch(surface_tex[1], t, 0).xyz;
    vec4 tangent = texelFetch(surface_tex[2], t, 0);
    vec3 fx = m * texelFetch(surface_tex[3], t, 0).xyz, fy = m * texelFetch(surface_tex[4], t, 0).xyz;
    // The texel centre, as the rasterised pass interpolates it; its derivatives are one texel, as there.
    vec2 uv = gl_FragCoord.xy / vec2(textureSize(surface_tex[0], 0));
    out_irradiance = texel_irradiance(P, n, vec4(m * tangent.xyz, tangent.w), uv, fx, fy, vec2(textureSize(surface_tex[0], 0)));
}
