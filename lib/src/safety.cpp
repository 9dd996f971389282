#include "massx/safety.hpp"

#include "massx/roots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace massx {

namespace {

/// Samples per period of the scan for ρ·ρ̇, which holds harmonics of ω and 2ω and a polynomial
/// part: 40 per period leaves 20 samples in the shortest half-wave.
constexpr double samples_per_period = 40.0;

/// A CW motion as r(τ) = p0 + p1 τ + pc cos ωτ + ps sin ωτ, from its state at τ = 0 (eq. 1
/// integrated: z̄ = 4 z0 + 2 ẋ0/ω; z = z̄ + (z0 − z̄) cos + (ż0/ω) sin; y = y0 cos + (ẏ0/ω) sin;
/// x = x0 − 2ż0/ω + (ẋ0 + 2ω z0 − 2ω z̄) τ + (2ż0/ω) cos − 2 (z0 − z̄) sin). One sincos per
/// evaluation instead of a transition matrix; `mask` keeps the components that count
/// (1: all three; (0, 1, 1): the radial–cross-track plane).
struct Harmonic {
    Vec3 p0, p1, pc, ps;
    double w;
    Harmonic(const State& s, double omega, const Vec3& mask) : w(omega) {
        const double zb = 4.0 * s[2] + 2.0 * s[3] / w;
        p0 = Vec3(s[0] - 2.0 * s[5] / w, 0.0, zb).cwiseProduct(mask);
        p1 = Vec3(s[3] + 2.0 * w * s[2] - 2.0 * w * zb, 0.0, 0.0).cwiseProduct(mask);
        pc = Vec3(2.0 * s[5] / w, s[1], s[2] - zb).cwiseProduct(mask);
        ps = Vec3(-2.0 * (s[2] - zb), s[4] / w, s[5] / w).cwiseProduct(mask);
    }
    void at(double tau, Vec3& r, Vec3& v, Vec3& acc) const {
        const double c = std::cos(w * tau), sn = std::sin(w * tau);
        r = p0 + p1 * tau + pc * c + ps * sn;
        v = p1 + w * (ps * c - pc * sn);
        acc = -w * w * (pc * c + ps * sn);
    }
};

/// The local minima of |r(t)| for the motion h (τ = t − t0) on [t0, t1], by the roots of r·ṙ
/// where the second derivative |ṙ|² + r·r̈ is positive.
std::optional<Approach> minimum(const Harmonic& h, double t0, double t1, bool interior_only) {
    if (!std::isfinite(t0) || !std::isfinite(t1) || t1 < t0)
        throw std::invalid_argument(
            fmt::format("closest_approach: needs a finite window t0 <= t1, got [{}, {}]", t0, t1));
    std::optional<Approach> best;
    Vec3 r, v, a;
    auto consider = [&](double t) {
        h.at(t - t0, r, v, a);
        const double d = r.norm();
        if (!best || d < best->distance) best = Approach{t, d};
    };
    if (!interior_only) {
        consider(t0);
        consider(t1);
    }
    if (t1 == t0) return best;
    auto g = [&](double t) {
        h.at(t - t0, r, v, a);
        return r.dot(v);
    };
    const double step = std::min(period(h.w) / samples_per_period, (t1 - t0) / 16.0);
    const RootWindow win{t0, t1, !interior_only};
    for (double t : find_roots(g, win, step, std::numeric_limits<std::size_t>::max())) {
        if (interior_only && t1 - t <= root_tolerance(t1)) continue; // the window's end
        h.at(t - t0, r, v, a);
        if (v.squaredNorm() + r.dot(a) > 0.0) consider(t);
    }
    return best;
}

} // namespace

std::optional<Approach> closest_approach(const State& rel0, double t0, double t1, double omega,
                                         bool interior_only) {
    return minimum(Harmonic(rel0, omega, Vec3::Ones()), t0, t1, interior_only);
}

