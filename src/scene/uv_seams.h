// UV seams: where one surface is cut into two places of the atlas, light must still cross.
//
// A seam is a mesh edge whose two triangles meet at the same 3-D points but at different UVs
// (welded by position). Across each such edge the surface continues in the partner chart. The
// seam map tells a blur tap that lands in the gutter outside a chart, near a seam, where it
// really is: for each uncovered texel within `reach_uv` of a seam edge (the nearest one), the
// similarity p -> alpha p + beta (complex numbers: rotation, scale, translation) that takes this
// side's UV plane across the edge onto the partner chart, so that the edge's two copies coincide
// (alpha = e_B / e_A, beta = b0 - alpha a0 for the edge a0 -> a1 here and b0 -> b1 there). The
// map is applied to the tap's own position, not the texel's centre, so it is exact for any tap
// whose nearest seam edge is the one stored (d'Eon et al. 2007 name light across seams as the
// missing piece of texture-space diffusion; this is the "edge map with the partner across each
// seam" variant, with the partner given as a map rather than a texel).
//
// Pure CPU (no Vulkan); made once per mesh, since it depends on the UVs alone.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace scene {

// One side of a seam: the edge a0 -> a1 as this chart has it, the side its triangle lies on, and
// the map onto the partner chart (mirror_mismatch: the partner's triangle would land on this
// side's triangle, i.e. one chart is mirrored; such seams get no map).
struct SeamSide {
    glm::dvec2 a0{0}, a1{0};
    double inside_sign = 1;  // sign of cross(a1 - a0, q - a0) for points q inside this chart
    glm::dvec2 alpha{1, 0}, beta{0, 0};
    bool mirror_mismatch = false;
};

// Both sides of every seam edge of the mesh (two entries per edge).
std::vector<SeamSide> find_uv_seams(const Mesh& mesh);

struct SeamMap {
    int size = 0;
    // Per texel, row-major from v = 0: (alpha.x, alpha.y, beta.x, beta.y); all zero where no seam
    // applies (covered texels, texels farther than reach from any seam, mirrored seams, and maps
    // whose image of the texel's centre is not inside a chart: past a pole).
    std::vector<glm::vec4> texels;
    // Per texel: UV distance from its centre to the nearest seam edge (either side, covered or
    // not), capped at reach_uv: a blur whose taps reach less than this needs no seam lookup.
    std::vector<float> distance;
    int mapped_texels = 0;   // texels holding a map
    int mirrored_edges = 0;  // seam edges left without a map (one chart mirrored)
};

// The seam map at size x size texels: texel (x, y) holds UV ((x + 1/2) / size, (y + 1/2) / size).
// reach_uv bounds how far outside a chart (in UV units) a texel may be and still be mapped.
// `sides`: find_uv_seams(mesh) (ObjectStats keeps them).
SeamMap make_seam_map(const Mesh& mesh, const std::vector<SeamSide>& sides, int size, double reach_uv);

// Where a UV point outside a chart lies on the surface, by the map (identity where none applies).
glm::dvec2 across_seam(const SeamMap& map, glm::dvec2 uv);

}  // namespace scene
