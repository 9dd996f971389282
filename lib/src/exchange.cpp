#include "massx/exchange.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace massx {

namespace {

std::string error_prefix(ProblemField field, int component) {
    return component < 0 ? fmt::format("exchange: {}: ", field_name(field))
                         : fmt::format("exchange: {}[{}]: ", field_name(field), component);
}

void check_mass(double m, ProblemField field) {
    if (!(m > 0.0)) throw ProblemError(field, -1, fmt::format("must be positive, got {}", m));
    if (!std::isfinite(m)) throw ProblemError(field, -1, fmt::format("must be finite, got {}", m));
}

void check_state(const State& s, ProblemField field) {
    for (int i = 0; i < 6; ++i) {
        const double v = s[i];
        const bool position = i < 3;
        const double limit = position ? max_position : max_velocity;
        const char* unit = position ? "m" : "m/s";
        if (!std::isfinite(v))
            throw ProblemError(field, i, fmt::format("{} must be finite, got {}",
                                                     position ? "a position" : "a velocity", v));
        if (std::abs(v) > limit)
            // in magnitude: a reader in another frame may see this component with the other sign
            throw ProblemError(field, i,
                               fmt::format("{} {} in magnitude is beyond {} {}, far outside where "
                                           "relative (CW) motion means anything",
                                           std::abs(v), unit, limit, unit));
    }
}

/// Relative motion far beyond where CW means anything (or beyond double precision) is refused.
void check_domain(const State& s, double t, const char* who) {
    const double r = s.head<3>().norm();
    if (!(r <= max_separation) || !s.allFinite())
        throw InputError(
            fmt::format("exchange: at t = {:.6g} s the {} is {:.6g} m from the reference point, "
                        "beyond {:.6g} m where relative (CW) motion means nothing",
                        t, who, r, max_separation));
}

} // namespace

std::string_view field_name(ProblemField f) {
    switch (f) {
    case ProblemField::omega: return "omega";
    case ProblemField::epoch: return "epoch";
    case ProblemField::thrower_mass: return "thrower.mass";
    case ProblemField::thrower_state: return "thrower.state";
    case ProblemField::catcher_mass: return "catcher.mass";
    case ProblemField::catcher_state: return "catcher.state";
    case ProblemField::payload_mass: return "payload.mass";
    }
    return "?";
}

ProblemError::ProblemError(ProblemField field, int component, const std::string& detail)
    : InputError(error_prefix(field, component) + detail), field_(field),
      component_(component), detail_offset_(error_prefix(field, component).size()) {}

void validate_fields(const ExchangeProblem& p) {
    if (!(p.omega >= min_mean_motion && p.omega <= max_mean_motion)) // NaN included
        throw ProblemError(ProblemField::omega, -1,
                           fmt::format("mean motion {} 1/s is outside [{}, {}] 1/s", p.omega,
                                       min_mean_motion, max_mean_motion));
    if (!(std::abs(p.epoch) <= max_time))
        throw ProblemError(ProblemField::epoch, -1,
                           fmt::format("{} s is beyond {} s", p.epoch, max_time));
    const std::array<std::pair<double, ProblemField>, 3> masses{
        {{p.thrower.mass, ProblemField::thrower_mass},
         {p.catcher.mass, ProblemField::catcher_mass},
         {p.payload_mass, ProblemField::payload_mass}}};
    for (const auto& [m, field] : masses) check_mass(m, field);
    const double lo = std::min({p.thrower.mass, p.catcher.mass, p.payload_mass});
    for (const auto& [m, field] : masses)
        if (m > max_mass_ratio * lo)
            throw ProblemError(field, -1,
                               fmt::format("{} kg is more than {:g} times the smallest mass ({} "
                                           "kg): the exchange would lose all precision",
                                           m, max_mass_ratio, lo));
    check_state(p.thrower.state, ProblemField::thrower_state);
    check_state(p.catcher.state, ProblemField::catcher_state);
}

void validate(const ExchangeProblem& p) {
    validate_fields(p);
    if (p.thrower.state == p.catcher.state)
        throw ProblemError(ProblemField::catcher_state, -1,
                           "the same position and velocity as the thrower's: there is nothing "
                           "to exchange");
}

State thrower_state(const ExchangeProblem& p, double t) {
    return propagate(p.thrower.state, t - p.epoch, p.omega);
}

