#pragma once
/// Stopping the relative drift (paper §2.1) and closing both orbits (§2.2).
///
/// C̄1 = 0 holds exactly when the along-track ejection velocity equals the closed-form δẋ*
/// (exchange.hpp). δẋ(t_m) has poles where Δ = 0, so roots are bracketed on the smooth
/// function g(u) = Δ(u)·(δẋ(u) − δẋ*)/ω (m), which has no poles; zeros of g where the throw is
/// singular (Δ = 0 too) are not roots and are counted as rejected.
///
/// Derivation. drift_stop_residual (below) is, with s = sin u, Δ = 3u s − 8(1 − cos u),
///     g = −s w_x − 2(1 − cos u) w_z − Δ (ẋ_t + δẋ*)/ω,
///     w_x = δx + 6(s − u) δz + (4s − 3u) ẋ_c/ω − 2(1 − cos u) ż_c/ω,
///     w_z = (1 + 3(1 − cos u)) δz + 2(1 − cos u) ẋ_c/ω + s ż_c/ω,
/// where δx, δz, δẋ are the catcher's position and velocity less the thrower's at t_e. With
/// s² = (1 − cos 2u)/2 and (1 − cos u)² = 3/2 − 2 cos u + (cos 2u)/2 the terms in cos 2u and in
/// ż_c cancel, and what is left depends on the relative state alone:
///     g = −s δx + (6u s − 14(1 − cos u)) δz + Δ q,   q = (δẋ − δẋ*)/ω.          (*)
/// (slice.hpp: on slices of constant flight time this is a + b sin θ + c cos θ + d θ in the
/// throw time.)
///
/// Slices of constant throw time (t_e fixed, u varies: solve-drift-stop's orientation). By (*)
///     g(u) = α (1 − cos u) + β sin u + γ u sin u,
///     α = −14 δz − 8 q,  β = −δx,  γ = 6 δz + 3 q,
/// and g(0) = 0. Its slope g' = (α + γ) sin u + (β + γ u) cos u has no closed-form zeros, but
/// h = g'/cos u = (α + γ) tan u + β + γ u has h' = (α + γ)/cos² u + γ, which vanishes only where
/// cos² u = −(α + γ)/γ: closed form. Between two neighbouring poles u = π/2 + kπ and zeros of
/// h', h is monotone and cos u has one sign, so g' has at most one zero there, bracketed by a
/// sign change of g' (finite everywhere); between neighbouring zeros of g', g is monotone. So
/// every root of g on such a slice is bracketed exactly, at two levels. flight_form_roots
/// (trig_forms.hpp) refines a zero u* of g' only where it can matter: where g changes sign over
/// a level-2 piece it has exactly one root there, and where g has one sign at both ends and u*
/// is an extremum away from 0, none. drift_stop_flights (solve-drift-stop) finds the roots of a
/// throw time this way: nothing is sampled.

#include "massx/exchange.hpp"
#include "massx/roots.hpp"
#include "massx/trig_forms.hpp"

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

/// The residual on the slice of throw time t_e, as a function of u, in closed form (above):
/// α (1 − cos u) + β sin u + γ u sin u with α = −14 δz − 8 q, β = −δx, γ = 6 δz + 3 q (δ the
/// catcher less the thrower at t_e, q = (δẋ − δẋ*)/ω). Equal to drift_stop_residual of the same
/// states up to rounding, m.
[[nodiscard]] FlightForm drift_stop_flight_form(const State& thrower_te, const State& catcher_te,
                                                double dvx_star, double omega);
/// The same from δx, δz and q = (δẋ − δẋ*)/ω of the relative state at t_e, m.
[[nodiscard]] FlightForm drift_stop_flight_form(double dx, double dz, double q);

/// Flights u (rad) in the window w of a throw at t_e whose exchange has C̄1 = 0 and whose
/// throw is not singular, strictly increasing, at most max_roots of them, with roots.hpp's
/// rules (each root once, a root a hair outside an included end reported at the end). Every
/// root of g on the window is found exactly (drift_stop_flight_form, flight_form_roots), one
/// period of u at a time until max_roots are found. `rejected`, when given, receives the
/// number of zeros of g dropped as singular throws. `keep`, when given, decides whether a
/// regular root counts towards max_roots (the speed limit); it is called once per regular root,
/// in order. Throws std::invalid_argument for a window that is not finite or ends before it
/// starts.
[[nodiscard]] std::vector<double> drift_stop_flights(
    const ExchangeProblem& p, double t_e, const RootWindow& w, std::size_t max_roots,
    std::size_t* rejected = nullptr, const std::function<bool(double)>& keep = {});

/// Longest window accepted for a search (drift stop, optimisation, scenario files), in periods.
inline constexpr double max_window_periods = 100.0;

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
    /// m per m/s: a root whose throw has a larger σ_max(Φ_rv) (ThrowConditioning::miss_per_dv,
    /// throw.hpp) is not a solution
    std::optional<double> max_miss_sensitivity;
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
    std::size_t rejected_sensitivity = 0; ///< roots dropped because miss_per_dv > max_miss_sensitivity
    std::optional<double> slowest_dropped_speed; ///< the least |δv| of those, m/s
    /// No root in a window and none dropped for speed: the nearest drift-stopping flights
    /// below flight_lo and above flight_hi, within two periods of the window, s.
    std::optional<double> flight_below, flight_above;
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
