#version 450
// The baked surface atlas (render::surface_name): per texel, what the rasterised irradiance pass
// interpolates, in object space, and the position's step to the next texel along u and v (its
// screen derivatives, exact for the affine interpolation within a triangle). The irradiance pass
// applies the model and normal matrices, which are linear, so interpolating before or after them
// gives the same values.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;

layout(location = 0) out vec4 out_position;  // w = 1: a chart covers this texel
layout(location = 1) out vec4 out_normal;
layout(location = 2) out vec4 out_tangent;
layout(location = 3) out vec4 out_dpdx;
layout(location = 4) out vec4 out_dpdy;

void main() {
    out_position = vec4(in_position, 1.0);
    out_normal = vec4(in_normal, 0.0);
    out_tangent = in_tangent;
    out_dpdx = vec4(dFdx(in_position), 0.0);
    out_dpdy = vec4(dFdy(in_position), 0.0);
}
