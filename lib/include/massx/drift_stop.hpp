#pragma once
/// Stopping the relative drift (paper §2.1) and closing both orbits (§2.2).
///
/// C̄1 = 0 holds exactly when the along-track ejection velocity equals the closed-form δẋ*
/// (exchange.hpp). δẋ(t_m) has poles where Δ = 0, so roots are bracketed on the smooth
/// function g(u) = Δ(u)·(δẋ(u) − δẋ*)/ω (m), which has no poles; zeros of g where the throw is
/// singular (Δ = 0 too) are not roots and are counted as rejected.

#include "massx/exchange.hpp"
#include "massx/roots.hpp"

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace massx {

/// sin u, 1 − cos u and Δ(u) of a flight u = ωτ, for evaluating many residuals at one u.
struct FlightTrig {
    double u, s, omc, delta;
    explicit FlightTrig(double u_);
};

/// Drift-stop residual g(u) for a throw at t_e with flight u/ω, given the thrower's and the
/// catcher's states at t_e (m). Smooth in u; zero at every drift-stopping flight.
[[nodiscard]] double drift_stop_residual(const State& thrower_te, const State& catcher_te,
                                         double dvx_star, double u, double omega);
[[nodiscard]] double drift_stop_residual(const State& thrower_te, const State& catcher_te,
                                         double dvx_star, const FlightTrig& flight, double omega);

/// Flights u (rad) in the window w of a throw at t_e whose exchange has C̄1 = 0 and whose
/// throw is not singular, strictly increasing, at most max_roots of them (roots.hpp's rules).
/// `step` is the scan step in u (rad). `rejected`, when given, receives the number of zeros of
/// g dropped as singular throws. `keep`, when given, decides whether a regular root counts
/// towards max_roots (the speed limit); it is called once per regular root, in order.
[[nodiscard]] std::vector<double> drift_stop_flights(
    const ExchangeProblem& p, double t_e, const RootWindow& w, std::size_t max_roots, double step,
    std::size_t* rejected = nullptr, const std::function<bool(double)>& keep = {});

/// Longest window accepted for a search (drift stop, optimisation, scenario files), in periods.
inline constexpr double max_window_periods = 100.0;

/// Default scan step in u, rad.
inline constexpr double drift_stop_step = 2.0 * pi / 256.0;

/// True when thrower and catcher coincide in the orbit plane (they differ only cross-track):
/// then every throw has C̄1 = 0 and the drift-stop condition constrains nothing.
[[nodiscard]] bool in_plane_coincident(const ExchangeProblem& p);

/// The reason given for a problem that is in_plane_coincident.
inline constexpr const char* coincident_reason =
    "degenerate: thrower and catcher coincide in the orbit plane (they differ only cross-track), "
    "so every throw stops the relative drift; C1bar = 0 constrains nothing";

enum class DriftStopStatus {
    ok,
    degenerate,        ///< in_plane_coincident: every catch time works
    no_root_in_window, ///< no drift-stopping catch time in the window
    system_drifts,     ///< both orbits closed asked for, but the system's centre of mass drifts
};

[[nodiscard]] std::string_view to_string(DriftStopStatus s);

/// What to search for. The window is t_m − t_e ∈ [flight_lo, flight_hi] (a root at
/// flight_lo = 0 is no flight and never counts).
struct DriftStopOptions {
    std::size_t max_roots = 3;
    double flight_lo = 0.0;                ///< s, ≥ 0
    std::optional<double> flight_hi;       ///< s; none: up to max_window_periods, stopping at
                                           ///< the end of the period holding the last root wanted
    std::optional<double> max_throw_speed; ///< m/s: a root with a faster throw is not a solution
};

struct DriftStopResult {
    DriftStopStatus status = DriftStopStatus::ok;
    std::string reason;                 ///< why, when status is not ok
    double flight_lo = 0.0;             ///< the window searched: t_m − t_e ∈ [flight_lo, flight_hi], s
    double flight_hi = 0.0;
    bool open_ended = false;            ///< no flight_hi was given: searched period by period
    std::size_t requested = 0;          ///< max_roots asked for
    std::size_t rejected_singular = 0;  ///< zeros of g dropped as singular throws
    std::size_t rejected_speed = 0;     ///< roots dropped because |δv| > max_throw_speed
    std::vector<ExchangeResult> solutions; ///< strictly increasing t_m
};

/// §2.1: the first max_roots catch times t_m with t_m − t_e in the window and C̄1 = 0.
/// Throws std::invalid_argument for a window that is not finite, starts below 0, ends before it
/// starts, or is longer than max_window_periods.
[[nodiscard]] DriftStopResult solve_drift_stop(const ExchangeProblem& p, double t_e,
                                               const DriftStopOptions& o);

/// The same with a window (0, flight_max] (flight_max ≤ 0: open-ended) and no speed limit.
[[nodiscard]] DriftStopResult solve_drift_stop(const ExchangeProblem& p, double t_e,
                                               std::size_t max_roots, double flight_max = 0.0);

/// §2.2: throws after which both satellites' orbits are closed (C1 = 0 for each). An exchange
/// conserves the mass-weighted C1 of the system, so this is possible only if system_c1 = 0
/// (the paper's case: the catcher at rest and the thrower's orbit closed); then the roots are
/// those of §2.1. Otherwise status system_drifts with the reason (and the window that would
/// have been searched).
[[nodiscard]] DriftStopResult solve_both_closed(const ExchangeProblem& p, double t_e,
                                                const DriftStopOptions& o);
[[nodiscard]] DriftStopResult solve_both_closed(const ExchangeProblem& p, double t_e,
                                                std::size_t max_roots, double flight_max = 0.0);

} // namespace massx
