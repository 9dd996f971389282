#pragma once
/// The drift-stop residual on a slice of constant flight time (paper §2.1, §3), exactly.
///
/// Derivation. drift_stop_residual (drift_stop.hpp) is, with s = sin u, Δ = 3u s − 8(1 − cos u),
///     g = −s w_x − 2(1 − cos u) w_z − Δ (ẋ_t + δẋ*)/ω,
///     w_x = δx + 6(s − u) δz + (4s − 3u) ẋ_c/ω − 2(1 − cos u) ż_c/ω,
///     w_z = (1 + 3(1 − cos u)) δz + 2(1 − cos u) ẋ_c/ω + s ż_c/ω,
/// where δx, δz, δẋ are the catcher's position and velocity less the thrower's at t_e. With
/// s² = (1 − cos 2u)/2 and (1 − cos u)² = 3/2 − 2 cos u + (cos 2u)/2 the terms in cos 2u and in
/// ż_c cancel, and what is left depends on the relative state alone:
///     g = −s δx + (6u s − 14(1 − cos u)) δz + Δ q,   q = (δẋ − δẋ*)/ω.          (*)
///
/// Slices of constant flight time (u fixed). On a CW orbit (eq. 5, time from the problem's
/// epoch, θ = ω (t_e − epoch)) δx, δz and δẋ are combinations of 1, sin θ, cos θ and θ, the
/// last only in δx (the secular term −3 C̄1 θ of the difference of the two orbits). So
///     g(θ) = a + b sin θ + c cos θ + d θ,   d = 3 s (C1_c − C1_t),
/// exactly, a, b, c, d depending on u. Its slope b cos θ − c sin θ + d = R cos(θ + φ) + d,
/// R = hypot(b, c), vanishes only where cos(θ + φ) = −d/R: at most two points per period, in
/// closed form, none when |d| ≥ R. Between two neighbouring such points g is strictly
/// monotone, so it has a root there exactly when it changes sign between them: every root of a
/// slice is bracketed, none can be missed, and a safeguarded Newton iteration refines each one
/// (g' is closed form; a step that leaves the bracket becomes a bisection, so it stays a bracket).
///
/// Slices of constant throw time (t_e fixed, u varies: solve-drift-stop's orientation). By (*)
///     g(u) = α (1 − cos u) + β sin u + γ u sin u,
///     α = −14 δz − 8 q,  β = −δx,  γ = 6 δz + 3 q,
/// and g(0) = 0. Its slope g' = (α + γ) sin u + (β + γ u) cos u has no closed-form zeros, but
/// h = g'/cos u = (α + γ) tan u + β + γ u has h' = (α + γ)/cos² u + γ, which vanishes only where
/// cos² u = −(α + γ)/γ: closed form. Between two neighbouring poles u = π/2 + kπ and zeros of
/// h', h is monotone and cos u has one sign, so g' has at most one zero there, bracketed by a
/// sign change of g' (finite everywhere); between neighbouring zeros of g', g is monotone. So
/// every root of g on such a slice is bracketed exactly too, at two levels. flight_form_roots
/// refines a zero u* of g' only where it can matter: where g changes sign over a level-2 piece
/// it has exactly one root there, and where g has one sign at both ends and u* is an extremum
/// away from 0, none.

#include "massx/drift_stop.hpp"

#include <Eigen/Dense>

#include <cstddef>
#include <optional>
#include <vector>

namespace massx {

/// f(θ) = a + b sin θ + c cos θ + d θ. Generic numerics: nothing here knows of orbits.
struct SinLinear {
    double a = 0.0, b = 0.0, c = 0.0, d = 0.0;
    [[nodiscard]] double operator()(double theta) const;
    [[nodiscard]] double slope(double theta) const; ///< f'(θ)
};

/// The points of (lo, hi) where f' = 0 and changes sign, increasing (f has a strict local
/// extremum there). Tangencies (|d| = R) do not split monotone pieces and are left out.
[[nodiscard]] std::vector<double> sin_linear_extrema(const SinLinear& f, double lo, double hi);

/// Every root of f on [lo, hi] (or (lo, hi] when include_lo is false), strictly increasing,
/// each once: f is evaluated at lo, hi and its extrema, and each monotone piece with a sign
/// change is refined by safeguarded Newton steps (f' in closed form) to full precision. A zero at an extremum that does not change sign (a double
/// root) is reported once. Adds the evaluations of f to *evaluations when given.
[[nodiscard]] std::vector<double> sin_linear_roots(const SinLinear& f, double lo, double hi,
                                                   bool include_lo = true,
                                                   std::size_t* evaluations = nullptr);

/// A root of f within `reach` of x0, by Newton's method from x0 with f' in closed form: found
/// when the iteration stays within reach and converges (a step below 4 ulps) in at most 8
/// steps; nullopt otherwise, and the caller brackets instead. For following a branch from a
/// close prediction. Adds the evaluations of f (with f') to *evaluations when given.
[[nodiscard]] std::optional<double> sin_linear_root_near(const SinLinear& f, double x0,
                                                         double reach,
                                                         std::size_t* evaluations = nullptr);

/// f(u) = α (1 − cos u) + β sin u + γ u sin u (f(0) = 0). Generic numerics.
struct FlightForm {
    double alpha = 0.0, beta = 0.0, gamma = 0.0;
    [[nodiscard]] double operator()(double u) const;
    [[nodiscard]] double slope(double u) const; ///< f'(u)
};

/// The points of (lo, hi) where f' = 0, increasing: every point where f' changes sign is among
/// them (f is monotone between neighbours), found by the two-level bracketing above.
[[nodiscard]] std::vector<double> flight_form_extrema(const FlightForm& f, double lo, double hi,
                                                      std::size_t* evaluations = nullptr);

/// Every root of f on [lo, hi] (or (lo, hi] when include_lo is false), strictly increasing,
/// each once, by the same rules as sin_linear_roots.
[[nodiscard]] std::vector<double> flight_form_roots(const FlightForm& f, double lo, double hi,
                                                    bool include_lo = true,
                                                    std::size_t* evaluations = nullptr);

/// The same for a FlightForm.
[[nodiscard]] std::optional<double> flight_form_root_near(const FlightForm& f, double x0,
                                                          double reach,
                                                          std::size_t* evaluations = nullptr);

/// The drift-stop residual g of drift_stop.hpp on slices of constant flight time or of constant
/// throw time, for one problem: the coefficients of the relative state are computed once, those
/// of a slice in a few dozen operations.
class DriftStopSlices {
  public:
    explicit DriftStopSlices(const ExchangeProblem& p);

    /// g on the slice of flight `flight`, as a function of θ = ω (t_e − epoch): equal to
    /// drift_stop_residual(thrower_state(p, t_e), catcher_state(p, t_e), drift_stop_dvx(p),
    /// flight, ω) up to rounding, m.
    [[nodiscard]] SinLinear at(const FlightTrig& flight) const;

    /// g on the slice of throw time t_e, as a function of u = ωτ (the same residual), m.
    [[nodiscard]] FlightForm at_throw(double t_e) const;

    [[nodiscard]] double theta(double t_e) const { return omega_ * (t_e - epoch_); }
    [[nodiscard]] double time(double theta) const { return epoch_ + theta / omega_; }

  private:
    double omega_, epoch_;
    /// δx, δz (catcher less thrower) and q = (δẋ − δẋ*)/ω over (1, sin θ, cos θ, θ), m.
    Eigen::Vector4d drx_, drz_, q_;
};

} // namespace massx
