#include "sss/fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Dense>

namespace sss {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kInfinity_fit = std::numeric_limits<double>::infinity();
const double kGx[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
const double kGw[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
}  // namespace

void log_quadrature(double r_lo, double r_hi, int ppd, std::vector<double>& r, std::vector<double>& w) {
    r.clear();
    w.clear();
    const double u0 = std::log(r_lo), u1 = std::log(r_hi);
    const int panels = std::max(1, int(std::ceil((u1 - u0) / std::log(10.0) * ppd)));
    const double h = (u1 - u0) / panels;
    for (int p = 0; p < panels; ++p) {
        const double mid = u0 + (p + 0.5) * h, half = 0.5 * h;
        for (int i = 3; i >= 0; --i) {  // ascending order
            const double u = mid - half * kGx[i];
            r.push_back(std::exp(u));
            w.push_back(kGw[i] * half * std::exp(u));
        }
        for (int i = 0; i < 4; ++i) {
            const double u = mid + half * kGx[i];
            r.push_back(std::exp(u));
            w.push_back(kGw[i] * half * std::exp(u));
        }
    }
}

double basis_value(const RadialSamples& s, size_t i, double v) {
    if (s.bin_lo.empty()) return gaussian_2d(v, s.r[i]);
    // (1/area) int_a^b G(v, r) 2 pi r dr = (e^{-a^2/2v} - e^{-b^2/2v}) / (pi (b^2 - a^2))
    const double a = s.bin_lo[i], b = s.bin_hi[i];
    const double ea = a * a / (2 * v), eb = b * b / (2 * v);
    return -std::exp(-ea) * std::expm1(-(eb - ea)) / (kPi * (b * b - a * a));
}

std::vector<double> nnls(const std::vector<std::vector<double>>& cols, const std::vector<double>& b) {
    const size_t n = cols.size(), m = b.size();
    Eigen::MatrixXd A(m, n);
    Eigen::VectorXd bb(m);
    for (size_t i = 0; i < m; ++i) bb(i) = b[i];
    Eigen::VectorXd scale(n);
    for (size_t j = 0; j < n; ++j) {
        for (size_t i = 0; i < m; ++i) A(i, j) = cols[j][i];
        const double nrm = A.col(j).norm();
        scale(j) = nrm > 0 ? 1.0 / nrm : 0.0;  // column equilibration
        A.col(j) *= scale(j);
    }
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    std::vector<bool> P(n, false);
    Eigen::VectorXd wv = A.transpose() * (bb - A * x);
    const double tol = 1e-13 * std::max(1.0, bb.norm());
    for (int outer = 0; outer < int(3 * n + 10); ++outer) {
        int jmax = -1;
        double wmax = tol;
        for (size_t j = 0; j < n; ++j)
            if (!P[j] && scale(j) > 0 && wv(j) > wmax) {
                wmax = wv(j);
                jmax = int(j);
            }
        if (jmax < 0) break;
        P[jmax] = true;
        for (int inner = 0; inner < int(3 * n + 10); ++inner) {
            std::vector<int> idx;
            for (size_t j = 0; j < n; ++j)
                if (P[j]) idx.push_back(int(j));
            Eigen::MatrixXd Ap(m, idx.size());
            for (size_t q = 0; q < idx.size(); ++q) Ap.col(q) = A.col(idx[q]);
            const Eigen::VectorXd zp = Ap.colPivHouseholderQr().solve(bb);
            Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
            for (size_t q = 0; q < idx.size(); ++q) z(idx[q]) = zp(q);
            bool ok = true;
            for (int j : idx)
                if (z(j) <= 0) ok = false;
            if (ok) {
                x = z;
                break;
            }
            double alpha = 1.0;
            for (int j : idx)
                if (z(j) <= 0) alpha = std::min(alpha, x(j) / (x(j) - z(j)));
            x += alpha * (z - x);
            for (int j : idx)
                if (x(j) <= 1e-15 * std::max(1.0, x.cwiseAbs().maxCoeff())) {
                    P[j] = false;
                    x(j) = 0;
                }
        }
        wv = A.transpose() * (bb - A * x);
    }
    std::vector<double> out(n);
    for (size_t j = 0; j < n; ++j) out[j] = std::max(0.0, x(j) * scale(j));
    return out;
}

Rgb fit_errors(const RadialSamples& s, const std::vector<GaussianTerm>& terms) {
    Rgb num{0, 0, 0}, den{0, 0, 0};
    for (size_t i = 0; i < s.size(); ++i) {
        Rgb g{0, 0, 0};
        for (const auto& t : terms) {
            const double bv = basis_value(s, i, t.variance_mm2);
            for (int c = 0; c < 3; ++c) g[c] += t.weights[c] * bv;
        }
        for (int c = 0; c < 3; ++c) {
            const double d = s.value[c][i] - g[c];
            num[c] += s.metric[i] * d * d;
            den[c] += s.metric[i] * s.value[c][i] * s.value[c][i];
        }
    }
    Rgb e{};
    for (int c = 0; c < 3; ++c) e[c] = den[c] > 0 ? std::sqrt(num[c] / den[c]) : (num[c] > 0 ? 1.0 : 0.0);
    return e;
}

namespace {
double energy_basis(double r, double v) { return std::isinf(r) ? 1.0 : -std::expm1(-r * r / (2.0 * v)); }
}  // namespace

Rgb energy_errors(const RadialSamples& s, const std::vector<GaussianTerm>& terms) {
    Rgb e{0, 0, 0};
    for (size_t i = 0; i < s.energy_r.size(); ++i) {
        Rgb c{0, 0, 0};
        for (const auto& t : terms)
            for (int ch = 0; ch < 3; ++ch) c[ch] += t.weights[ch] * energy_basis(s.energy_r[i], t.variance_mm2);
        for (int ch = 0; ch < 3; ++ch)
            if (s.total_reflectance[ch] > 0) e[ch] = std::max(e[ch], std::abs(c[ch] - s.energy[ch][i]) / s.total_reflectance[ch]);
    }
    return e;
}

Rgb energy_ratio(const RadialSamples& s, const std::vector<GaussianTerm>& terms) {
    Rgb w{0, 0, 0}, out{0, 0, 0};
    for (const auto& t : terms)
        for (int c = 0; c < 3; ++c) w[c] += t.weights[c];
    for (int c = 0; c < 3; ++c) out[c] = s.total_reflectance[c] > 0 ? w[c] / s.total_reflectance[c] : (w[c] > 0 ? kInfinity_fit : 1.0);
    return out;
}

namespace {

struct Problem {
    const RadialSamples& s;
    std::array<std::vector<double>, 3> sw;  // sqrt(fit weight) / channel norm
    std::array<bool, 3> active{};
    Rgb ew{0, 0, 0};                        // weight of the energy rows per channel
    double lv_min, lv_max;
    int evals = 0;

    explicit Problem(const RadialSamples& s_) : s(s_) {
        for (int c = 0; c < 3; ++c) {
            double n2 = 0;
            for (size_t i = 0; i < s.size(); ++i) n2 += s.fit_weight[c][i] * s.value[c][i] * s.value[c][i];
            active[c] = n2 > 0;
            sw[c].resize(s.size());
            for (size_t i = 0; i < s.size(); ++i) sw[c][i] = active[c] ? std::sqrt(s.density_weight * s.fit_weight[c][i] / n2) : 0.0;
        }
        // Energy rows: (C_fit - C)/R_total, root-mean-square over the rows.
        for (int c = 0; c < 3; ++c)
            ew[c] = (s.total_reflectance[c] > 0 && !s.energy_r.empty())
                        ? 1.0 / (s.total_reflectance[c] * std::sqrt(double(s.energy_r.size()))) : 0.0;
        lv_min = std::log(s.variance_min);
        lv_max = std::log(s.variance_max);
    }

    // Variable projection: weights by NNLS per channel, returns stacked weighted residuals.
    Eigen::VectorXd residual(const std::vector<double>& lv, std::vector<Rgb>* weights = nullptr) {
        ++evals;
        const size_t K = lv.size(), md = s.size(), me = s.energy_r.size(), m = md + me;
        std::vector<std::vector<double>> basis(K, std::vector<double>(m));
        for (size_t k = 0; k < K; ++k) {
            const double v = std::exp(lv[k]);
            for (size_t i = 0; i < md; ++i) basis[k][i] = basis_value(s, i, v);
            for (size_t i = 0; i < me; ++i) basis[k][md + i] = energy_basis(s.energy_r[i], v);
        }
        Eigen::VectorXd res = Eigen::VectorXd::Zero(3 * m);
        if (weights) weights->assign(K, Rgb{0, 0, 0});
        for (int c = 0; c < 3; ++c) {
            if (!active[c]) continue;
            std::vector<std::vector<double>> cols(K, std::vector<double>(m));
            std::vector<double> b(m);
            for (size_t i = 0; i < m; ++i) {
                const double wgt = i < md ? sw[c][i] : ew[c];
                b[i] = wgt * (i < md ? s.value[c][i] : s.energy[c][i - md]);
                for (size_t k = 0; k < K; ++k) cols[k][i] = wgt * basis[k][i];
            }
            const std::vector<double> x = nnls(cols, b);
            for (size_t i = 0; i < m; ++i) {
                double g = 0;
                for (size_t k = 0; k < K; ++k) g += cols[k][i] * x[k];
                res(c * m + i) = b[i] - g;
            }
            if (weights)
                for (size_t k = 0; k < K; ++k) (*weights)[k][c] = x[k];
        }
        return res;
    }

    void clamp_sort(std::vector<double>& lv) const {
        for (double& x : lv) x = std::clamp(x, lv_min, lv_max);
        std::sort(lv.begin(), lv.end());
    }

    // Levenberg-Marquardt in log-variance space.
    double optimise(std::vector<double>& lv) {
        clamp_sort(lv);
        Eigen::VectorXd r = residual(lv);
        double f = r.squaredNorm();
        double lambda = 1e-3;
        const size_t K = lv.size();
        for (int it = 0; it < 200 && f > 0; ++it) {
            Eigen::MatrixXd J(r.size(), K);
            for (size_t k = 0; k < K; ++k) {
                std::vector<double> lp = lv;
                const double h = 1e-6 * std::max(1.0, std::abs(lv[k]));
                lp[k] += h;
                J.col(k) = (residual(lp) - r) / h;
            }
            const Eigen::MatrixXd H = J.transpose() * J;
            const Eigen::VectorXd g = J.transpose() * r;
            bool accepted = false;
            for (int tries = 0; tries < 12; ++tries) {
                Eigen::MatrixXd Hd = H;
                for (size_t k = 0; k < K; ++k) Hd(k, k) += lambda * (H(k, k) + 1e-12);
                const Eigen::VectorXd step = Hd.ldlt().solve(-g);
                std::vector<double> ln = lv;
                for (size_t k = 0; k < K; ++k) ln[k] += std::clamp(step(k), -2.0, 2.0);
                clamp_sort(ln);
                const Eigen::VectorXd rn = residual(ln);
                const double fn = rn.squaredNorm();
                if (fn < f) {
                    const double gain = (f - fn) / f;
                    double move = 0;
                    for (size_t k = 0; k < K; ++k) move = std::max(move, std::abs(ln[k] - lv[k]));
                    lv = ln;
                    r = rn;
                    f = fn;
                    lambda = std::max(lambda * 0.3, 1e-12);
                    accepted = true;
                    if (gain < 1e-12 || move < 1e-10) return f;
                    break;
                }
                lambda *= 4.0;
            }
            if (!accepted) break;
        }
        return f;
    }

    FitResult finish(std::vector<double> lv) {
        clamp_sort(lv);
        std::vector<Rgb> w;
        residual(lv, &w);
        FitResult out;
        for (size_t k = 0; k < lv.size(); ++k) out.terms.push_back({std::exp(lv[k]), w[k]});
        out.error = fit_errors(s, out.terms);
        out.energy_error = energy_errors(s, out.terms);
        out.energy_ratio = energy_ratio(s, out.terms);
        return out;
    }

    // Radius at which the cumulative metric density (all channels, each normalised) reaches q.
    double quantile_radius(double q) const {
        std::vector<double> cum(s.size());
        double acc = 0;
        for (size_t i = 0; i < s.size(); ++i) {
            for (int c = 0; c < 3; ++c) acc += sw[c][i] * sw[c][i] * s.value[c][i] * s.value[c][i];
            cum[i] = acc;
        }
        if (acc <= 0) return s.r[s.size() / 2];
        for (size_t i = 0; i < s.size(); ++i)
            if (cum[i] >= q * acc) return s.r[i];
        return s.r.back();
    }
};

std::vector<double> log_spaced(double v0, double v1, int K) {
    std::vector<double> lv(K);
    for (int k = 0; k < K; ++k) lv[k] = K == 1 ? 0.5 * (std::log(v0) + std::log(v1)) : std::log(v0) + (std::log(v1) - std::log(v0)) * k / (K - 1);
    return lv;
}

}  // namespace

std::vector<FitResult> fit_gaussians_chain_impl(const RadialSamples& s, int k_max, double stop_tolerance) {
    if (s.size() == 0) throw Error("fit: empty target profile");
    if (k_max < 1 || k_max > kMaxGaussians)
        throw Error("gaussians: K must be in [1, " + std::to_string(kMaxGaussians) + "], got " + std::to_string(k_max));
    if (!(s.variance_min > 0) || !(s.variance_max > s.variance_min)) throw Error("fit: invalid variance bounds of the target");
    const auto t0 = std::chrono::steady_clock::now();
    Problem P(s);
    std::vector<FitResult> out;
    std::vector<double> prev;
    for (int K = 1; K <= k_max; ++K) {
        double best_f = std::numeric_limits<double>::infinity();
        std::vector<double> best;
        auto consider = [&](std::vector<double> lv) {
            const double f = P.optimise(lv);
            if (f < best_f) {
                best_f = f;
                best = lv;
            }
        };
        // (a) log-spaced starts over metric quantile spans (the profile's own scales).
        // A Gaussian's r-weighted squared density r G^2 peaks at r^2 = v/2.
        for (auto [qa, qb] : {std::pair{0.02, 0.98}, std::pair{0.002, 0.998}, std::pair{0.1, 0.9}}) {
            const double ra = P.quantile_radius(qa), rb = P.quantile_radius(qb);
            consider(log_spaced(2 * ra * ra, 2 * rb * rb, K));
        }
        // (b) greedy chain: insert one Gaussian into every gap of the K-1 optimum.
        if (!prev.empty()) {
            for (size_t gap = 0; gap <= prev.size(); ++gap) {
                std::vector<double> lv = prev;
                double nv;
                if (gap == 0) nv = prev.front() - std::log(4.0);
                else if (gap == prev.size()) nv = prev.back() + std::log(4.0);
                else nv = 0.5 * (prev[gap - 1] + prev[gap]);
                lv.insert(lv.begin() + gap, nv);
                consider(lv);
            }
        }
        prev = best;
        FitResult fr = P.finish(best);
        fr.evaluations = P.evals;
        fr.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        out.push_back(fr);
        if (stop_tolerance >= 0 && fr.max_error() <= stop_tolerance) break;
    }
    return out;
}

std::vector<FitResult> fit_gaussians_chain(const RadialSamples& s, int k_max) { return fit_gaussians_chain_impl(s, k_max, -1.0); }

FitResult fit_gaussians(const RadialSamples& s, int K) {
    const auto t0 = std::chrono::steady_clock::now();
    FitResult r = fit_gaussians_chain_impl(s, K, -1.0).back();
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

FitResult fit_gaussians_tolerance(const RadialSamples& s, double tolerance, int k_max) {
    if (!std::isfinite(tolerance) || tolerance <= 0) throw Error("tolerance: must be finite and positive");
    const auto t0 = std::chrono::steady_clock::now();
    auto chain = fit_gaussians_chain_impl(s, k_max, tolerance);
    FitResult r = chain.back();
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r.max_error() > tolerance)
        throw Error("tolerance: no fit with K <= " + std::to_string(k_max) + " reaches " + std::to_string(tolerance) +
                    " (best " + std::to_string(r.max_error()) + ")");
    return r;
}

}  // namespace sss
