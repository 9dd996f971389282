#pragma once
/// The optimisation problems of paper §3, subject to C̄1 = 0 (no relative drift afterwards):
///   closest  Φ1 = (Ā − A)² + (B̄ − B)²  (A, B of the initial relative orbit, or the window's
///            closest_target), m²
///   min-dv   Φ2 = |δv|², (m/s)²
///   min-time Φ3 = t_m − t_e, s
/// over a window of throw times t_e and flight times τ = t_m − t_e, optionally with |δv| ≤ v.
///
/// Global search: the feasible set g(t_e, τ) = 0 (drift_stop.hpp) is found exactly on slices of
/// constant τ and of constant t_e, 48 of each per period of the window, window edges included
/// (slice.hpp: on each slice g has a closed form whose monotone pieces are known, so every root
/// on a slice is bracketed and none is missed). The roots are linked into branches, every
/// discrete local minimum along a branch is refined along its branch: the objective's
/// derivative along C̄1 = 0 (implicit differentiation, closed form) is bracketed by a walk
/// downhill and its zero solved by regula falsi, every point of the walk exactly on C̄1 = 0
/// (its slice's root). Where that does not apply (a separation bound; the walk leaves a speed
/// limit; the branch does not behave as one curve) an equality-constrained local solver
/// refines it instead (nlp.hpp, NLopt LD_SLSQP with analytic gradients), projected back onto
/// C̄1 = 0 to machine precision. Every result is verified, then checked along its branch (a
/// walk downhill along C̄1 = 0, repeated until the point has no better neighbour). The result lists every local optimum
/// found. With a separation bound (w.min_separation), only samples that keep it count, SLSQP
/// holds it as an inequality and the walk along the branch stops where the branch leaves it.
/// What is exact and what is still sampled: docs/performance.md, "Why no branch is missed".
/// The walk along C̄1 = 0 (following, refining along and verifying along a branch) is the
/// generic implicit_curve.hpp; optimize.cpp supplies the drift-stop curve's slices to it.

#include "massx/drift_stop.hpp"
#include "massx/nlp.hpp"
#include "massx/safety.hpp"

#include <algorithm>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace massx {

enum class Objective { closest, min_dv, min_time };

/// Longest horizon of search.min_separation, revolutions: every sample and every step of the
/// local solver scans the horizon at 40 samples per revolution (safety.hpp), so the search
/// costs about this many times more than without the bound.
inline constexpr double max_separation_revs = 100.0;

[[nodiscard]] std::string_view to_string(Objective o);
[[nodiscard]] std::optional<Objective> parse_objective(std::string_view name);

/// Sizes of a relative orbit to stay close to (eq. (6)'s A and B), m.
struct ShapeTarget {
    double A = 0.0, B = 0.0;
};

struct SearchWindow {
    double te_lo = 0.0, te_hi = 0.0;         ///< throw time, absolute s
    double flight_lo = 0.0, flight_hi = 0.0; ///< τ = t_m − t_e, s (flight_lo ≥ 0)
    std::optional<double> max_throw_speed;   ///< |δv| ≤ this, m/s
    /// The thrower–catcher distance stays ≥ this from the throw to separation_revs revolutions
    /// after the catch (safety.hpp, min_thrower_catcher), m.
    std::optional<double> min_separation;
    double separation_revs = default_safety_revs; ///< the horizon of min_separation
    /// closest: the A, B that Φ1 measures from (finite, >= 0); without it the initial relative
    /// orbit's (paper §3). A keep aims at its formation's starting sizes (keep.hpp).
    std::optional<ShapeTarget> closest_target;
    /// σ_max(Φ_rv(τ)) ≤ this (throw.hpp's ThrowConditioning::miss_per_dv: the largest miss per
    /// unit δv error), m per m/s; a function of τ alone, so it bounds the flight time
    std::optional<double> max_miss_sensitivity;
};

/// One orbital period from the epoch for t_e, (0, one period] for τ, no speed or separation
/// limit.
[[nodiscard]] SearchWindow default_window(const ExchangeProblem& p);

/// Throws std::invalid_argument naming the bound when the window is empty or not finite.
void validate(const SearchWindow& w);

/// Objective, constraint and speed at (t_e, τ) with their gradients in (t_e, τ).
struct ThrowEvaluation {
    bool ok = false;      ///< the throw exists (not singular)
    double value = 0.0;   ///< Φ in its units
    double c1bar = 0.0;   ///< C̄1 after the exchange, m
    double speed2 = 0.0;  ///< |δv|², (m/s)²
    Eigen::Vector2d d_value = Eigen::Vector2d::Zero(), d_c1bar = Eigen::Vector2d::Zero(),
                    d_speed2 = Eigen::Vector2d::Zero();
};

[[nodiscard]] ThrowEvaluation evaluate(const ExchangeProblem& p, Objective o, double t_e,
                                       double flight_time);

