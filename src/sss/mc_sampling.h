// Sampling helpers of the random-walk photon tracers: the 1-D slab Monte Carlo (montecarlo.cpp)
// and the 3-D photon tracer of the CPU reference (src/reference/photon.cpp) draw their random
// numbers, free flights and scattering directions with the same code.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace sss::mc {

// splitmix64 step (Steele, Lea & Flood 2014): advances x and returns a well-mixed 64-bit value.
inline uint64_t splitmix64(uint64_t& x) {
    uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

// xoshiro256** (Blackman & Vigna 2018), one independent stream per (seed, stream) pair: the
// tracers give each fixed chunk of photons its own stream, so results do not depend on threads.
struct Xoshiro256 {
    uint64_t s[4];
    Xoshiro256(uint64_t seed, uint64_t stream) {
        uint64_t x = seed ^ (stream * 0xD1B54A32D192ED03ull);
        for (auto& v : s) v = splitmix64(x);
    }
    static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
    uint64_t next() {
        const uint64_t result = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = rotl(s[3], 45);
        return result;
    }
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }  // [0, 1)
    // Optical depth to the next collision: tau = -ln(1 - u), exponential with mean 1.
    double optical_depth() { return -std::log(1.0 - uniform()); }
};

// Henyey-Greenstein cosine sampling (inverse CDF); g = 0 gives the isotropic cos = 2u - 1.
inline double sample_hg(double g, double u) {
    if (std::abs(g) < 1e-4) return 2.0 * u - 1.0;
    const double t = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
    return std::clamp((1.0 + g * g - t * t) / (2.0 * g), -1.0, 1.0);
}

// Turns the unit direction (dx, dy, dz) by the polar cosine cos_t and the azimuth 2 pi u
// (the usual MCML rotation formulae, Wang, Jacques & Zheng 1995, eq. 3.25-3.26).
inline void scatter(double& dx, double& dy, double& dz, double cos_t, double u) {
    const double sin_t = std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
    const double phi = 2.0 * std::numbers::pi * u;
    const double cp = std::cos(phi), sp = std::sin(phi);
    if (std::abs(dz) > 0.99999) {
        const double s = dz > 0 ? 1.0 : -1.0;
        dx = sin_t * cp;
        dy = sin_t * sp;
        dz = s * cos_t;
        return;
    }
    const double q = std::sqrt(1.0 - dz * dz);
    const double nx = sin_t * (dx * dz * cp - dy * sp) / q + dx * cos_t;
    const double ny = sin_t * (dy * dz * cp + dx * sp) / q + dy * cos_t;
    const double nz = -sin_t * cp * q + dz * cos_t;
    const double n = 1.0 / std::sqrt(nx * nx + ny * ny + nz * nz);
    dx = nx * n;
    dy = ny * n;
    dz = nz * n;
}

// Implicit capture with Russian roulette (the weight rule both tracers use): after a collision the
// weight is multiplied by the single-scattering albedo; below 0.01 (of the starting weight 1) a
// photon survives with probability 0.1 and weight x 10, which keeps the estimate unbiased.
// Returns false when the photon is terminated.
inline bool capture_and_roulette(double& w, double albedo, Xoshiro256& rng) {
    w *= albedo;
    if (w >= 0.01) return true;
    if (rng.uniform() < 0.1) {
        w *= 10.0;
        return true;
    }
    return false;
}

}  // namespace sss::mc
