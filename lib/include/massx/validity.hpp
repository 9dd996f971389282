#pragma once
/// Where the linear (Clohessy–Wiltshire) model stops meaning anything, as warnings.
///
/// CW keeps the first-order term of the gravity difference between a body at ρ from the
/// reference point and the reference point itself; the next term is smaller by ~ (3/2) ρ/r
/// (r the orbit radius), and the curvature of the orbit neglected by the rectilinear frame is
/// of the same order. At ρ = 1% of r the model's accelerations are off by ~1.5%, and over one
/// revolution a position of size ρ is off by about as much: a 1% bound is where a result stops
/// being a plan and becomes an estimate. A throw speed that is 1% of the orbital speed ω r
/// takes the payload ~ δv/ω = 1% of r away, the same bound seen from the velocity.
///
/// Every warning names the quantity, its value and the threshold.

#include "massx/exchange.hpp"

#include <string>
#include <vector>

namespace massx {

struct Warning {
    std::string quantity; ///< e.g. "max_distance_from_reference", "throw_speed"
    double value = 0.0;
    double threshold = 0.0;
    std::string message; ///< one sentence, with units
};

/// Largest distance from the reference point, as a fraction of the orbit radius, in CW.
inline constexpr double cw_max_distance_fraction = 0.01;
/// Largest throw speed |δv|, as a fraction of the orbital speed ω r.
inline constexpr double cw_max_speed_fraction = 0.01;

/// The largest distance from the reference point of thrower, payload and catcher from the
/// epoch (or t_e, when earlier) through one period after the catch (m), sampled at 400 per
/// period and at each event (an underestimate by at most ~3e-5 relative).
[[nodiscard]] double max_distance_from_reference(const ExchangeProblem& p, const ExchangeResult& r);

/// An upper bound on max_distance_from_reference from the constants of each leg in closed
/// form (|x| ≤ 2A + |C4 − 3C1ωt|, |y| ≤ B, |z| ≤ 2|C1| + A): when it is below the threshold no
/// sampling is needed.
[[nodiscard]] double max_distance_bound(const ExchangeProblem& p, const ExchangeResult& r);

/// The warnings for one exchange on a reference orbit of radius orbit_radius (m); `label`
/// prefixes each message (e.g. "root 2: "). Empty when the exchange is well inside the model.
[[nodiscard]] std::vector<Warning> cw_validity(const ExchangeProblem& p, const ExchangeResult& r,
                                               double orbit_radius, const std::string& label = "");

} // namespace massx
