// Diffuse exitance M(x_o) at a visible surface point: what each CPU reference method computes and
// what the real-time methods approximate. The frame (reference/frame.h) turns M into radiance with
// the GPU's own exit factor and adds the specular layer.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "reference/geometry.h"
#include "reference/shading.h"

namespace reference {

// Progress of long work: done in [0, 1] and a short label ("irradiance samples", "pixels").
using Progress = std::function<void(double done, const std::string& what)>;

class ExitanceEstimator {
public:
    virtual ~ExitanceEstimator() = default;
    // M(x_o) per unit area (the same units as the GPU's exitance: irradiance x reflectance), and
    // the standard error of the estimate (0 where the method is deterministic).
    virtual glm::vec3 exitance(const SurfaceHit& x_o, glm::vec3& standard_error) const = 0;
    // Sample counts, timings and settings for --json.
    virtual nlohmann::json stats() const = 0;
};

}  // namespace reference
