#include "massx/slice.hpp"

#include <cmath>

namespace massx {

namespace {
/// A state component over (1, sin θ, cos θ, θ), θ = ω (t − epoch), from constants C taken at
/// the epoch (eq. 5 and 7; C at indices 0..5 = C1..C6).
Eigen::Vector4d x_of(const Constants& k) { return {k[3], 2.0 * k[2], 2.0 * k[1], -3.0 * k[0]}; }
Eigen::Vector4d z_of(const Constants& k) { return {2.0 * k[0], k[1], -k[2], 0.0}; }
Eigen::Vector4d vx_of(const Constants& k) { return {-3.0 * k[0], -2.0 * k[1], 2.0 * k[2], 0.0}; }
} // namespace

DriftStopSlices::DriftStopSlices(const ExchangeProblem& p) : omega_(p.omega), epoch_(p.epoch) {
    // constants with the time origin at the epoch: the slice variable θ stays small and C4
    // carries no 3 C1 ω epoch
    const Constants d = constants_from_state(p.catcher.state, 0.0, p.omega) -
                        constants_from_state(p.thrower.state, 0.0, p.omega);
    drx_ = x_of(d);
    drz_ = z_of(d);
    q_ = vx_of(d);
    q_[0] -= drift_stop_dvx(p) / p.omega;
}

SinLinear DriftStopSlices::at(const FlightTrig& f) const {
    // g = −s δx + (6u s − 14(1 − cos u)) δz + Δ q, term by term (slice.hpp (*))
    const Eigen::Vector4d g = -f.s * drx_ + (6.0 * f.u * f.s - 14.0 * f.omc) * drz_ + f.delta * q_;
    return {g[0], g[1], g[2], g[3]};
}

FlightForm DriftStopSlices::at_throw(double t_e) const {
    const double th = theta(t_e);
    const Eigen::Vector4d basis(1.0, std::sin(th), std::cos(th), th);
    return drift_stop_flight_form(drx_.dot(basis), drz_.dot(basis), q_.dot(basis));
}

} // namespace massx
