#version 450
#extension GL_GOOGLE_include_directive : require
// The atlas unwrap of mesh_uv.vert, carrying each vertex's inward-normal thickness (mm).
#define WITH_THICKNESS
#include "mesh_uv.glsl"
