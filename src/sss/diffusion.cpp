#include "sss/diffusion.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <tbb/parallel_for.h>

#include "sss/fresnel.h"
#include "sss/input_file.h"
#include "sss/media.h"

namespace sss {

namespace {
constexpr double kPi = std::numbers::pi;

std::string num(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}

// Flux through the plane z = 0 of a unit isotropic point source at signed depth z in an infinite
// medium with effective transport coefficient s, per unit area (diffusion approximation):
//   phi(r) = (1/4pi) z (1 + s d) e^{-s d} / d^3,   d = sqrt(r^2 + z^2)        [Jensen01, eq. 4 term]
// Its 2-D integral is sgn(z) e^{-s|z|} / 2 and its 2-D Fourier transform sgn(z) e^{-|z| S} / 2.
inline double point_flux(double z, double r, double s) {
    if (z == 0.0) return 0.0;
    const double d = std::sqrt(r * r + z * z);
    return z * (1.0 + s * d) * std::exp(-s * d) / (d * d * d) / (4.0 * kPi);
}

// P(a) = sum_{i>=1} e^{-2 i L S} * 2 sinh(a S) / 2 = sinh(a S) / (e^{2 L S} - 1)   (geometric series
// of the multipole's image pairs, [DJ05] poles summed to infinity in frequency space); a < 2L.
inline double image_sum(double a, double L, double S) {
    const double x = 2.0 * L * S;
    if (x == 0.0) return a / (2.0 * L);  // limit S -> 0
    if (x < 50.0) return std::sinh(a * S) / std::expm1(x);
    return 0.5 * (std::exp((a - 2.0 * L) * S) - std::exp(-(a + 2.0 * L) * S)) / (-std::expm1(-x));
}
}  // namespace

double internal_diffuse_fresnel(double eta) {
    if (eta >= 1.0) return diffuse_fresnel_reflectance_fit(eta);  // Groenhuis 1983 / [Jensen01]
    // Inside a medium of relative index eta < 1, light meets a denser outside (relative index
    // 1/eta): the exact cosine-weighted hemispherical average of the Fresnel reflectance.
    return diffuse_fresnel_reflectance_exact(1.0 / eta);
}

double boundary_A(double eta) {
    const double F = internal_diffuse_fresnel(eta);
    return (1.0 + F) / (1.0 - F);
}

void validate_optical(double sps, double sa, double eta, const std::string& where) {
    const std::string p = where.empty() ? "" : where + ": ";
    if (!std::isfinite(sps) || sps < 0) throw Error(p + "sigma_s_prime must be finite and non-negative, got " + num(sps));
    if (!std::isfinite(sa) || sa < 0) throw Error(p + "sigma_a must be finite and non-negative, got " + num(sa));
    if (!(sps + sa > 0)) throw Error(p + "sigma_t' = sigma_s' + sigma_a must be positive");
    if (!std::isfinite(eta) || eta <= 0) throw Error(p + "eta must be finite and positive, got " + num(eta));
    const double F = internal_diffuse_fresnel(eta);
    if (!(F >= 0.0 && F < 1.0)) throw Error(p + "eta = " + num(eta) + " gives a diffuse Fresnel reflectance outside [0, 1)");
}

// ---------------------------------------------------------------------------------------------
Dipole::Dipole(double sps, double sa, double eta_) : sigma_s_prime(sps), sigma_a(sa), eta(eta_) {
    validate_optical(sps, sa, eta_, "dipole");
    sigma_t_prime = sps + sa;                         // sigma_t' = sigma_s' + sigma_a
    alpha_prime = sps / sigma_t_prime;                // alpha' = sigma_s'/sigma_t'
    sigma_tr = std::sqrt(3.0 * sa * sigma_t_prime);   // sigma_tr = sqrt(3 sigma_a sigma_t')
    A = boundary_A(eta_);                             // A = (1 + F_dr)/(1 - F_dr)
    z_r = 1.0 / sigma_t_prime;                        // real source one reduced mfp deep
    z_v = z_r * (1.0 + 4.0 * A / 3.0);                // virtual source z_v = z_r + 4AD
}

double Dipole::R(double r) const {
    // [Jensen01]: the bracket is a SUM of the two source terms, not squared (the lecture notes'
    // transcription error); this form integrates exactly to total() (tested).
    return alpha_prime * (point_flux(z_r, r, sigma_tr) + point_flux(z_v, r, sigma_tr));
}

double Dipole::hankel(double k) const {
    const double S = std::sqrt(sigma_tr * sigma_tr + k * k);
    return 0.5 * alpha_prime * (std::exp(-z_r * S) + std::exp(-z_v * S));
}

double Dipole::total() const {
    const double s = std::sqrt(3.0 * (1.0 - alpha_prime));
    return 0.5 * alpha_prime * (1.0 + std::exp(-(4.0 / 3.0) * A * s)) * std::exp(-s);
}

double Dipole::length_scale_max() const {
    if (sigma_tr > 0) return std::min(z_v + 50.0 / sigma_tr, 1e7 * z_v);
    return 1e7 * z_v;
}

// ---------------------------------------------------------------------------------------------
double burley_albedo_from_single_scattering(double alpha) {
    // Invert alpha(A) = 1 - exp(A(-5.09406 + A(2.61188 - 4.31805 A))) [Chiang16] by bisection.
    auto f = [](double A) { return 1.0 - std::exp(A * (-5.09406 + A * (2.61188 - 4.31805 * A))); };
    if (!(alpha > 0)) return 0.0;
    if (alpha >= f(1.0)) return 1.0;
    double lo = 0, hi = 1;
    for (int i = 0; i < 80; ++i) {
        const double mid = 0.5 * (lo + hi);
        (f(mid) < alpha ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

Burley::Burley(double sps, double sa) {
    validate_optical(sps, sa, 1.0, "burley");
    const double st = sps + sa;
    A = burley_albedo_from_single_scattering(sps / st);
    l = 1.0 / st;                                          // mean free path (reduced)
    s = 1.85 - A + 7.0 * std::pow(std::abs(A - 0.8), 3.0);  // [CB15] eq. 5
    d = l / s;
}

double Burley::R(double r) const {
    if (A == 0.0) return 0.0;
    r = std::max(r, 1e-300);
    return A * (std::exp(-r / d) + std::exp(-r / (3.0 * d))) / (8.0 * kPi * d * r);  // [CB15] eq. 2
}

// ---------------------------------------------------------------------------------------------
Ballistic ballistic_bounces(double tau, double eta_t, double eta_b) {
    Ballistic out;
    if (!(tau < kInfinity)) return out;  // semi-infinite: the uncollided beam never returns
    // Exact Fresnel at normal incidence, seen from inside (relative index 1/eta).
    const double Ft = fresnel_dielectric(1.0 / eta_t, 1.0), Fb = fresnel_dielectric(1.0 / eta_b, 1.0);
    const double a = std::exp(-tau), den = 1.0 - Ft * Fb * a * a;  // geometric series of round trips
    out.R = a * a * Fb * (1.0 - Ft) / den;
    out.T = a * (1.0 - Fb) / den;
    return out;
}

Slab::Slab(double sps, double sa, double thickness, double eta_t, double eta_b)
    : sigma_s_prime(sps), sigma_a(sa), d(thickness), eta_top(eta_t), eta_bottom(eta_b) {
    validate_optical(sps, sa, eta_t, "slab");
    if (std::isnan(thickness) || thickness <= 0) throw Error("slab: thickness must be positive, got " + num(thickness));
    if (!semi_infinite()) validate_optical(sps, sa, eta_b, "slab bottom");
    sigma_t_prime = sps + sa;
    alpha_prime = sps / sigma_t_prime;
    sigma_tr = std::sqrt(3.0 * sa * sigma_t_prime);
    const double D = 1.0 / (3.0 * sigma_t_prime);      // diffusion coefficient
    zb0 = 2.0 * boundary_A(eta_t) * D;                  // extrapolation distance z_b = 2AD [DJ05]
    zbd = semi_infinite() ? 0.0 : 2.0 * boundary_A(eta_b) * D;
    const double l = 1.0 / sigma_t_prime;
    z0 = semi_infinite() ? l : std::min(l, 0.5 * d);     // thin-slab regularisation (see header)
    const Ballistic bb = ballistic_bounces(semi_infinite() ? kInfinity : sigma_t_prime * d, eta_t, eta_b);
    ballistic_R = bb.R;
    ballistic_T = bb.T;
    w = 1.0 - bb.R - bb.T;                              // interacting fraction
}

double Slab::R(double r, int max_pairs) const {
    const double pref = alpha_prime * w;
    if (pref == 0.0) return 0.0;
    // i = 0: z_r,0 = z0, z_v,0 = -(z0 + 2 z_b0): R = phi(z_r) - phi(z_v) with phi odd in z.
    double sum = point_flux(z0, r, sigma_tr) - point_flux(-(z0 + 2.0 * zb0), r, sigma_tr);
    if (semi_infinite()) return pref * sum;
    const double L = d + zb0 + zbd;
    for (int i = 1; i <= max_pairs; ++i) {
        double term = 0;
        for (int sgn : {1, -1}) {
            const double zr = 2.0 * sgn * i * L + z0;
            const double zv = zr - 2.0 * (z0 + zb0);
            term += point_flux(zr, r, sigma_tr) - point_flux(zv, r, sigma_tr);
        }
        sum += term;
        if (std::abs(term) <= 1e-13 * std::abs(sum)) break;
    }
    return pref * sum;
}

double Slab::T(double r, int max_pairs) const {
    if (semi_infinite()) return 0.0;
    const double pref = alpha_prime * w;
    if (pref == 0.0) return 0.0;
    const double L = d + zb0 + zbd;
    double sum = 0;
    for (int i = 0; i <= max_pairs; ++i) {
        double term = 0;
        for (int sgn : {1, -1}) {
            if (i == 0 && sgn < 0) continue;
            const double zr = 2.0 * sgn * i * L + z0;
            const double zv = zr - 2.0 * (z0 + zb0);
            term += point_flux(d - zr, r, sigma_tr) - point_flux(d - zv, r, sigma_tr);
        }
        sum += term;
        if (i > 0 && std::abs(term) <= 1e-13 * std::abs(sum)) break;
    }
    return pref * sum;
}

double Slab::R_hat(double k) const {
    const double S = std::sqrt(sigma_tr * sigma_tr + k * k);
    const double pref = alpha_prime * w;
    const double a1 = z0, a2 = z0 + 2.0 * zb0;
    double v = 0.5 * (std::exp(-a1 * S) + std::exp(-a2 * S));  // i = 0 pair
    if (!semi_infinite()) {
        const double L = d + zb0 + zbd;
        v -= image_sum(a1, L, S) + image_sum(a2, L, S);       // i != 0 pairs, summed to infinity
    }
    return pref * v + ballistic_R;
}

double Slab::T_hat(double k) const {
    if (semi_infinite()) return 0.0;
    const double S = std::sqrt(sigma_tr * sigma_tr + k * k);
    const double pref = alpha_prime * w;
    const double L = d + zb0 + zbd;
    const double b1 = d - z0, b2 = d + z0 + 2.0 * zb0;       // b1 > 0 since z0 <= d/2
    double v = 0.5 * (std::exp(-b1 * S) - std::exp(-b2 * S));
    v += image_sum(b2, L, S) - image_sum(b1, L, S);
    return pref * v + ballistic_T;
}

// ---------------------------------------------------------------------------------------------
void LayerStack::validate() const {
    if (layers.empty()) throw Error(origin + ": layers: expected at least one layer");
    if (layers.size() > kMaxLayers)
        throw Error(origin + ": layers: at most " + std::to_string(kMaxLayers) + " layers, got " + std::to_string(layers.size()));
    for (size_t j = 0; j < layers.size(); ++j) {
        const Layer& L = layers[j];
        const std::string f = origin + ": layers[" + std::to_string(j) + "]";
        check_coefficients(L.sigma_s_prime, f + ".sigma_s_prime");
        check_coefficients(L.sigma_a, f + ".sigma_a");
        for (int c = 0; c < 3; ++c)
            if (!(L.sigma_s_prime[c] + L.sigma_a[c] > 0))
                throw Error(f + ": sigma_t' must be positive in every channel (channel " + std::to_string(c) + ")");
        if (std::isnan(L.thickness_mm) || L.thickness_mm <= 0)
            throw Error(f + ".thickness_mm: must be positive, got " + num(L.thickness_mm));
        if (!(L.thickness_mm < kInfinity) && j + 1 != layers.size())
            throw Error(f + ".thickness_mm: only the last layer may be semi-infinite");
        if (!std::isfinite(L.eta) || L.eta <= 0) throw Error(f + ".eta: must be finite and positive, got " + num(L.eta));
    }
}

namespace {
// The stack of one channel for the frequency-space solver (see diffusion.h, stack_R_hat).
struct StackSolver {
    struct L {
        double D, sigma_tr, alpha, t, n;  // diffusion coefficient (mm), sigma_tr (1/mm), alpha', thickness (mm), index
    };
    std::vector<L> layers;
    L top{};                              // medium of the top extrapolation segment (averaged, see below)
    double zb_top = 0, zb_bottom = 0;     // extrapolation distances, mm
    bool finite = false;
    size_t js = 0;                        // layer of the source
    double zs_in_layer = 0;               // its depth below the top of that layer, mm
    double zs = 0;                        // its depth below the surface, mm
    double strength = 0;                  // alpha'(z_s) w
    Ballistic ballistic;

    StackSolver(const LayerStack& s, int c) {
        s.validate();
        const size_t n = s.layers.size();
        double tau = 0;
        for (const Layer& Ls : s.layers) {
            const double st = Ls.sigma_s_prime[c] + Ls.sigma_a[c];
            layers.push_back({1.0 / (3.0 * st), std::sqrt(3.0 * Ls.sigma_a[c] * st), Ls.sigma_s_prime[c] / st, Ls.thickness_mm, Ls.eta});
            tau += st * Ls.thickness_mm;  // reduced optical depth (infinite for a semi-infinite stack)
        }
        finite = s.layers.back().thickness_mm < kInfinity;
        if (finite) zb_bottom = 2.0 * boundary_A(s.layers[n - 1].eta) * layers[n - 1].D;
        ballistic = ballistic_bounces(tau, s.layers[0].eta, s.layers[n - 1].eta);
        // Source at reduced optical depth tau_s = min(1, tau/2) (one reduced mfp, as the dipole's
        // z_r). Its strength alpha' and the medium of the top extrapolation segment (D, sigma_tr^2)
        // are averages over that first tau_s, weighted by optical depth: exact for one medium
        // (the dipole / Slab), continuous in every thickness, and a vanishing top film changes
        // nothing (the boundary then takes the medium below).
        const double tau_s = std::min(1.0, 0.5 * tau);
        double left = tau_s, depth = 0, alpha_sum = 0, D_sum = 0, tr2_sum = 0;
        for (size_t j = 0; j < n; ++j) {
            const double st = s.layers[j].sigma_s_prime[c] + s.layers[j].sigma_a[c];
            const double tj = st * s.layers[j].thickness_mm;
            const double used = std::min(left, tj);
            alpha_sum += layers[j].alpha * used;
            D_sum += layers[j].D * used;
            tr2_sum += layers[j].sigma_tr * layers[j].sigma_tr * used;
            if (left <= tj || j + 1 == n) {
                js = j;
                zs_in_layer = left / st;
                zs = depth + zs_in_layer;
                break;
            }
            left -= tj;
            depth += s.layers[j].thickness_mm;
        }
        top = {D_sum / tau_s, std::sqrt(tr2_sum / tau_s), alpha_sum / tau_s, 0.0, s.layers[0].eta};
        zb_top = 2.0 * boundary_A(s.layers[0].eta) * top.D;  // z_b = 2 A D, top vs air
        strength = top.alpha * (1.0 - ballistic.R - ballistic.T);
    }

    // A segment of thickness t of layer L: g = D mu tanh(mu t), h = tanh(mu t)/(D mu) (-> t/D as
    // mu t -> 0), sech(mu t). The admittance Y = J/phi at the far end maps to the near end as
    // Y' = (g + Y)/(1 + Y h) (Y = inf: Dirichlet, Y' = 1/h), and phi_far/phi_near = sech/(1 + Y h).
    struct Seg {
        double g, h, sech;
    };
    static Seg segment(const L& l, double mu, double t) {
        const double x = mu * t;
        if (x < 1e-8) return {l.D * mu * x, t / l.D, 1.0};
        const double th = std::tanh(x), e = std::exp(-x);
        return {l.D * mu * th, th / (l.D * mu), 2.0 * e / (1.0 + e * e)};
    }
    static double map_Y(const Seg& s, double Y) { return std::isinf(Y) ? 1.0 / s.h : (s.g + Y) / (1.0 + Y * s.h); }
    static double phi_ratio(const Seg& s, double Y) { return std::isinf(Y) ? 0.0 : s.sech / (1.0 + Y * s.h); }

    // (R_hat, T_hat) at spatial frequency k, rad/mm, diffuse and ballistic parts.
    std::pair<double, double> solve(double k) const {
        const size_t n = layers.size();
        std::vector<double> mu(n);
        for (size_t j = 0; j < n; ++j) mu[j] = std::sqrt(layers[j].sigma_tr * layers[j].sigma_tr + k * k);
        // Upward admittance (upward flux / phi) from the extrapolated top down to the source;
        // phi ratios phi(top)/phi(bottom) of every segment give phi(0)/phi(z_s).
        const double mu_top = std::sqrt(top.sigma_tr * top.sigma_tr + k * k);
        double Yu = map_Y(segment(top, mu_top, zb_top), kInfinity);  // at z = 0
        const double Y0 = Yu;
        double phi0_over_phis = 1.0;
        for (size_t j = 0; j <= js; ++j) {
            if (j > 0) Yu *= (layers[j - 1].n * layers[j - 1].n) / (layers[j].n * layers[j].n);  // phi/n^2 continuous
            const double t = j == js ? zs_in_layer : layers[j].t;
            const Seg sg = segment(layers[j], mu[j], t);
            phi0_over_phis *= phi_ratio(sg, Yu);
            Yu = map_Y(sg, Yu);
            if (j > 0) phi0_over_phis *= (layers[j - 1].n * layers[j - 1].n) / (layers[j].n * layers[j].n);
        }
        // Downward admittance from the bottom up to the source.
        double Yd;
        double phid_over_phis = 0.0, Ybottom = 0.0;
        if (!finite) {
            Yd = layers[n - 1].D * mu[n - 1];  // decaying solution of the semi-infinite layer
            for (size_t j = n - 1; j > js; --j) {  // up through the layers below the source's
                const Seg sg = segment(layers[j], mu[j], layers[j].t);
                if (j != n - 1) Yd = map_Y(sg, Yd);
                Yd *= (layers[j].n * layers[j].n) / (layers[j - 1].n * layers[j - 1].n);
            }
            if (js != n - 1) Yd = map_Y(segment(layers[js], mu[js], layers[js].t - zs_in_layer), Yd);
        } else {
            Yd = map_Y(segment(layers[n - 1], mu[n - 1], zb_bottom), kInfinity);  // at the bottom face
            Ybottom = Yd;
            double ratio = 1.0;  // phi(bottom)/phi(z_s), accumulated upwards as a product
            for (size_t j = n - 1; j > js; --j) {
                const Seg sg = segment(layers[j], mu[j], layers[j].t);
                ratio *= phi_ratio(sg, Yd);
                Yd = map_Y(sg, Yd);
                const double f = (layers[j].n * layers[j].n) / (layers[j - 1].n * layers[j - 1].n);
                Yd *= f;
                ratio *= f;
            }
            const Seg sg = segment(layers[js], mu[js], layers[js].t - zs_in_layer);
            ratio *= phi_ratio(sg, Yd);
            Yd = map_Y(sg, Yd);
            phid_over_phis = ratio;
        }
        const double phis = strength / (Yu + Yd);  // flux jump at the source: J_up + J_down = S
        const double R = Y0 * phis * phi0_over_phis + ballistic.R;
        const double T = finite ? Ybottom * phis * phid_over_phis + ballistic.T : 0.0;
        return {R, T};
    }
};
}  // namespace

double stack_R_hat(const LayerStack& s, int c, double k) { return StackSolver(s, c).solve(k).first; }
double stack_T_hat(const LayerStack& s, int c, double k) { return StackSolver(s, c).solve(k).second; }

Rgb stack_total_R(const LayerStack& s) {
    Rgb out{};
    for (int c = 0; c < 3; ++c) out[c] = stack_R_hat(s, c, 0.0);
    return out;
}
Rgb stack_total_T(const LayerStack& s) {
    Rgb out{};
    for (int c = 0; c < 3; ++c) out[c] = stack_T_hat(s, c, 0.0);
    return out;
}
Rgb stack_ballistic_R(const LayerStack& s) {
    Rgb out{};
    for (int c = 0; c < 3; ++c) out[c] = StackSolver(s, c).ballistic.R;
    return out;
}

double bessel_j0(double x) {
    x = std::abs(x);
    if (x <= 3.0) {  // A&S 9.4.1
        const double y = (x / 3.0) * (x / 3.0);
        return 1.0 + y * (-2.2499997 + y * (1.2656208 + y * (-0.3163866 + y * (0.0444479 + y * (-0.0039444 + y * 0.0002100)))));
    }
    const double y = 3.0 / x;  // A&S 9.4.3
    const double f0 = 0.79788456 + y * (-0.00000077 + y * (-0.00552740 + y * (-0.00009512 + y * (0.00137237 + y * (-0.00072805 + y * 0.00014476)))));
    const double t0 = x - 0.78539816 + y * (-0.04166397 + y * (-0.00003954 + y * (0.00262573 + y * (-0.00054125 + y * (-0.00029333 + y * 0.00013558)))));
    return f0 * std::cos(t0) / std::sqrt(x);
}

std::vector<double> inverse_hankel(const std::function<double(double)>& F, const std::vector<double>& radii,
                                   double k_scale) {
    // f(r) = (1/2pi) int_0^inf F(k) J0(k r) k dk. Find k_max where |F| k has fallen below 1e-14 of
    // its maximum (F decays at least like e^{-z k} for the shallowest source depth z).
    double peak = 0, k_max = 0;
    int quiet = 0;
    for (int j = 0; j < 200; ++j) {
        const double k = k_scale * 1e-3 * std::pow(2.0, 0.25 * j);
        const double v = std::abs(F(k)) * k;
        if (!std::isfinite(v)) throw Error("inverse_hankel: non-finite spectrum at k = " + num(k));
        peak = std::max(peak, v);
        if (v > 1e-14 * peak) {
            k_max = k;
            quiet = 0;
        } else if (++quiet > 8) break;
    }
    std::vector<double> out(radii.size(), 0.0);
    if (peak == 0 || k_max == 0) return out;
    k_max *= 1.2;
    double r_max = 0;
    for (double r : radii) r_max = std::max(r_max, r);
    // Panels: at most ~2 rad of J0 phase per 8-point panel at the largest radius, at least 64 over
    // the spectrum; capped at 40000 panels (accuracy at very large radii then degrades, bounded).
    double h = std::min(r_max > 0 ? 2.0 / r_max : k_max, k_max / 64.0);
    size_t panels = size_t(std::ceil(k_max / h));
    if (panels > 40000) {
        panels = 40000;
        h = k_max / panels;
    }
    static const double gx[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
    static const double gw[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
    std::vector<double> kk, wk;
    kk.reserve(panels * 8);
    wk.reserve(panels * 8);
    for (size_t p = 0; p < panels; ++p) {
        const double mid = (p + 0.5) * h, half = 0.5 * h;
        for (int i = 0; i < 4; ++i)
            for (double s : {-1.0, 1.0}) {
                const double k = mid + s * half * gx[i];
                kk.push_back(k);
                wk.push_back(gw[i] * half * F(k) * k / (2.0 * kPi));
            }
    }
    tbb::parallel_for(size_t(0), radii.size(), [&](size_t i) {
        double acc = 0;
        const double r = radii[i];
        for (size_t j = 0; j < kk.size(); ++j) acc += wk[j] * bessel_j0(kk[j] * r);
        out[i] = acc;
    });
    return out;
}

std::vector<double> stack_R(const LayerStack& s, int c, const std::vector<double>& radii) {
    const StackSolver sol(s, c);
    // Reference: the half-space dipole of the source's layer with the stack's source depth and top
    // extrapolation distance, in real space (point_flux pair) and frequency space (closed form).
    const double str = sol.top.sigma_tr, za = sol.zs, zb = sol.zs + 2.0 * sol.zb_top;
    std::vector<double> out(radii.size());
    for (size_t i = 0; i < radii.size(); ++i) out[i] = sol.strength * (point_flux(za, radii[i], str) + point_flux(zb, radii[i], str));
    auto delta = [&](double k) {
        const double S = std::sqrt(str * str + k * k);
        return sol.solve(k).first - sol.ballistic.R - 0.5 * sol.strength * (std::exp(-za * S) + std::exp(-zb * S));
    };
    // Is the stack one medium (then the reference is exact and the transform is skipped)?
    if (std::abs(delta(0.0)) + std::abs(delta(1.0 / sol.zs)) <= 1e-14 * sol.strength) return out;
    double kscale = 0;
    for (const auto& L : s.layers) kscale = std::max(kscale, L.sigma_s_prime[c] + L.sigma_a[c]);
    const std::vector<double> add = inverse_hankel(delta, radii, kscale);
    for (size_t i = 0; i < radii.size(); ++i) out[i] += add[i];
    return out;
}

// ---------------------------------------------------------------------------------------------
LayerStack skin_three_layer_preset() {
    // Coefficients: a third-party shader comment attributes them to [DJ05]; NOT verified against the
    // paper (see docs/physics.md). Interpreted as sigma_a and reduced sigma_s' in 1/mm.
    // Thicknesses: project choice from typical anatomy (epidermis ~0.1 mm, papillary/upper dermis
    // ~0.2 mm, then a semi-infinite blood-rich dermis). eta = 1.4 everywhere ([dEon07] F0 = 0.028).
    LayerStack s;
    s.origin = "preset:skin3";
    s.layers.push_back({"epidermis", {48.0, 60.0, 65.0}, {2.1, 2.1, 5.0}, 0.10, 1.4});
    s.layers.push_back({"upper dermis", {32.0, 40.0, 46.0}, {0.16, 0.19, 0.30}, 0.20, 1.4});
    s.layers.push_back({"bloody dermis", {4.5, 4.7, 4.8}, {0.085, 1.0, 25.0}, kInfinity, 1.4});
    return s;
}

namespace {
Rgb json_rgb(const nlohmann::json& j, const std::string& field) {
    if (!j.is_array() || j.size() != 3) throw Error(field + ": expected an array of 3 numbers [r, g, b]");
    Rgb v{};
    for (int c = 0; c < 3; ++c) {
        if (!j[c].is_number()) throw Error(field + ": expected an array of 3 numbers [r, g, b]");
        v[c] = j[c].get<double>();
    }
    return v;
}
}  // namespace

LayerStack parse_layer_file_text(const std::string& text, const std::string& origin) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
        throw Error(origin + ": json: malformed JSON (" + std::string(e.what()) + ")");
    }
    if (!j.is_object() || !j.contains("layers") || !j["layers"].is_array() || j["layers"].empty())
        throw Error(origin + ": layers: expected a non-empty array \"layers\"");
    LayerStack s;
    s.origin = origin;
    for (size_t i = 0; i < j["layers"].size(); ++i) {
        const auto& e = j["layers"][i];
        const std::string f = origin + ": layers[" + std::to_string(i) + "]";
        if (!e.is_object()) throw Error(f + ": expected an object");
        Layer L;
        L.name = "layer" + std::to_string(i);
        if (e.contains("name")) {
            if (!e["name"].is_string()) throw Error(f + ".name: expected a string");
            L.name = e["name"].get<std::string>();
        }
        if (e.contains("eta")) {
            if (!e["eta"].is_number()) throw Error(f + ".eta: expected a number");
            L.eta = e["eta"].get<double>();
        }
        if (!e.contains("sigma_a")) throw Error(f + ".sigma_a: missing");
        L.sigma_a = json_rgb(e["sigma_a"], f + ".sigma_a");
        if (e.contains("sigma_s_prime")) {
            L.sigma_s_prime = json_rgb(e["sigma_s_prime"], f + ".sigma_s_prime");
        } else if (e.contains("sigma_s") && e.contains("g")) {
            try {
                L.sigma_s_prime = reduced_scattering(json_rgb(e["sigma_s"], f + ".sigma_s"), json_rgb(e["g"], f + ".g"));
            } catch (const Error& err) {
                throw Error(f + "." + err.what());
            }
        } else {
            throw Error(f + ".sigma_s_prime: missing (or give sigma_s and g)");
        }
        if (e.contains("semi_infinite") && !e["semi_infinite"].is_boolean())
            throw Error(f + ".semi_infinite: expected true or false");
        const bool semi = e.value("semi_infinite", false);
        if (semi) {
            L.thickness_mm = kInfinity;
        } else {
            if (!e.contains("thickness_mm") || !e["thickness_mm"].is_number())
                throw Error(f + ".thickness_mm: expected a number (or \"semi_infinite\": true)");
            L.thickness_mm = e["thickness_mm"].get<double>();
        }
        s.layers.push_back(L);
    }
    s.validate();
    return s;
}

LayerStack load_layer_file(const std::string& path) {
    return parse_layer_file_text(read_input_file(path, "layer file", kMaxJsonFileBytes), path);
}

nlohmann::json layer_stack_to_json(const LayerStack& s) {
    nlohmann::json j;
    j["layers"] = nlohmann::json::array();
    for (const auto& L : s.layers) {
        nlohmann::json e{{"name", L.name}, {"eta", L.eta}, {"sigma_a", L.sigma_a}, {"sigma_s_prime", L.sigma_s_prime}};
        if (L.thickness_mm < kInfinity) e["thickness_mm"] = L.thickness_mm;
        else e["semi_infinite"] = true;
        j["layers"].push_back(e);
    }
    return j;
}

}  // namespace sss