State catcher_state(const ExchangeProblem& p, double t) {
    return propagate(p.catcher.state, t - p.epoch, p.omega);
}

Constants thrower_constants(const ExchangeProblem& p) {
    return constants_from_state(p.thrower.state, p.epoch, p.omega);
}

Constants catcher_constants(const ExchangeProblem& p) {
    return constants_from_state(p.catcher.state, p.epoch, p.omega);
}

Constants relative_constants(const ExchangeProblem& p, double t_e, const Vec3& dv) {
    const double m = p.payload_mass;
    const double mu = m / (p.catcher.mass + m);
    const double kt = m / p.thrower.mass;
    return (1.0 - mu) * (thrower_constants(p) - catcher_constants(p)) -
           (kt + mu) * (impulse_map(t_e, p.omega) * dv);
}

double drift_stop_dvx(const ExchangeProblem& p) {
    // ω M_t M_c ΔC1 / (m (M_t + M_c + m)), in mass ratios so that no product over- or underflows
    const double m = p.payload_mass;
    const double mu = m / (p.catcher.mass + m), kt = m / p.thrower.mass;
    const double dc1 = thrower_constants(p)[0] - catcher_constants(p)[0];
    return p.omega * (1.0 - mu) * dc1 / (kt + mu);
}

double length_scale(const ExchangeProblem& p) {
    double s = 1.0;
    for (const Constants& c : {thrower_constants(p), catcher_constants(p)})
        for (const int i : {0, 1, 2, 4, 5}) s = std::max(s, std::abs(c[i]));
    return s;
}

double c1bar_time_resolution(const ExchangeProblem& p, const ExchangeResult& r) {
    if (!r.ok()) return 0.0;
    const double m = p.payload_mass;
    const double k = m / p.thrower.mass + m / (p.catcher.mass + m);
    auto ulp = [](double t) { return std::nextafter(std::abs(t), INFINITY) - std::abs(t); };
    // C̄1 = ... − k δẋ/ω: its change with each time, times 4 ulp of that time
    return 4.0 * k / p.omega *
           (std::abs(r.thrown.ddv_dtm[0]) * ulp(r.t_m) + std::abs(r.thrown.ddv_dte[0]) * ulp(r.t_e));
}

double system_c1(const ExchangeProblem& p) {
    const double mt = p.thrower.mass + p.payload_mass, mc = p.catcher.mass;
    return (mt * thrower_constants(p)[0] + mc * catcher_constants(p)[0]) / (mt + mc);
}

std::vector<BodySample> exchange_trajectory(const ExchangeProblem& p, const ExchangeResult& r,
                                            double step) {
    if (!r.ok()) throw std::invalid_argument("exchange_trajectory: the exchange is not ok");
    const double w = p.omega, t_end = r.t_m + period(w);
    const double span = t_end - std::min(p.epoch, r.t_e);
    if (!std::isfinite(step) || !(step > 0.0) || span / step + 2.0 > static_cast<double>(max_samples))
        throw std::invalid_argument(fmt::format("exchange_trajectory: step must be positive and "
                                                "give at most {} samples per body, got {} s",
                                                max_samples, step));
    std::vector<BodySample> out;
    // samples of a body on [from, to] starting from state s0 at time t0, events included
    auto leg = [&](const char* body, const State& s0, double t0, double from, double to) {
        for (const Sample& s : sample_trajectory(s0, t0, from, to, step, w))
            out.push_back({s.t, body, s.state});
    };
    const double t0 = std::min(p.epoch, r.t_e);
    leg("thrower", p.thrower.state, p.epoch, t0, r.t_e);
    leg("thrower", r.thrower_after, r.t_e, r.t_e, t_end);
    leg("payload", r.payload_release, r.t_e, r.t_e, r.t_m);
    leg("catcher", p.catcher.state, p.epoch, t0, r.t_m);
    leg("catcher", r.catcher_after, r.t_m, r.t_m, t_end);
    for (const Sample& s : sample_trajectory(r.thrower_after, r.t_e, r.t_m, t_end, step, w))
        out.push_back({s.t, "relative", s.state - propagate(r.catcher_after, s.t - r.t_m, w)});
    return out;
}

