#include "massx/drift_stop.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>

namespace massx {

bool in_plane_coincident(const ExchangeProblem& p) {
    const State d = p.thrower.state - p.catcher.state;
    const double tol = 1e-12 * length_scale(p);
    return std::abs(d[0]) <= tol && std::abs(d[2]) <= tol && std::abs(d[3]) / p.omega <= tol &&
           std::abs(d[5]) / p.omega <= tol;
}

std::string_view to_string(DriftStopStatus s) {
    switch (s) {
    case DriftStopStatus::ok: return "ok";
    case DriftStopStatus::degenerate: return "degenerate";
    case DriftStopStatus::no_root_in_window: return "no_root_in_window";
    case DriftStopStatus::system_drifts: return "system_drifts";
    }
    return "ok";
}

FlightTrig::FlightTrig(double u_) : u(u_), s(std::sin(u_)) {
    const double h = std::sin(0.5 * u_);
    omc = 2.0 * h * h;
    delta = 3.0 * u * s - 8.0 * omc;
}

double drift_stop_residual(const State& thrower_te, const State& catcher_te, double dvx_star,
                           double u, double omega) {
    return drift_stop_residual(thrower_te, catcher_te, dvx_star, FlightTrig(u), omega);
}

double drift_stop_residual(const State& thrower_te, const State& catcher_te, double dvx_star,
                           const FlightTrig& f, double omega) {
    const double s = f.s, omc = f.omc, u = f.u;
    const double drx = catcher_te[0] - thrower_te[0];
    const double drz = catcher_te[2] - thrower_te[2];
    const double vcx = catcher_te[3] / omega, vcz = catcher_te[5] / omega;
    // w = Φ_rr (r_c − r_t) + Φ_rv v_c: where the payload must go, less where it drifts to
    const double wx = drx + 6.0 * (s - u) * drz + (4.0 * s - 3.0 * u) * vcx - 2.0 * omc * vcz;
    const double wz = (1.0 + 3.0 * omc) * drz + 2.0 * omc * vcx + s * vcz;
    // Δ·v_sx/ω = −(s w_x + 2(1 − cos u) w_z)
    return -(s * wx + 2.0 * omc * wz) - f.delta * (thrower_te[3] + dvx_star) / omega;
}

FlightForm drift_stop_flight_form(const State& thrower_te, const State& catcher_te,
                                  double dvx_star, double omega) {
    return drift_stop_flight_form(catcher_te[0] - thrower_te[0], catcher_te[2] - thrower_te[2],
                                  ((catcher_te[3] - thrower_te[3]) - dvx_star) / omega);
}

FlightForm drift_stop_flight_form(double dx, double dz, double q) {
    return {-14.0 * dz - 8.0 * q, -dx, 6.0 * dz + 3.0 * q};
}

std::vector<double> drift_stop_flights(const ExchangeProblem& p, double t_e, const RootWindow& w,
                                       std::size_t max_roots, std::size_t* rejected,
                                       const std::function<bool(double)>& keep) {
    if (rejected) *rejected = 0;
    std::vector<double> roots;
    if (!std::isfinite(w.lo) || !std::isfinite(w.hi) || w.hi < w.lo)
        throw std::invalid_argument(fmt::format(
            "drift_stop_flights: the window [{}, {}] must be finite and not end before it starts",
            w.lo, w.hi));
    if (max_roots == 0) return roots;
    const State xt = thrower_state(p, t_e), xc = catcher_state(p, t_e);
    const double om = p.omega;
    const FlightForm g = drift_stop_flight_form(xt, xc, drift_stop_dvx(p), om);
    // roots.hpp's rules: a root a hair outside an included end counts, at the end; a root within
    // root_tolerance of an excluded end does not; roots closer than root_tolerance are one.
    const double lo = w.include_lo ? w.lo - root_tolerance(w.lo) : w.lo;
    const double hi = w.hi + root_tolerance(w.hi);
    std::optional<double> last;
    // Zeros where the throw is singular (Δ = 0 there too) are not drift-stopping throws and are
    // skipped; the search goes on, a period of u at a time, until max_roots regular (and kept)
    // roots are found.
    for (double a = lo;;) {
        // (a + 2π > a for every window prepare() accepts: |u| ≤ ω max_time)
        const double b = a + 2.0 * pi > a ? std::min(hi, a + 2.0 * pi) : hi;
        // each chunk's low end is included, so that a root that rounding puts on the shared end
        // is not lost between two chunks; the repeat is dropped below
        for (const double r : flight_form_roots(g, a, b, a != lo || w.include_lo)) {
            const double u = std::clamp(r, w.lo, w.hi);
            if (!w.include_lo && !(u > w.lo + root_tolerance(w.lo))) continue;
            if (last && !(u - *last > root_tolerance(u))) continue;
            last = u;
            if (solve_throw(xt, xc, u / om, om).status != ThrowStatus::ok) {
                if (rejected) ++*rejected;
            } else if (!keep || keep(u)) {
                roots.push_back(u);
                if (roots.size() >= max_roots) return roots;
            }
        }
        if (!(b < hi)) break;
        a = b;
    }
    return roots;
}

namespace {

std::string seconds(double x) { return fmt::format("{:.10g}", x); }

/// Roots wanted below a window's start: every one of two periods (a few per period).
constexpr std::size_t max_window_periods_roots = 1000;

/// Checks the options and fills in the window that will be searched.
DriftStopResult prepare(const ExchangeProblem& p, double t_e, const DriftStopOptions& o) {
    validate(p);
    if (!std::isfinite(t_e) || !(std::abs(t_e) <= max_time))
        throw std::invalid_argument(fmt::format("solve_drift_stop: t_e must be finite and within {} s, got {}",
                                     max_time, t_e));
    // beyond max_time a period of u no longer advances a double (a fuzz-like review finding:
    // a window starting at 1e20 s would not end)
    for (const auto& [name, v] : {std::pair{"start", o.flight_lo},
                                  std::pair{"end", o.flight_hi.value_or(0.0)}})
        if (std::isfinite(v) && std::abs(v) > max_time)
            throw std::invalid_argument(fmt::format(
                "solve_drift_stop: the flight-time window must {} within {} s, got {} s",
                name, max_time, seconds(v)));
    const double per = period(p.omega);
    if (!std::isfinite(o.flight_lo) || o.flight_lo < 0.0)
        throw std::invalid_argument("solve_drift_stop: the flight-time window must start at a finite "
                                    "time >= 0, got " + seconds(o.flight_lo) + " s");
    if (o.flight_hi && (!std::isfinite(*o.flight_hi) || !(*o.flight_hi > 0.0)))
        throw std::invalid_argument("solve_drift_stop: the flight-time window must end at a finite "
                                    "time > 0, got " + seconds(*o.flight_hi) + " s");
    if (o.flight_hi && *o.flight_hi < o.flight_lo)
        throw std::invalid_argument("solve_drift_stop: the flight-time window [" +
                                    seconds(o.flight_lo) + ", " + seconds(*o.flight_hi) +
                                    "] s ends before it starts");
    const double hi = o.flight_hi.value_or(o.flight_lo + max_window_periods * per);
    if (hi - o.flight_lo > max_window_periods * per * (1.0 + 1e-12))
        throw std::invalid_argument(fmt::format(
            "solve_drift_stop: a window of {:.10g} periods is longer than {}",
            (hi - o.flight_lo) / per, max_window_periods));
    if (o.max_throw_speed && (!std::isfinite(*o.max_throw_speed) || !(*o.max_throw_speed > 0.0)))
        throw std::invalid_argument("solve_drift_stop: max_throw_speed must be positive and finite, "
                                    "got " + seconds(*o.max_throw_speed));
    if (o.max_miss_sensitivity &&
        (!std::isfinite(*o.max_miss_sensitivity) || !(*o.max_miss_sensitivity > 0.0)))
        throw std::invalid_argument("solve_drift_stop: max_miss_sensitivity must be positive and finite, "
                                    "got " + seconds(*o.max_miss_sensitivity));
    DriftStopResult res;
    res.flight_lo = o.flight_lo;
    res.flight_hi = hi;
    res.open_ended = !o.flight_hi;
    res.requested = o.max_roots;
    return res;
}

DriftStopResult collect(const ExchangeProblem& p, double t_e, const DriftStopOptions& o,
                        DriftStopResult res) {
    const double w = p.omega;
    const double per = period(w);
    if (in_plane_coincident(p)) {
        res.status = DriftStopStatus::degenerate;
        res.reason = coincident_reason;
        return res;
    }
    const double tol = 1e-9 * length_scale(p);
    const double v2 = o.max_throw_speed ? *o.max_throw_speed * *o.max_throw_speed : 0.0;
    // Every root is checked on the full exchange (C̄1 = 0 to roundoff of the problem's size)
    // and against the speed limit as it is found, so that the scan goes on past the roots
    // that do not count.
    auto verified = [&](double u) -> std::optional<ExchangeResult> {
        ExchangeResult r = exchange(p, t_e, t_e + u / w);
        if (!r.ok() || std::abs(r.relative[0]) >
                           tol * (1.0 + r.thrown.dv.norm() / (w * length_scale(p))) +
                               c1bar_time_resolution(p, r))
            return std::nullopt;
        return r;
    };
    auto keep = [&](double u) {
        std::optional<ExchangeResult> r = verified(u);
        if (!r) {
            ++res.rejected_singular;
            return false;
        }
        if (o.max_throw_speed && r->thrown.dv.squaredNorm() > v2) {
            ++res.rejected_speed;
            const double v = r->thrown.dv.norm();
            if (!res.slowest_dropped_speed || v < *res.slowest_dropped_speed) res.slowest_dropped_speed = v;
            return false;
        }
        if (o.max_miss_sensitivity && r->thrown.conditioning.miss_per_dv > *o.max_miss_sensitivity) {
            ++res.rejected_sensitivity;
            return false;
        }
        res.solutions.push_back(std::move(*r));
        return true;
    };
    const RootWindow uw{w * res.flight_lo, w * res.flight_hi, res.flight_lo > 0.0};
    std::size_t rej = 0;
    (void)drift_stop_flights(p, t_e, uw, o.max_roots, &rej, keep);
    res.rejected_singular += rej;
    if (res.open_ended && res.solutions.size() >= o.max_roots && !res.solutions.empty()) {
        // Searched up to the last root; say so in whole periods from the window's start (the
        // roots of (flight_lo, that end] are all listed only when max_roots were wanted).
        const double last = res.solutions.back().t_m - t_e - res.flight_lo;
        res.flight_hi = res.flight_lo + per * std::max(1.0, std::ceil(last / per * (1.0 - 1e-15)));
        // (the period holding the last root; later roots of that period are beyond max_roots)
    }
    if (res.solutions.empty()) {
        res.status = DriftStopStatus::no_root_in_window;
        res.reason = fmt::format("no catch time t_m with t_m - t_e in [{}, {}] s stops the relative "
                                 "drift",
                                 seconds(res.flight_lo), seconds(res.flight_hi));
        if (res.rejected_speed > 0) {
            res.reason += fmt::format(" within max_throw_speed = {} m/s ({} faster root{} dropped; the "
                                      "slowest needs |dv| = {} m/s: raise search.max_throw_speed to at least that)",
                                      seconds(*o.max_throw_speed), res.rejected_speed,
                                      res.rejected_speed == 1 ? "" : "s", seconds(*res.slowest_dropped_speed));
        }
        if (res.rejected_sensitivity > 0) {
            res.reason += fmt::format("{} within max_miss_sensitivity = {} m per m/s ({} more sensitive "
                                      "root{} dropped: raise search.max_miss_sensitivity)",
                                      res.rejected_speed > 0 ? " and" : "", seconds(*o.max_miss_sensitivity),
                                      res.rejected_sensitivity, res.rejected_sensitivity == 1 ? "" : "s");
        }
        if (res.rejected_speed == 0 && res.rejected_sensitivity == 0) {
            // the window binds: the nearest drift-stopping flights outside it, within two
            // periods (no speed limit applies to them: none was dropped for speed)
            auto is_root = [&](double u) { return verified(u).has_value(); };
            std::size_t rej = 0;
            const double top = std::min(res.flight_hi + 2.0 * per, max_time);
            const std::vector<double> above =
                drift_stop_flights(p, t_e, RootWindow{w * res.flight_hi, w * top, false}, 1, &rej, is_root);
            if (!above.empty()) res.flight_above = above.front() / w;
            if (res.flight_lo > 0.0) {
                const std::vector<double> below = drift_stop_flights(
                    p, t_e, RootWindow{w * std::max(0.0, res.flight_lo - 2.0 * per), w * res.flight_lo, false},
                    max_window_periods_roots, &rej, is_root);
                if (!below.empty()) res.flight_below = below.back() / w;
            }
            std::vector<std::string> near;
            if (res.flight_below) near.push_back("the longest below it is " + seconds(*res.flight_below) + " s");
            if (res.flight_above) near.push_back("the shortest above it is " + seconds(*res.flight_above) + " s");
            if (!near.empty())
                res.reason += fmt::format(" (of the drift-stopping flights from this t_e, {}: widen "
                                          "search.flight_time or --window to include it)",
                                          fmt::join(near, " and "));
        }
    }
    return res;
}

} // namespace

DriftStopResult solve_drift_stop(const ExchangeProblem& p, double t_e, const DriftStopOptions& o) {
    return collect(p, t_e, o, prepare(p, t_e, o));
}

namespace {
/// A window (0, flight_max], open-ended when flight_max ≤ 0 (a NaN goes on to be refused).
DriftStopOptions window_options(std::size_t max_roots, double flight_max) {
    DriftStopOptions o;
    o.max_roots = max_roots;
    if (flight_max > 0.0 || !std::isfinite(flight_max)) o.flight_hi = flight_max;
    return o;
}
} // namespace

DriftStopResult solve_drift_stop(const ExchangeProblem& p, double t_e, std::size_t max_roots,
                                 double flight_max) {
    return solve_drift_stop(p, t_e, window_options(max_roots, flight_max));
}

DriftStopResult solve_both_closed(const ExchangeProblem& p, double t_e, const DriftStopOptions& o) {
    DriftStopResult res = prepare(p, t_e, o);
    const double c1 = system_c1(p);
    // C1 = ẋ/ω + 2z: its rounding error is that of its terms
    auto terms = [&](const Body& b) {
        return std::abs(b.state[3] / p.omega) + 2.0 * std::abs(b.state[2]);
    };
    const double mt = p.thrower.mass + p.payload_mass, mc = p.catcher.mass;
    const double scale = (mt * terms(p.thrower) + mc * terms(p.catcher)) / (mt + mc);
    if (std::abs(c1) > 1e-12 * scale) {
        res.status = DriftStopStatus::system_drifts;
        res.reason = fmt::format(
            "both orbits cannot be closed: the mass-weighted C1 of the system, "
            "((M_t + m) C1_t + M_c C1_c)/(M_t + M_c + m) = {} m, is conserved by the exchange and "
            "is not 0 (thrower C1 = {} m, catcher C1 = {} m)",
            seconds(c1), seconds(thrower_constants(p)[0]), seconds(catcher_constants(p)[0]));
        return res;
    }
    return collect(p, t_e, o, std::move(res));
}

DriftStopResult solve_both_closed(const ExchangeProblem& p, double t_e, std::size_t max_roots,
                                  double flight_max) {
    return solve_both_closed(p, t_e, window_options(max_roots, flight_max));
}

} // namespace massx
