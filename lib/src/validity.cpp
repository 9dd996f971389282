#include "massx/validity.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace massx {

double max_distance_from_reference(const ExchangeProblem& p, const ExchangeResult& r) {
    const double per = period(p.omega);
    const double span = r.t_m + per - std::min(p.epoch, r.t_e);
    // 400 samples per period, coarser for very long spans (at most about 2e5 per body)
    const double step = std::max(per / 400.0, span / 2e5);
    double d = 0.0;
    for (const BodySample& s : exchange_trajectory(p, r, step))
        if (std::strcmp(s.body, "relative") != 0) d = std::max(d, s.state.head<3>().norm());
    return d;
}

namespace {

/// An upper bound on |r(t)| over [t_a, t_b] of a CW orbit with constants c (eq. (5)):
/// |x| ≤ 2A + max |C4 − 3 C1 ω t| (at an end), |y| ≤ B, |z| ≤ 2|C1| + A.
double distance_bound(const Constants& c, double t_a, double t_b, double omega) {
    const Shape sh = shape(c);
    const double x = 2.0 * sh.A + std::max(std::abs(c[3] - 3.0 * c[0] * omega * t_a),
                                           std::abs(c[3] - 3.0 * c[0] * omega * t_b));
    const double z = 2.0 * std::abs(c[0]) + sh.A;
    return std::sqrt(x * x + sh.B * sh.B + z * z);
}

} // namespace

double max_distance_bound(const ExchangeProblem& p, const ExchangeResult& r) {
    const double w = p.omega, per = period(w);
    const double t0 = std::min(p.epoch, r.t_e), t1 = r.t_m + per;
    const Constants ct0 = constants_from_state(p.thrower.state, p.epoch, w);
    const Constants cc0 = constants_from_state(p.catcher.state, p.epoch, w);
    const Constants cp = constants_from_state(r.payload_release, r.t_e, w);
    return std::max({distance_bound(ct0, t0, std::max(p.epoch, r.t_e), w),
                     distance_bound(r.thrower, r.t_e, t1, w),
                     distance_bound(cp, r.t_e, r.t_m, w),
                     distance_bound(cc0, t0, std::max(p.epoch, r.t_m), w),
                     distance_bound(r.catcher, r.t_m, t1, w)});
}

std::vector<Warning> cw_validity(const ExchangeProblem& p, const ExchangeResult& r,
                                 double orbit_radius, const std::string& label) {
    std::vector<Warning> out;
    if (!r.ok() || !(orbit_radius > 0.0)) return out;
    const double dmax = cw_max_distance_fraction * orbit_radius;
    // the closed-form bound settles almost every case without sampling
    const double d = max_distance_bound(p, r) <= dmax ? 0.0 : max_distance_from_reference(p, r);
    if (d > dmax)
        out.push_back({"max_distance_from_reference", d, dmax,
                       fmt::format("{}a body goes {:.6g} m from the reference point, more than "
                                   "{:g}% of the orbit radius ({:.6g} m): the terms the linear (CW) "
                                   "model neglects are ~{:.1f}% of those it keeps there",
                                   label, d, 100 * cw_max_distance_fraction, dmax,
                                   150.0 * d / orbit_radius)});
    const double v = r.thrown.dv.norm();
    const double vmax = cw_max_speed_fraction * p.omega * orbit_radius;
    if (v > vmax)
        out.push_back({"throw_speed", v, vmax,
                       fmt::format("{}the throw speed {:.6g} m/s is more than {:g}% of the orbital "
                                   "speed ({:.6g} m/s): the linear (CW) model does not hold for it",
                                   label, v, 100 * cw_max_speed_fraction, vmax / cw_max_speed_fraction)});
    if (const ThrowConditioning& k = r.thrown.conditioning; k.ill_conditioned())
        out.push_back({"ill_conditioned_throw", k.condition_number, ill_conditioned_threshold,
                       ill_conditioned_message(k, label)});
    return out;
}

} // namespace massx
