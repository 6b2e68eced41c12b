// Orbit / pan / zoom of a scene::Camera and turning a light's direction, in pixels of mouse
// motion. The camera is edited in place (no yaw/pitch state), so an untouched camera stays
// bit-identical to the scene's and the viewer draws exactly what skin-capture draws.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "scene/scene.h"

namespace viewer {

constexpr float kRadiansPerPixel = 0.005f;

inline glm::vec3 rotate(glm::vec3 v, float angle, glm::vec3 axis) {
    return glm::vec3(glm::rotate(glm::mat4(1.0f), angle, glm::normalize(axis)) * glm::vec4(v, 0.0f));
}

// Left drag: turn the camera around its target, about its up vector and its right vector.
inline void orbit(scene::Camera& cam, float dx_px, float dy_px) {
    const glm::vec3 up = glm::normalize(cam.up);
    glm::vec3 offset = cam.position - cam.target;
    offset = rotate(offset, -dx_px * kRadiansPerPixel, up);
    const glm::vec3 right = glm::cross(-offset, up);
    if (glm::length(right) > 1e-6f) {
        const glm::vec3 tilted = rotate(offset, -dy_px * kRadiansPerPixel, right);
        // Stop 3 degrees short of the poles, where the view would flip.
        const float c = glm::dot(glm::normalize(tilted), up);
        if (std::abs(c) < std::cos(glm::radians(3.0f))) offset = tilted;
    }
    cam.position = cam.target + offset;
}

// World units per pixel at the target's distance.
inline float pixel_size(const scene::Camera& cam, float height_px) {
    if (cam.orthographic) return cam.ortho_height / height_px;
    return 2.0f * glm::length(cam.position - cam.target) * std::tan(glm::radians(cam.fov_y_deg) * 0.5f) / height_px;
}

// Middle drag (or shift + left): slide camera and target in the view plane.
inline void pan(scene::Camera& cam, float dx_px, float dy_px, float height_px) {
    const glm::vec3 forward = glm::normalize(cam.target - cam.position);
    const glm::vec3 right = glm::normalize(glm::cross(forward, cam.up));
    const glm::vec3 up = glm::cross(right, forward);
    const glm::vec3 d = (-dx_px * right + dy_px * up) * pixel_size(cam, height_px);
    cam.position += d;
    cam.target += d;
}

// Scroll: each notch moves 10 % closer (or narrows the orthographic view by 10 %).
inline void zoom(scene::Camera& cam, float notches) {
    const float f = std::pow(0.9f, notches);
    if (cam.orthographic) cam.ortho_height = std::max(cam.ortho_height * f, 1e-4f);
    else cam.position = cam.target + (cam.position - cam.target) * std::max(f, 1e-3f);
}

// Right drag (or ctrl + left): turn a light's direction about the camera's up and right axes,
// so the light follows the mouse as seen on screen.
inline glm::vec3 turn_light(glm::vec3 direction, const scene::Camera& cam, float dx_px, float dy_px) {
    const glm::vec3 forward = glm::normalize(cam.target - cam.position);
    const glm::vec3 right = glm::normalize(glm::cross(forward, cam.up));
    const glm::vec3 up = glm::cross(right, forward);
    direction = rotate(direction, dx_px * kRadiansPerPixel, up);
    direction = rotate(direction, dy_px * kRadiansPerPixel, right);
    return glm::normalize(direction);
}

}  // namespace viewer
