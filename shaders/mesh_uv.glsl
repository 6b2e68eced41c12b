// Unwraps the mesh into its UV atlas: texture-space passes rasterise at gl_Position = uv
// (mesh_uv.vert; transmission.vert adds the per-vertex thickness with WITH_THICKNESS).
#include "common.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv;

layout(location = 0) out vec3 out_world;
layout(location = 1) out vec3 out_normal;
layout(location = 2) out vec4 out_tangent;
layout(location = 3) out vec2 out_uv;
#ifdef WITH_THICKNESS
layout(location = 4) in float in_thickness_mm;   // inward-normal thickness (src/scene/mesh_thickness.h)
layout(location = 4) out float out_thickness_mm;
#endif

void main() {
    out_world = (object.model * vec4(in_position, 1.0)).xyz;
    out_normal = mat3(object.normal_matrix) * in_normal;
    out_tangent = vec4(mat3(object.model) * in_tangent.xyz, in_tangent.w);
    out_uv = in_uv;
#ifdef WITH_THICKNESS
    out_thickness_mm = in_thickness_mm;
#endif
    gl_Position = vec4(in_uv * 2.0 - 1.0, 0.0, 1.0);
}
