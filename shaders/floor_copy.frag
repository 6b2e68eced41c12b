#version 450
#extension GL_GOOGLE_include_directive : require
// Benchmark floor: the cheapest full-resolution pass over the irradiance texture.
#include "post_common.glsl"
layout(location = 0) out vec4 out_color;
void main() { out_color = texelFetch(source_tex, ivec2(gl_FragCoord.xy), 0); }