/// The local program that the search refines each start point with (nlp.hpp), at (t_e, τ):
///   f    = k Φ, with k making Φ of order one (1/(A² + B² + 1) for closest, 1/(ωL)² for min-dv,
///          ω for min-time; A, B of the initial relative orbit or w.closest_target,
///          L = length_scale(p)),
///   eq   = {C̄1 / L},
///   ineq = {|δv|² / v² − 1} with a speed limit v (w.max_throw_speed), then
///          {1 − s / d} with a separation bound d (w.min_separation; s the thrower–catcher
///          minimum, safety.hpp; its gradient by Danskin's theorem: the derivative of the
///          distance at the minimising time, that time held fixed or moving with the event it
///          sits on, by central differences), then
///          {σ_max(τ) / k − 1} with a miss-sensitivity bound k (w.max_miss_sensitivity; its
///          gradient miss_per_dv_rate, throw.hpp),
/// gradients with respect to the solver's variables x = ω (t_e − w.te_lo, τ) (dimensionless,
/// bounds [0, ω (w.te_hi − w.te_lo)] × [ω w.flight_lo, ω w.flight_hi]). Where no throw exists
/// (a singular flight) f and every constraint are a large penalty with zero gradients.
[[nodiscard]] Fitness drift_stop_fitness(const ExchangeProblem& p, Objective o,
                                         const SearchWindow& w, double t_e, double flight_time);

enum class OptimizeStatus {
    ok,
    infeasible, ///< no throw in the window stops the drift (within the speed limit)
    no_minimum, ///< the objective has an infimum in the window that no throw attains
    degenerate, ///< in_plane_coincident: C̄1 = 0 everywhere, not a curve
};

[[nodiscard]] std::string_view to_string(OptimizeStatus s);

struct Optimum {
    ExchangeResult exchange;
    double value = 0.0;
    double constraint_violation = 0.0;     ///< |C̄1|, m
    std::vector<std::string> active_bounds; ///< "t_e.lo", "t_e.hi", "flight_time.lo", ...
};

/// Why a search window holds no drift-stopping throw, found by relaxing each bound in turn
/// (the speed limit and the separation dropped: does the window hold any? then each restored
/// alone), with the nearest values that are reachable.
struct Infeasibility {
    /// What binds, in order: "t_e" (no throw time of the window has a drift-stopping flight
    /// within the flight horizon), "flight_time" (the window's flights hold none, flights
    /// outside it do), "max_throw_speed", "min_separation" (each alone, or both together when
    /// neither alone does), "max_miss_sensitivity". Empty: none does (the roots found did not verify to precision).
    std::vector<std::string> binding;
    /// Whether `what` ("t_e", "flight_time", ...) is among `binding`.
    [[nodiscard]] bool binds(std::string_view what) const {
        return std::find(binding.begin(), binding.end(), what) != binding.end();
    }
    /// The flight window relaxed to (0, horizon]: the nearest drift-stopping flights below
    /// flight_lo and above flight_hi from throws in the t_e window (sampled on the slices of
    /// constant t_e: each is a real throw), s.
    std::optional<double> flight_below, flight_above;
    double flight_horizon = 0.0; ///< s, the horizon they were searched to
    /// No flight up to the horizon from the t_e window: the first throw time after it that has
    /// one (sampled), s.
    std::optional<double> t_e_from;
    /// The least |δv| of the drift-stopping throws in the window (exact: min-dv), keeping the
    /// separation bound when that alone can be kept, m/s.
    std::optional<double> cheapest_speed;
    bool cheapest_keeps_separation = false; ///< cheapest_speed honours min_separation
    /// The largest thrower–catcher minimum distance among the sampled drift-stopping throws of
    /// the window (within the speed limit when any is), m: a lower bound of the best, reached
    /// by a real throw.
    std::optional<double> widest_separation;
    bool widest_within_speed = false; ///< widest_separation honours max_throw_speed
    /// The least σ_max(Φ_rv) of the sampled drift-stopping flights of the window, m per m/s;
    /// above max_miss_sensitivity, binding holds "max_miss_sensitivity" (checked first).
    std::optional<double> least_miss_sensitivity;
};

/// The scenario keys a no-answer message names (the campaign's differ from search's; an empty
/// t_e: the throw times are not the user's).
struct BoundNames {
    std::string t_e = "search.t_e", flight_time = "search.flight_time",
                max_throw_speed = "search.max_throw_speed", min_separation = "search.min_separation",
                max_miss_sensitivity = "search.max_miss_sensitivity";
};

/// The one-line reason of an infeasible search over w: what binds, the reachable values, and
/// the key to change.
[[nodiscard]] std::string describe(const Infeasibility& d, const SearchWindow& w,
                                   const BoundNames& names = {});

struct OptimizeResult {
    OptimizeStatus status = OptimizeStatus::ok;
    std::string reason;
    std::optional<Infeasibility> infeasibility; ///< status infeasible: what binds
    Objective objective = Objective::min_dv;
    SearchWindow window;
    std::vector<Optimum> optima; ///< distinct local optima, best first
    std::size_t branches = 0;    ///< branches of C̄1 = 0 seen along slices of constant t_e
    std::size_t samples = 0;     ///< feasible roots found on the slices
    std::size_t evaluations = 0; ///< residual and exchange evaluations (a slice's closed form
                                 ///< counts once per point; one per distinct point SLSQP asks for)
    std::size_t throw_evaluations = 0; ///< of those, full throws (a throw solved with its
                                       ///< gradients; about 25 times a slice point's cost)
    std::size_t local_solves = 0; ///< start points refined (along the branch or by SLSQP)
    std::size_t slsqp_solves = 0; ///< of those, refined by SLSQP (the one-dimensional
                                  ///< refinement along the branch did not apply)
    std::size_t corrected = 0;   ///< refined points that the check along the branch improved
};

/// Solves the problem globally over the window.
[[nodiscard]] OptimizeResult optimize(const ExchangeProblem& p, Objective o,
                                      const SearchWindow& w);

} // namespace massx
