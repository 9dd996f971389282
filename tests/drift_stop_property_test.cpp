// Property test of the drift-stop root search against an independent dense scan.
//
// The reference shares no code with the library: its own Hill–Clohessy–Wiltshire transition
// matrix (the closed form in Vallado, Fundamentals of Astrodynamics, §6.8, with x along-track
// and z radial), its own throw (a 2×2 solve of the in-plane transfer), its own momentum
// bookkeeping and C1 = ẋ/ω + 2z, and its own scan: C̄1(u)·Δ(u), which has no poles, sampled 16
// times more densely than the library samples and bisected at every sign change.

#include "massx/drift_stop.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <vector>

using namespace massx;

namespace {

struct InPlane {
    double x, z, vx, vz; // along-track, radial, m and m/s
};

/// The in-plane CW transition over τ (Vallado's HCW solution with X = z radial, Y = x along).
InPlane hcw(const InPlane& s0, double n, double tau) {
    const double u = n * tau, s = std::sin(u), c = std::cos(u);
    InPlane s1{};
    s1.z = (4 - 3 * c) * s0.z + s / n * s0.vz + 2 / n * (1 - c) * s0.vx;
    s1.x = 6 * (s - u) * s0.z + s0.x - 2 / n * (1 - c) * s0.vz + (4 * s - 3 * u) / n * s0.vx;
    s1.vz = 3 * n * s * s0.z + c * s0.vz + 2 * s * s0.vx;
    s1.vx = -6 * n * (1 - c) * s0.z - 2 * s * s0.vz + (4 * c - 3) * s0.vx;
    return s1;
}

/// Cross-track: y(τ) = y0 cos u + ẏ0/n sin u.
std::pair<double, double> hcw_y(double y0, double vy0, double n, double tau) {
    const double u = n * tau;
    return {y0 * std::cos(u) + vy0 / n * std::sin(u), -y0 * n * std::sin(u) + vy0 * std::cos(u)};
}

InPlane in_plane(const State& s) { return {s[0], s[2], s[3], s[5]}; }

struct Reference {
    ExchangeProblem p;
    double te;
    InPlane thr_te; // thrower at t_e
    double y_te, vy_te;
    double dvx_dummy = 0;

    Reference(const ExchangeProblem& p_, double te_) : p(p_), te(te_) {
        thr_te = hcw(in_plane(p.thrower.state), p.omega, te - p.epoch);
        std::tie(y_te, vy_te) = hcw_y(p.thrower.state[1], p.thrower.state[4], p.omega, te - p.epoch);
    }
    double delta(double u) const { return 3 * u * std::sin(u) - 8 * (1 - std::cos(u)); }

    /// C̄1 · Δ at flight angle u, and the throw speed |δv| (infinite where singular).
    std::pair<double, double> eval(double u) const {
        const double n = p.omega, tau = u / n, s = std::sin(u), c = std::cos(u);
        const InPlane cat = hcw(in_plane(p.catcher.state), n, te + tau - p.epoch);
        // where the payload drifts to with zero initial velocity, and what it must make up
        const InPlane drift = hcw({thr_te.x, thr_te.z, 0, 0}, n, tau);
        const double rx = cat.x - drift.x, rz = cat.z - drift.z;
        // Φ_rv = [[(4s − 3u)/n, −2(1 − c)/n], [2(1 − c)/n, s/n]] (columns vx, vz)
        const double a = (4 * s - 3 * u) / n, b = -2 * (1 - c) / n, cc = 2 * (1 - c) / n, d = s / n;
        const double det = a * d - b * cc; // = −Δ/n²
        // adj(Φ_rv)·r = det · v
        const double vx_det = d * rx - b * rz, vz_det = -cc * rx + a * rz;
        const double mt = p.thrower.mass, mc = p.catcher.mass, m = p.payload_mass;
        // thrower after: v_t − (m/M_t)(v − v_t); payload at t_m; catcher merged with it
        const double tvx_det = thr_te.vx * det - m / mt * (vx_det - thr_te.vx * det);
        const double c1t_det = tvx_det / n + 2 * thr_te.z * det;
        const InPlane pay_det = hcw({thr_te.x * det, thr_te.z * det, vx_det, vz_det}, n, tau);
        const double cvx_det = (mc * cat.vx * det + m * pay_det.vx) / (mc + m);
        const double c1c_det = cvx_det / n + 2 * cat.z * det;
        const double f = (c1t_det - c1c_det) * (-n * n); // C̄1 · Δ
        double speed = std::numeric_limits<double>::infinity();
        const bool y_ok = std::abs(s) > 1e-12;
        if (std::abs(det) > 0 && y_ok) {
            const double vx = vx_det / det, vz = vz_det / det;
            const auto [yc, vyc] = hcw_y(p.catcher.state[1], p.catcher.state[4], n, te + tau - p.epoch);
            (void)vyc;
            const double vy = (yc - y_te * c) * n / s;
            speed = std::hypot(vx - thr_te.vx, vy - vy_te, vz - thr_te.vz);
        }
        return {f, speed};
    }
    double f(double u) const { return eval(u).first; }

