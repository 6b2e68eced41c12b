// The GPU settings sss-bench sweeps, as data: a table of methods, each naming the knobs it is
// swept over, and a table of knobs (values, base value, how a value changes the renderer's
// options). A new method is one line in kGpuMethods (sweep.cpp).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "render/frame_plan.h"

namespace bench {

// What one GPU frame is rendered with.
struct GpuConfig {
    int gaussians = 0;  // profile reduced to this many Gaussians (sss::reduce_gaussians); 0 = all
    render::RenderOptions options;
};

struct GpuSetting {
    std::string method;                        // "texture", "off", ...
    std::string label;                         // "K=6 irr=plan budget=0.5% stretch=on"
    std::map<std::string, std::string> knobs;  // knob -> value
    GpuConfig config;
};

struct SweepScope {
    int max_gaussians = 1;  // largest profile of the scene's objects
    bool quick = false;     // the reduced sweep of the ctest test
};

// The settings of every method (in table order) that passes `methods` (empty: all), for a scene.
// Grid knobs are crossed with each other; every other knob is varied alone around the base
// setting (all knobs at their base values).
std::vector<GpuSetting> gpu_settings(const SweepScope& scope, const std::vector<std::string>& methods);

// Names of the GPU methods in the table.
std::vector<std::string> gpu_method_names();

}  // namespace bench
