// Radial diffusion profiles R(r) of one colour channel: classical dipole, Christensen-Burley
// normalized diffusion, Donner-Jensen multipole slabs and layer stacks (frequency space).
//
// Units: coefficients in 1/mm, lengths in mm, R(r) in 1/mm^2 (exitance per unit incident power),
// k (spatial frequency of the 2-D Fourier/Hankel transform) in rad/mm.
//
// [Kienle98] Kienle, Patterson et al., "Noninvasive determination of the optical properties of
// two-layered turbid media", Appl. Opt. 37, 1998 (diffusion in layers by Fourier transform).
// Citations: [Jensen01] Jensen, Marschner, Levoy, Hanrahan, SIGGRAPH 2001. [DJ05] Donner, Jensen,
// "Light Diffusion in Multi-Layered Translucent Materials", SIGGRAPH 2005. [CB15] Christensen,
// Burley, Pixar Tech Memo 15-04, 2015. [Chiang16] Chiang, Kutz, Burley, SIGGRAPH 2016 talk.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "sss/profile.h"

namespace sss {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Internal diffuse Fresnel reflectance of a medium of relative index eta = n_inside/n_outside
// (light inside hitting the boundary). eta >= 1: Groenhuis et al. 1983 polynomial as used by
// [Jensen01] (note F_dr(1) = 0.0016, the fit's residual). eta < 1: the exact hemispherical
// integral, because the Egan-Hilgeman polynomial exceeds 1 below eta ~ 0.3.
double internal_diffuse_fresnel(double eta);
// A = (1 + F_dr)/(1 - F_dr)   [Jensen01, eq. for the boundary condition]
double boundary_A(double eta);

// Throws sss::Error naming the parameter when a value is NaN/Inf/negative/out of range.
void validate_optical(double sigma_s_prime, double sigma_a, double eta, const std::string& where);

// ---- [Jensen01] classical dipole for a semi-infinite medium ----------------------------------
struct Dipole {
    Dipole(double sigma_s_prime, double sigma_a, double eta);
    double sigma_s_prime, sigma_a, eta;
    double sigma_t_prime, alpha_prime, sigma_tr, A, z_r, z_v;
    // R_d(r) = (alpha'/4pi) [ z_r (1 + s d_r) e^{-s d_r}/d_r^3 + z_v (1 + s d_v) e^{-s d_v}/d_v^3 ]
    double R(double r_mm) const;
    // 2-D Fourier transform of R: (alpha'/2)[e^{-z_r S} + e^{-z_v S}], S = sqrt(sigma_tr^2 + k^2).
    double hankel(double k) const;
    // Total diffuse reflectance, closed form [Jensen01]:
    //   R_d = (alpha'/2)(1 + e^{-(4/3) A sqrt(3(1-alpha'))}) e^{-sqrt(3(1-alpha'))}
    double total() const;
    double length_scale_min() const { return z_r; }
    double length_scale_max() const;
};

// ---- [CB15] normalized diffusion ---------------------------------------------------------------
//   R(r) = A (e^{-r/d} + e^{-r/(3d)}) / (8 pi d r),  d = l / s,  integral 2 pi r R dr = A.
// A: surface albedo, here obtained from the reduced single-scattering albedo alpha' by inverting
// [Chiang16]'s alpha = 1 - exp(A(-5.09406 + A(2.61188 - 4.31805 A))) (bisection); l = 1/sigma_t';
// s = 1.85 - A + 7|A - 0.8|^3 ([CB15] eq. 5, search-light configuration).
struct Burley {
    Burley(double sigma_s_prime, double sigma_a);
    double A, l, s, d;
    double R(double r_mm) const;
    double total() const { return A; }
};
double burley_albedo_from_single_scattering(double alpha);

// ---- [DJ05] multipole slab of thickness d ------------------------------------------------------
// Poles (mismatched boundaries, extrapolation distances z_b0 = 2 A_0 D at the top and z_bd = 2 A_d D
// at the bottom, D = 1/(3 sigma_t')):
//   z_r,i = 2i(d + z_b0 + z_bd) + z0,   z_v,i = z_r,i - 2(z0 + z_b0),   i = -inf..inf
//   R(r) = sum_i (alpha' w/4pi) [ z_r,i (1+s d_r,i) e^{-s d_r,i}/d_r,i^3 - z_v,i (...)/d_v,i^3 ]
//   T(r) = same with (d - z) in the numerators, d_.,i = sqrt(r^2 + (d - z_.,i)^2)
// Thin-slab regularisation (project choice, documented in docs/physics.md): the diffusion source
// sits at z0 = min(1/sigma_t', d/2). The uncollided beam (normal incidence) bounces between the two
// faces with the exact normal-incidence Fresnel reflectances F_t, F_b seen from inside, a = e^{-sigma_t' d}:
//   R_ball = a^2 F_b (1 - F_t) / (1 - F_t F_b a^2),   T_ball = a (1 - F_b) / (1 - F_t F_b a^2)
// (deltas at r = 0, k-independent in frequency space), and the diffusion part carries the rest,
// w = 1 - R_ball - T_ball. For d >> 1/sigma_t' this is [DJ05] unchanged; as d -> 0, R -> F_b(1-F_t)/(1-F_tF_b).
// thickness = kInfinity gives the dipole (a semi-infinite layer).
struct Slab {
    Slab(double sigma_s_prime, double sigma_a, double thickness_mm, double eta_top, double eta_bottom);
    double sigma_s_prime, sigma_a, d, eta_top, eta_bottom;
    double sigma_t_prime, alpha_prime, sigma_tr, zb0, zbd, z0, w, ballistic_R, ballistic_T;
    bool semi_infinite() const { return !(d < kInfinity); }
    // Real space, pole sums truncated adaptively (|term| < 1e-13 |sum|, at most max_pairs pairs);
    // diffuse parts only (the ballistic deltas at r = 0 are not included).
    double R(double r_mm, int max_pairs = 2000) const;
    double T(double r_mm, int max_pairs = 2000) const;
    // Frequency space, infinite pole sums in closed form (geometric series); both include ballistic.
    double R_hat(double k) const;
    double T_hat(double k) const;
    double total_R() const { return R_hat(0.0); }
    double total_T() const { return T_hat(0.0); }
};

// Ballistic (uncollided) part of a slab or stack at normal incidence, see Slab.
struct Ballistic {
    double R = 0, T = 0;
};
Ballistic ballistic_bounces(double optical_depth, double eta_top, double eta_bottom);

// ---- [DJ05] layer stack, combined in frequency space -------------------------------------------
struct Layer {
    std::string name;
    Rgb sigma_s_prime{0, 0, 0};  // 1/mm
    Rgb sigma_a{0, 0, 0};        // 1/mm
    double thickness_mm = kInfinity;
    double eta = 1.4;            // absolute index of the layer (outside the stack is air, n = 1)
};
struct LayerStack {
    std::vector<Layer> layers;   // top first; only the last layer may be semi-infinite
    std::string origin = "layers";
    void validate() const;       // throws sss::Error naming the offending field
};
inline constexpr size_t kMaxLayers = 100;  // layer-count cap (validate() says so by name)
// The stack in frequency space by the exact solution of the diffusion equation per k in the
// stratified medium ([Kienle98]-type boundary value problem, 2-D Fourier transform in r):
//   D_j phi'' = (sigma_a,j + D_j k^2) phi - source,   mu_j = sqrt(sigma_tr,j^2 + k^2),
// extrapolated Dirichlet boundaries phi = 0 at z = -z_b (top, z_b = 2 A(eta_top) D_top) and at
// d_total + z_bd (finite stacks), flux J = -D phi' continuous and phi/n^2 continuous at every
// interface (so index-matched layers of one medium are the uncut medium: the layer
// propagation composes exactly). One point source at reduced optical depth min(1, tau/2) of the
// stack, strength alpha'(z_s) w (w as for Slab, with the stack's total optical depth); R is the
// upward flux at z = 0, T the downward flux at the bottom, plus the ballistic deltas.
// A single layer gives exactly the Slab (multipole with infinitely many poles) / the dipole.
double stack_R_hat(const LayerStack& s, int channel, double k);
double stack_T_hat(const LayerStack& s, int channel, double k);
// Real-space reflectance profile at the given radii (diffuse part, no delta):
// R_ref(r) + H^{-1}[R_hat - ballistic - R_ref_hat](r), R_ref the half-space dipole of the
// source's layer with the stack's source depth and top boundary (equal to R for one medium).
std::vector<double> stack_R(const LayerStack& s, int channel, const std::vector<double>& radii_mm);
Rgb stack_total_R(const LayerStack& s);
Rgb stack_total_T(const LayerStack& s);
Rgb stack_ballistic_R(const LayerStack& s);
// Inverse 2-D Fourier transform of a radial function: f(r) = (1/2pi) int_0^inf F(k) J0(kr) k dk,
// composite Gauss-Legendre on [0, k_max], panels narrow enough for the largest radius.
std::vector<double> inverse_hankel(const std::function<double(double)>& F, const std::vector<double>& radii_mm,
                                   double k_scale);
// Bessel J0, Abramowitz & Stegun 9.4.1 / 9.4.3 (|error| < 1e-7).
double bessel_j0(double x);

// Three-layer skin preset (epidermis / upper dermis / bloody dermis, semi-infinite); see
// docs/physics.md for the provenance of every number (partly unverified, stated there).
LayerStack skin_three_layer_preset();
// Parses a layer file (JSON: {"layers": [{"name", "thickness_mm" | "semi_infinite": true, "eta",
// "sigma_a": [r,g,b], "sigma_s_prime": [r,g,b] | ("sigma_s": [..], "g": [..])}, ...]}).
LayerStack parse_layer_file_text(const std::string& text, const std::string& origin);
LayerStack load_layer_file(const std::string& path);
nlohmann::json layer_stack_to_json(const LayerStack& s);

}  // namespace sss
