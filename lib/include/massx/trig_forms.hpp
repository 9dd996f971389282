#pragma once
/// Roots of two closed forms of one variable, exactly: every root on an interval is bracketed
/// between known points where the function is monotone, and none can be missed.
///
/// Generic numerics (nothing here knows of orbits); the drift-stop residual takes these forms on
/// slices of constant flight time and of constant throw time (slice.hpp, drift_stop.hpp).
///
///   f(θ) = a + b sin θ + c cos θ + d θ. Its slope b cos θ − c sin θ + d = R cos(θ + φ) + d,
///   R = hypot(b, c), vanishes only where cos(θ + φ) = −d/R: at most two points per period, in
///   closed form, none when |d| ≥ R. Between two neighbouring such points f is strictly
///   monotone, so it has a root there exactly when it changes sign between them.
///
///   f(u) = α (1 − cos u) + β sin u + γ u sin u, f(0) = 0. Its slope
///   f' = (α + γ) sin u + (β + γ u) cos u has no closed-form zeros, but h = f'/cos u =
///   (α + γ) tan u + β + γ u has h' = (α + γ)/cos² u + γ, which vanishes only where
///   cos² u = −(α + γ)/γ: closed form. Between two neighbouring poles u = π/2 + kπ and zeros of
///   h', h is monotone and cos u has one sign, so f' has at most one zero there, bracketed by a
///   sign change of f' (finite everywhere); between neighbouring zeros of f', f is monotone. So
///   every root is bracketed exactly too, at two levels. flight_form_roots refines a zero u* of
///   f' only where it can matter: where f changes sign over a level-2 piece it has exactly one
///   root there, and where f has one sign at both ends and u* is an extremum away from 0, none.
///
/// Each monotone piece with a sign change is refined by safeguarded Newton (f' in closed form;
/// a step that leaves the bracket becomes a bisection, so it stays a bracket).

#include "massx/cw.hpp"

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

} // namespace massx
