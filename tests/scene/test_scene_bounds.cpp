// scene_bounds: the sphere the camera's automatic near/far planes and the shadow maps are fitted to
// must hold every object (a point outside it is outside the shadow map: lit whatever casts a
// shadow on it).
#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "scene/mesh_stats.h"
#include "scene/scene_loader.h"

using namespace scene;

namespace {

// The default scene's bust at the given world translations (no profile: bounds do not need one,
// and the stats then skip the thickness ray casts).
Scene busts_at(const std::vector<glm::vec3>& translations) {
    const Scene base = default_scene();
    Scene s = base;
    s.objects.clear();
    for (size_t i = 0; i < translations.size(); ++i) {
        Object o = base.objects[0];
        o.name = "bust" + std::to_string(i);
        o.material.profile = {};
        o.model = glm::translate(glm::mat4(1.0f), translations[i]) * o.model;
        s.objects.push_back(o);
    }
    return s;
}

// Largest |v - C| / R over every vertex of every object, in world space.
double farthest_vertex_over_radius(const Scene& s, const SceneBounds& b) {
    double worst = 0;
    for (const auto& o : s.objects)
        for (const auto& v : o.mesh.vertices) {
            const glm::vec3 w = glm::vec3(o.model * glm::vec4(v.position, 1.0f));
            worst = std::max(worst, double(glm::length(w - b.center)) / b.radius);
        }
    return worst;
}

}  // namespace

// Issue 9's crowd spans 20 m along the view: the nearest, middle and farthest busts' places
// (mm). Half the diagonal of the box around the objects' spheres over sqrt(3) (the old radius)
// was 5.8 m here, so the end busts lay ~10 m from the centre, outside the sphere and the shadow
// map.
TEST(SceneBounds, HoldEveryVertexOfARowOfObjects) {
    const Scene s = busts_at({{-171.0f, 0, -469.8f}, {83.2f, 0, -3575.1f}, {1395.1f, 0, -19951.3f}});
    const SceneBounds b = scene_bounds(compute_scene_stats(s));
    const double worst = farthest_vertex_over_radius(s, b);
    std::printf("row of 3 busts over 20 m: R = %.1f mm, farthest vertex at %.4f R\n", b.radius, worst);
    EXPECT_LE(worst, 1.0 + 1e-5);
    // Not oversized: no farther than the box around the objects' spheres reaches (its half diagonal).
    const auto stats = compute_scene_stats(s);
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& st : stats) lo = glm::min(lo, st.center - st.radius), hi = glm::max(hi, st.center + st.radius);
    EXPECT_LE(b.radius, 0.5f * glm::length(hi - lo) * (1 + 1e-6f));
}

TEST(SceneBounds, HoldEveryVertexOfObjectsAlongEachAxis) {
    for (const glm::vec3 axis : {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1), glm::vec3(0.6f, -0.8f, 0)}) {
        const Scene s = busts_at({-5000.0f * axis, {0, 0, 0}, 700.0f * axis});
        const SceneBounds b = scene_bounds(compute_scene_stats(s));
        EXPECT_LE(farthest_vertex_over_radius(s, b), 1.0 + 1e-5)
            << "axis " << axis.x << " " << axis.y << " " << axis.z;
    }
}

// One object: its own bounding sphere, unchanged (what every single-object scene, the goldens
// included, was rendered with).
TEST(SceneBounds, OneObjectIsItsOwnSphere) {
    const Scene s = busts_at({{30.0f, -20.0f, 10.0f}});
    const auto stats = compute_scene_stats(s);
    const SceneBounds b = scene_bounds(stats);
    const float tol = 1e-5f * stats[0].radius;  // float rounding of (c - r + c + r) / 2
    EXPECT_NEAR(b.radius, stats[0].radius, tol);
    EXPECT_NEAR(glm::length(b.center - stats[0].center), 0.0f, tol);
    EXPECT_LE(farthest_vertex_over_radius(s, b), 1.0 + 1e-5);
}

// The camera's automatic near and far planes hold the whole scene: every vertex lands at a clip
// depth in [0, 1]. A single bust 20 m away and 15 deg off the view axis (issue 9's crowd: alone,
// its farthest busts rendered nothing): its depth along the axis is 20 m cos 15 deg = 19.3 m,
// in front of a near plane put at its distance minus twice its radius (19.6 m).
TEST(SceneBounds, CameraPlanesHoldAnOffAxisObject) {
    for (const float bearing_deg : {0.0f, 15.0f, 40.0f}) {
        const float b = glm::radians(bearing_deg);
        Scene s = busts_at({{20000.0f * std::sin(b), 0, -20000.0f * std::cos(b)}});
        s.camera.position = {0, 0, 0}, s.camera.target = {0, 0, -1000}, s.camera.up = {0, 1, 0};
        s.camera.fov_y_deg = 30, s.camera.orthographic = false;
        const glm::mat4 vp = camera_view_proj(s.camera, scene_bounds(compute_scene_stats(s)), 1280, 720);
        double lo = 1e30, hi = -1e30;
        for (const auto& v : s.objects[0].mesh.vertices) {
            const glm::vec4 c = vp * s.objects[0].model * glm::vec4(v.position, 1.0f);
            lo = std::min(lo, double(c.z / c.w)), hi = std::max(hi, double(c.z / c.w));
        }
        EXPECT_GE(lo, 0.0) << "bearing " << bearing_deg << " deg: part of the object in front of the near plane";
        EXPECT_LE(hi, 1.0) << "bearing " << bearing_deg << " deg: part of the object behind the far plane";
    }
}
