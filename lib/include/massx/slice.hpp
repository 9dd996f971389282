#pragma once
/// The drift-stop residual on a slice of constant flight time (paper §2.1, §3), exactly.
///
/// The residual in terms of the relative state alone, (*), is derived in drift_stop.hpp.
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
/// Slices of constant throw time (t_e fixed, u varies): g(u) = α (1 − cos u) + β sin u +
/// γ u sin u (drift_stop.hpp, drift_stop_flight_form), bracketed at two levels (trig_forms.hpp).

#include "massx/drift_stop.hpp"
#include "massx/trig_forms.hpp"

#include <Eigen/Dense>

#include <cstddef>
#include <optional>
#include <vector>

namespace massx {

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
