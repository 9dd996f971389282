#pragma once
/// Formation safety of an exchange in CW: how close the bodies come.
///
/// Every minimum is found by root finding on the derivative of the squared distance,
/// d/dt ½|ρ|² = ρ·ρ̇, on the exact CW motion (roots.hpp: a scan at 40 samples per period, every
/// sign change refined by TOMS 748, double crossings by a golden-section search), then compared
/// with the window's ends; nothing is read off samples alone.
///
/// Passive safety is the separation in the radial–cross-track plane: how close thrower and
/// catcher would come if the along-track control failed (D'Amico & Montenbruck, "Proximity
/// operations of formation-flying spacecraft using an eccentricity/inclination vector
/// separation", JGCD 29(3), 2006). With u the argument of latitude of the reference point, the
/// relative motion after the catch is, in that paper's notation (a the orbit radius),
///     radial      z(u) = z̄ − a δe_x cos u − a δe_y sin u,
///     cross-track y(u) =      a δi_x sin u − a δi_y cos u,
/// and for z̄ = 0 (no drift) the smallest separation in that plane is
///     √2 a |δe·δi| / sqrt(δe² + δi² + |δe + δi| |δe − δi|):
/// largest when the vectors are parallel, zero when they are perpendicular.
/// Frame: the paper's (cw.hpp); units m, s.

#include "massx/exchange.hpp"

#include <optional>

namespace massx {

/// Horizon of the thrower–catcher minimum after the catch, in revolutions, unless asked.
inline constexpr double default_safety_revs = 10.0;
/// Largest horizon, revolutions (the scan is 40 samples per revolution).
inline constexpr double max_safety_revs = 1e4;

struct Approach {
    double t = 0.0;        ///< absolute time, s
    double distance = 0.0; ///< m
};

/// Passive safety of a relative orbit (a state, first body minus second).
struct PassiveSafety {
    /// The smallest separation in the radial–cross-track plane (over one period: that motion
    /// is periodic in CW) and when, first after the given time.
    Approach min_radial_cross_track;
    /// a·δe and a·δi (m; x, y components as above) and the angle between them (deg, 0..180;
    /// absent when one of them is zero). z̄ is the radial offset of a drifting relative orbit
    /// (0 without drift), m.
    Eigen::Vector2d de = Eigen::Vector2d::Zero(), di = Eigen::Vector2d::Zero();
    std::optional<double> ei_angle_deg;
    double radial_offset = 0.0;
};

struct Safety {
    double revs = 0.0;    ///< the horizon in revolutions
    double horizon = 0.0; ///< s after the catch
    /// Thrower–catcher, from the throw to `horizon` after the catch.
    Approach min_distance;
    /// Thrower − catcher after the catch, u from u0 at the problem's epoch.
    PassiveSafety passive;
    /// The payload's closest return to the thrower during the flight (a local minimum of their
    /// distance in (t_e, t_m)); absent when the payload only moves away from it.
    std::optional<Approach> payload_thrower;
    /// The payload's closest pass by the catcher before the catch (a local minimum of their
    /// distance in (t_e, t_m)); absent when it closes in all the way.
    std::optional<Approach> payload_catcher;
};

/// The closest approach of two bodies in CW motion over [t0, t1]: rel0 is the first body's state
/// minus the second's at t0 (paper frame). With `interior_only`, only local minima strictly inside
/// the window count (nullopt when there is none); otherwise the ends count too.
/// Throws std::invalid_argument for a window that is not finite or has t1 < t0.
[[nodiscard]] std::optional<Approach> closest_approach(const State& rel0, double t0, double t1,
                                                       double omega, bool interior_only = false);

/// Passive safety of the relative orbit through `rel` (paper frame) at absolute time t, where
/// the reference point's argument of latitude is u (rad).
[[nodiscard]] PassiveSafety passive_safety(const State& rel, double t, double omega, double u);

/// The thrower–catcher minimum of Safety::min_distance alone: from the throw t_e to `revs`
/// revolutions after the catch (r must be ok; revs in (0, max_safety_revs], not checked here).
/// What optimize's search.min_separation bounds.
[[nodiscard]] Approach min_thrower_catcher(const ExchangeProblem& p, const ExchangeResult& r,
                                           double revs = default_safety_revs);

/// The safety of the exchange r of problem p (r must be ok), with the thrower–catcher minimum
/// over `revs` revolutions after the catch; u0 is the reference point's argument of latitude
/// at the epoch (rad). Throws std::invalid_argument when r is not ok or revs is not in
/// (0, max_safety_revs], and InputError when the flight is longer than max_safety_revs
/// revolutions.
[[nodiscard]] Safety safety(const ExchangeProblem& p, const ExchangeResult& r,
                            double revs = default_safety_revs, double u0 = 0.0);

} // namespace massx