PassiveSafety passive_safety(const State& rel, double t, double omega, double u) {
    if (!rel.allFinite() || !std::isfinite(t) || !std::isfinite(u))
        throw std::invalid_argument("passive_safety: needs a finite state, time and argument of latitude");
    const double w = omega, T = period(w);
    PassiveSafety out;
    // over one period from t (the motion in that plane is periodic), the ends included
    out.min_radial_cross_track = *minimum(Harmonic(rel, w, Vec3(0.0, 1.0, 1.0)), t, t + T, false);
    auto full = [&](double tt) { return State(propagate(rel, tt - t, w)); };
    // e/i vectors from the state where u = 0: z(u) = z̄ + (z* − z̄) cos u + (ż*/ω) sin u,
    // z̄ = 4 z* + 2 ẋ*/ω, and y(u) = y* cos u + (ẏ*/ω) sin u (eq. 1)
    const State z = full(t - std::remainder(u, 2.0 * pi) / w); // y, z, ẋ, ẏ, ż are T-periodic
    out.de = Eigen::Vector2d(3.0 * z[2] + 2.0 * z[3] / w, -z[5] / w);
    out.di = Eigen::Vector2d(z[4] / w, -z[1]);
    out.radial_offset = 4.0 * z[2] + 2.0 * z[3] / w;
    const double ne = out.de.norm(), ni = out.di.norm();
    if (ne > 0.0 && ni > 0.0)
        out.ei_angle_deg = std::acos(std::clamp(out.de.dot(out.di) / (ne * ni), -1.0, 1.0)) * 180.0 / pi;
    return out;
}

Approach min_thrower_catcher(const ExchangeProblem& p, const ExchangeResult& r, double revs) {
    const double w = p.omega;
    // thrower − catcher: during the flight (the catcher as before the catch), then after it
    const State flight0 = r.thrower_after - catcher_state(p, r.t_e);
    const State after0 = propagate(r.thrower_after, r.t_m - r.t_e, w) - r.catcher_after;
    const Approach a = *closest_approach(flight0, r.t_e, r.t_m, w);
    const Approach b = *closest_approach(after0, r.t_m, r.t_m + revs * period(w), w);
    return b.distance < a.distance ? b : a;
}

Safety safety(const ExchangeProblem& p, const ExchangeResult& r, double revs, double u0) {
    if (!r.ok()) throw std::invalid_argument("safety: the exchange has no throw");
    if (!(revs > 0.0) || !(revs <= max_safety_revs))
        throw std::invalid_argument(
            fmt::format("safety: the horizon must be in (0, {}] revolutions, got {}", max_safety_revs, revs));
    const double w = p.omega, T = period(w);
    // the scans cost 40 samples per revolution of the flight: bounded like the horizon (CW means
    // nothing over such a flight anyway, and the validity warnings say so)
    if (r.t_m - r.t_e > max_safety_revs * T)
        throw std::invalid_argument(fmt::format("safety: the flight t_m - t_e = {} s is {:.0f} revolutions, more than the "
                                     "{:g} the safety block searches; shorten it (--tm or throw.t_m)",
                                     r.t_m - r.t_e, (r.t_m - r.t_e) / T, max_safety_revs));
    Safety s;
    s.revs = revs;
    s.horizon = revs * T;
    s.min_distance = min_thrower_catcher(p, r, revs);
    const State after0 = propagate(r.thrower_after, r.t_m - r.t_e, w) - r.catcher_after;
    s.passive = passive_safety(after0, r.t_m, w, u0 + w * (r.t_m - p.epoch));
    // the payload against the thrower and the catcher during the flight
    const State pt0 = r.payload_release - r.thrower_after;
    const State pc0 = r.payload_release - catcher_state(p, r.t_e);
    s.payload_thrower = closest_approach(pt0, r.t_e, r.t_m, w, true);
    s.payload_catcher = closest_approach(pc0, r.t_e, r.t_m, w, true);
    return s;
}

} // namespace massx