    /// Roots u of C̄1·Δ in the window [u_lo, u_hi] (u_lo excluded when 0), scanning at h,
    /// keeping those with a regular throw and |δv| ≤ vmax, at most n.
    std::vector<double> roots(double u_lo, double u_hi, double h, std::size_t n,
                              std::optional<double> vmax) const {
        std::vector<double> out;
        const auto steps = static_cast<long>(std::ceil((u_hi - u_lo) / h));
        double a = u_lo, fa = f(a);
        if (u_lo == 0.0) { // u = 0 is always a zero of the product (no flight)
            a = 1e-9;
            fa = f(a);
        }
        auto keep = [&](double u) {
            if (std::abs(delta(u)) < 1e-7 * (1 + u)) return; // singular in-plane throw
            const double v = eval(u).second;
            if (!std::isfinite(v)) return;
            if (vmax && v > *vmax) return;
            out.push_back(u);
        };
        if (fa == 0.0 && u_lo > 0.0) keep(a);
        for (long j = 1; j <= steps && out.size() < n; ++j) {
            const double b = j == steps ? u_hi : u_lo + static_cast<double>(j) * (u_hi - u_lo) / steps;
            const double fb = f(b);
            if (fb == 0.0) {
                keep(b);
            } else if (fa != 0.0 && (fa < 0) != (fb < 0)) {
                double lo = a, hi = b, flo = fa;
                for (int it = 0; it < 200 && hi - lo > 0; ++it) {
                    const double mid = 0.5 * (lo + hi);
                    if (mid <= lo || mid >= hi) break;
                    const double fm = f(mid);
                    if ((fm < 0) == (flo < 0)) {
                        lo = mid;
                        flo = fm;
                    } else {
                        hi = mid;
                    }
                }
                keep(0.5 * (lo + hi));
            }
            a = b;
            fa = fb;
        }
        if (out.size() > n) out.resize(n);
        return out;
    }
};

struct Case {
    std::size_t n;
    double lo = 0.0;               // s
    std::optional<double> hi;      // s
    std::optional<double> vmax;    // m/s
};

} // namespace

/// The library under test, through its public entry point.
DriftStopResult library(const ExchangeProblem& p, double te, const Case& c);

TEST(drift_stop_property, roots_match_an_independent_dense_scan) {
    std::mt19937 rng(test::seed + 10);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::size_t compared = 0, total_roots = 0;
    for (int i = 0; i < 320; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double w = p.omega, per = period(w);
        const double te = p.epoch + (uni(rng) - 0.3) * 3 * per;
        Case c;
        c.n = 1 + static_cast<std::size_t>(uni(rng) * 8);
        const int kind = i % 4; // no window; window from 0; window from lo > 0; with speed limit
        if (kind >= 1) c.hi = (0.5 + 4.5 * uni(rng)) * per;
        if (kind >= 2) c.lo = uni(rng) * 0.8 * *c.hi;
        if (kind == 3) {
            const double v0 = (p.thrower.state - p.catcher.state).tail<3>().norm();
            c.vmax = (0.5 + 2 * uni(rng)) * (v0 + w * (p.thrower.state - p.catcher.state).head<3>().norm());
        }
        const Reference ref(p, te);
        const double u_hi = c.hi ? w * *c.hi : max_window_periods * 2 * pi;
        const auto expect = ref.roots(w * c.lo, u_hi, 2 * pi / 4096, c.n, c.vmax);
        const DriftStopResult r = library(p, te, c);
        std::vector<double> got;
        for (const auto& s : r.solutions) got.push_back(s.thrown.u);
        const std::string what = test::describe(p) + " te=" + std::to_string(te) +
                                 " n=" + std::to_string(c.n) + " lo=" + std::to_string(c.lo) +
                                 " hi=" + (c.hi ? std::to_string(*c.hi) : "none") +
                                 " vmax=" + (c.vmax ? std::to_string(*c.vmax) : "none");
        ASSERT_EQ(got.size(), expect.size()) << what;
        for (std::size_t k = 0; k < got.size(); ++k) {
            EXPECT_NEAR(got[k], expect[k], 1e-9 * expect[k]) << what << " root " << k;
            if (k > 0) {
                EXPECT_GT(got[k], got[k - 1]) << what;
            }
            EXPECT_GE(got[k], w * c.lo) << what;
            if (c.hi) {
                EXPECT_LE(got[k], w * *c.hi) << what;
            }
        }
        ++compared;
        total_roots += got.size();
    }
    EXPECT_EQ(compared, 320u);
    EXPECT_GT(total_roots, 600u);
}

DriftStopResult library(const ExchangeProblem& p, double te, const Case& c) {
    DriftStopOptions o;
    o.max_roots = c.n;
    o.flight_lo = c.lo;
    o.flight_hi = c.hi;
    o.max_throw_speed = c.vmax;
    return solve_drift_stop(p, te, o);
}
