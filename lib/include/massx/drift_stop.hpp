#pragma once
/// Stopping the relative drift (paper §2.1) and closing both orbits (§2.2).
///
/// C̄1 = 0 holds exactly when the along-track ejection velocity equals the closed-form δẋ*
/// (exchange.hpp). δẋ(t_m) has poles where Δ = 0, so roots are bracketed on the smooth
/// function g(u) = Δ(u)·(δẋ(u) − δẋ*)/ω (m), which has no poles; zeros of g where the throw is
/// singular (Δ = 0 too) are not roots and are counted as rejected.

#include "massx/exchange.hpp"

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace massx {

/// Zeros of a continuous f in (lo, hi], increasing: samples every `step`, brackets each sign
/// change and refines it (TOMS 748); where |f| has a local minimum between samples without a
/// sign change, a golden-section search looks for a double crossing. At most max_roots.
/// Counts every evaluation of f in *evaluations when given.
[[nodiscard]] std::vector<double> bracket_roots(const std::function<double(double)>& f, double lo,
                                                double hi, double step, std::size_t max_roots,
                                                std::size_t* evaluations = nullptr);

/// The same from samples already taken: fs[i] = f(xs[i]), xs increasing; roots in
/// (xs.front(), xs.back()]. f is called only to refine brackets and look for double crossings.
[[nodiscard]] std::vector<double> bracket_sampled(const std::function<double(double)>& f,
                                                  std::vector<double> xs, std::vector<double> fs,
                                                  std::size_t max_roots,
                                                  std::size_t* evaluations = nullptr);

/// Golden-section search for a minimum of f on [a, b] until the bracket is narrower than tol
/// (at most max_iter steps); returns the better of the last two interior points.
[[nodiscard]] double golden_section_min(const std::function<double(double)>& f, double a, double b,
                                        double tol, int max_iter);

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

/// Flights u ∈ (u_lo, u_hi] (rad) of a throw at t_e whose exchange has C̄1 = 0 and whose throw
/// is not singular, in increasing order, at most max_roots of them. `step` is the scan step in
/// u (rad); tangential double roots between samples are caught by a local-minimum check.
/// `rejected`, when given, receives the number of zeros of g dropped as singular throws.
[[nodiscard]] std::vector<double> drift_stop_flights(const ExchangeProblem& p, double t_e,
                                                     double u_lo, double u_hi,
                                                     std::size_t max_roots, double step,
                                                     std::size_t* rejected = nullptr);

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

struct DriftStopResult {
    DriftStopStatus status = DriftStopStatus::ok;
    std::string reason;                  ///< why, when status is not ok
    double flight_max = 0.0;             ///< the window searched: t_m − t_e ∈ (0, flight_max], s
    std::size_t rejected_singular = 0;   ///< zeros of g dropped as singular throws
    std::vector<ExchangeResult> solutions; ///< in increasing t_m
};

/// §2.1: the first max_roots catch times t_m ∈ (t_e, t_e + flight_max] with C̄1 = 0. When
/// flight_max ≤ 0, searches period by period up to 100 periods until max_roots are found.
[[nodiscard]] DriftStopResult solve_drift_stop(const ExchangeProblem& p, double t_e,
                                               std::size_t max_roots, double flight_max = 0.0);

/// §2.2: throws after which both satellites' orbits are closed (C1 = 0 for each). An exchange
/// conserves the mass-weighted C1 of the system, so this is possible only if system_c1 = 0
/// (the paper's case: the catcher at rest and the thrower's orbit closed); then the roots are
/// those of §2.1. Otherwise status system_drifts with the reason.
[[nodiscard]] DriftStopResult solve_both_closed(const ExchangeProblem& p, double t_e,
                                                std::size_t max_roots, double flight_max = 0.0);

} // namespace massx
