#version 450
// Unwraps the mesh into its UV atlas in object space (the baked surface of a static mesh):
// gl_Position = uv, depth 0, so the bake's depth attachment marks the texels a chart covers.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv;

layout(location = 0) out vec3 out_position;
layout(location = 1) out vec3 out_normal;
layout(location = 2) out vec4 out_tangent;

void main() {
    out_position = in_position;
    out_normal = in_normal;
    out_tangent = in_tangent;
    gl_Position = vec4(in_uv * 2.0 - 1.0, 0.0, 1.0);
}
