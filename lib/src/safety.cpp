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

/// The local minima of |ρ(t)| for ρ = what(t) (a state: position, velocity) on [t0, t1], by the
/// roots of ρ·ρ̇ where the second derivative |ρ̇|² + ρ·ρ̈ is positive; `accel` gives ρ̈.
template <class At, class Acc>
std::optional<Approach> minimum(const At& at, const Acc& accel, double t0, double t1, double omega,
                                bool interior_only) {
    if (!std::isfinite(t0) || !std::isfinite(t1) || t1 < t0)
        throw std::invalid_argument(
            fmt::format("closest_approach: needs a finite window t0 <= t1, got [{}, {}]", t0, t1));
    std::optional<Approach> best;
    auto consider = [&](double t, double d) {
        if (!best || d < best->distance) best = Approach{t, d};
    };
    if (!interior_only) {
        consider(t0, at(t0).template head<3>().norm());
        consider(t1, at(t1).template head<3>().norm());
    }
    if (t1 == t0) return best;
    auto g = [&](double t) {
        const State s = at(t);
        return s.template head<3>().dot(s.template tail<3>());
    };
    const double step = std::min(period(omega) / samples_per_period, (t1 - t0) / 16.0);
    const RootWindow w{t0, t1, !interior_only};
    for (double t : find_roots(g, w, step, std::numeric_limits<std::size_t>::max())) {
        if (interior_only && t1 - t <= root_tolerance(t1)) continue; // the window's end
        const State s = at(t);
        const double curvature = s.tail<3>().squaredNorm() + s.head<3>().dot(accel(s));
        if (curvature > 0.0) consider(t, s.head<3>().norm());
    }
    return best;
}

} // namespace

std::optional<Approach> closest_approach(const State& rel0, double t0, double t1, double omega,
                                         bool interior_only) {
    const Mat6 F = system_matrix(omega);
    auto at = [&](double t) { return State(propagate(rel0, t - t0, omega)); };
    auto accel = [&](const State& s) { return Vec3((F * s).tail<3>()); };
    return minimum(at, accel, t0, t1, omega, interior_only);
}

PassiveSafety passive_safety(const State& rel, double t, double omega, double u) {
    if (!rel.allFinite() || !std::isfinite(t) || !std::isfinite(u))
        throw std::invalid_argument("passive_safety: needs a finite state, time and argument of latitude");
    const double w = omega, T = period(w);
    PassiveSafety out;
    // over one period from t: the roots of y ẏ + z ż where its derivative ẏ² + ż² + y ÿ + z z̈
    // is positive, ÿ and z̈ from eq. (1)
    const Mat6 F = system_matrix(w);
    auto full = [&](double tt) { return State(propagate(rel, tt - t, w)); };
    auto g = [&](double tt) {
        const State x = full(tt);
        return x[1] * x[4] + x[2] * x[5];
    };
    Approach best{t, std::hypot(rel[1], rel[2])};
    for (double tt : find_roots(g, RootWindow{t, t + T, true}, T / samples_per_period,
                                std::numeric_limits<std::size_t>::max())) {
        const State x = full(tt), dx = F * x;
        if (x[4] * x[4] + x[5] * x[5] + x[1] * dx[4] + x[2] * dx[5] <= 0.0) continue;
        const double d = std::hypot(x[1], x[2]);
        if (d < best.distance) best = Approach{tt, d};
    }
    out.min_radial_cross_track = best;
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

Safety safety(const ExchangeProblem& p, const ExchangeResult& r, double revs, double u0) {
    if (!r.ok()) throw std::invalid_argument("safety: the exchange has no throw");
    if (!(revs > 0.0) || !(revs <= max_safety_revs))
        throw std::invalid_argument(
            fmt::format("safety: the horizon must be in (0, {}] revolutions, got {}", max_safety_revs, revs));
    const double w = p.omega, T = period(w);
    Safety s;
    s.revs = revs;
    s.horizon = revs * T;
    // thrower − catcher: during the flight (the catcher as before the catch), then after it
    const State flight0 = r.thrower_after - catcher_state(p, r.t_e);
    const State after0 = propagate(r.thrower_after, r.t_m - r.t_e, w) - r.catcher_after;
    const Approach a = *closest_approach(flight0, r.t_e, r.t_m, w);
    const Approach b = *closest_approach(after0, r.t_m, r.t_m + s.horizon, w);
    s.min_distance = b.distance < a.distance ? b : a;
    s.passive = passive_safety(after0, r.t_m, w, u0 + w * (r.t_m - p.epoch));
    // the payload against the thrower and the catcher during the flight
    const State pt0 = r.payload_release - r.thrower_after;
    const State pc0 = r.payload_release - catcher_state(p, r.t_e);
    s.payload_thrower = closest_approach(pt0, r.t_e, r.t_m, w, true);
    s.payload_catcher = closest_approach(pc0, r.t_e, r.t_m, w, true);
    return s;
}

} // namespace massx