namespace {

/// The rest of an exchange once the throw is known: the recoil, the catch (when captured) and
/// the orbits after.
void finish_exchange(const ExchangeProblem& p, ExchangeResult& r) {
    const double m = p.payload_mass, mt = p.thrower.mass, mc = p.catcher.mass;
    r.payload_release.head<3>() = r.thrower_before.head<3>();
    r.payload_release.tail<3>() = r.thrown.payload_velocity;
    r.thrower_after = r.thrower_before;
    r.thrower_after.tail<3>() -= (m / mt) * r.thrown.dv;

    r.payload_arrival = r.thrown.arrival;
    r.catcher_before = catcher_state(p, r.t_m);
    r.catcher_after.head<3>() = r.catcher_before.head<3>();
    if (r.captured)
        r.catcher_after.tail<3>() =
            (mc * r.catcher_before.tail<3>() + m * r.payload_arrival.tail<3>()) / (mc + m);
    else r.catcher_after = r.catcher_before;

    r.thrower = constants_from_state(r.thrower_after, r.t_e, p.omega);
    r.catcher = constants_from_state(r.catcher_after, r.t_m, p.omega);
    r.relative = r.thrower - r.catcher;
}

} // namespace

namespace {

/// aimed_throw from the thrower's state at t_e.
ThrowSolution aimed_throw(const ExchangeProblem& p, double t_e, double t_m, const State& thrower_at_te) {
    const State catcher_at_te = catcher_state(p, t_e);
    check_domain(thrower_at_te, t_e, "thrower");
    check_domain(catcher_at_te, t_e, "catcher");
    check_domain(catcher_state(p, t_m), t_m, "catcher");
    return solve_throw(thrower_at_te, catcher_at_te, t_m - t_e, p.omega);
}

} // namespace

ThrowSolution aimed_throw(const ExchangeProblem& p, double t_e, double t_m) {
    if (!std::isfinite(t_e) || !std::isfinite(t_m))
        throw std::invalid_argument("aimed_throw: t_e and t_m must be finite");
    return aimed_throw(p, t_e, t_m, thrower_state(p, t_e));
}

ExchangeResult exchange(const ExchangeProblem& p, double t_e, double t_m) {
    validate(p);
    if (!std::isfinite(t_e) || !std::isfinite(t_m))
        throw std::invalid_argument("exchange: t_e and t_m must be finite");
    ExchangeResult r;
    r.t_e = t_e;
    r.t_m = t_m;
    r.thrower_before = thrower_state(p, t_e);
    r.thrown = aimed_throw(p, t_e, t_m, r.thrower_before);
    if (!r.ok()) return r;
    finish_exchange(p, r);
    return r;
}

ExchangeResult exchange(const ExchangeProblem& p, double t_e, double t_m, const Vec3& dv, double capture_radius) {
    validate(p);
    if (!std::isfinite(t_e) || !std::isfinite(t_m) || !dv.allFinite())
        throw std::invalid_argument("exchange: t_e, t_m and dv must be finite");
    if (!(t_m > t_e)) throw std::invalid_argument("exchange: t_m must be later than t_e");
    ExchangeResult r;
    r.t_e = t_e;
    r.t_m = t_m;
    r.given = true;
    r.thrower_before = thrower_state(p, t_e);
    check_domain(r.thrower_before, t_e, "thrower");
    check_domain(catcher_state(p, t_e), t_e, "catcher");
    check_domain(catcher_state(p, t_m), t_m, "catcher");
    ThrowSolution& th = r.thrown;
    th.status = ThrowStatus::ok;
    th.u = p.omega * (t_m - t_e);
    th.delta = 3.0 * th.u * std::sin(th.u) - 8.0 * (1.0 - std::cos(th.u));
    th.dv = dv;
    th.payload_velocity = r.thrower_before.tail<3>() + dv;
    State release = r.thrower_before;
    release.tail<3>() = th.payload_velocity;
    th.arrival = propagate(release, t_m - t_e, p.omega);
    check_domain(th.arrival, t_m, "payload");
    if (th.u > 0.0) th.conditioning = throw_conditioning(t_m - t_e, p.omega, dv);
    r.miss = th.arrival.head<3>() - catcher_state(p, t_m).head<3>();
    r.captured = r.miss.norm() <= capture_radius;
    finish_exchange(p, r);
    return r;
}



} // namespace massx
