#pragma once
/// Campaigns (issue 14): a sequence of exchanges in CW, the payload going back and forth.
///
/// The two satellites keep their names: satellite 0 is the problem's thrower, which holds the
/// payload at the epoch, satellite 1 its catcher. Every exchange is made by whichever satellite
/// holds the payload, towards the other one, and the masses follow the payload: the thrower of
/// an exchange has its bare mass, the catcher its bare mass, and after the catch the catcher
/// carries the payload. Each exchange is exchange() (exchange.hpp) of the problem made of the
/// two satellites' states at the previous catch (at the epoch for the first one), roles swapped
/// when the payload changed hands. The relative orbit is always satellite 0 minus satellite 1
/// (each with the payload when it holds it), whatever the direction of the last throw.
///
/// reshape: the cheapest sequence of at most max_exchanges exchanges (Σ|δv_i|) that takes the
/// relative orbit to a target size A, B with zero drift (C1 = 0), optionally with its phases,
/// subject to a shortest gap from a catch to the next throw, a flight-time window, a throw-speed
/// limit and a horizon. One nonlinear program per number of exchanges k over the 2k event times
/// (nlp.hpp, SLSQP; exact gradients from campaign_sensitivity), started from every point of a
/// deterministic grid on the simplex of the event times, every result re-flown by fly_campaign
/// and verified.
/// Strategy and limits: docs/campaign.md. Frame: the paper's (cw.hpp). Units: kg, m, m/s, s.

#include "massx/exchange.hpp"

#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace massx {

/// Most exchanges a reshape plans (a grid of starts in 2k dimensions stops being a search
/// beyond this).
inline constexpr int max_campaign_exchanges = 4;

/// Longest horizon of a reshape, periods of the reference orbit (the grid of starts is spread
/// over it).
inline constexpr double max_campaign_horizon_periods = 20.0;

/// The throw and the catch time of one exchange, absolute s.
struct ExchangeTimes {
    double t_e = 0.0, t_m = 0.0;
};

/// One exchange of a campaign, as flown.
struct CampaignStep {
    int from = 0, to = 1;   ///< throwing and catching satellite (0: the problem's thrower)
    ExchangeProblem problem; ///< the exchange's own problem (epoch: the previous catch)
    ExchangeResult result;   ///< exchange(problem, t_e, t_m): states, δv, momentum bookkeeping
    Vec3 dv_from = Vec3::Zero(); ///< the throwing satellite's velocity change at t_e, m/s
    Vec3 dv_to = Vec3::Zero();   ///< the catching satellite's velocity change at t_m, m/s
    Constants after = Constants::Zero(); ///< relative constants (satellite 0 − 1) after the catch
};

/// A sequence of exchanges flown from the problem's epoch.
struct CampaignFlight {
    /// Every throw reaches its catcher, within the limits of exchange.hpp. Else `reason` (a
    /// singular flight, or a satellite sent beyond max_position or max_separation by an earlier
    /// throw), and the steps stop before that exchange.
    bool ok = true;
    std::string reason;
    std::vector<CampaignStep> steps;
    Constants initial = Constants::Zero(); ///< relative constants at the epoch
    Constants final = Constants::Zero();   ///< after the last catch (initial when no step)
    int holder = 0;        ///< who holds the payload at the end
    double total_dv = 0.0; ///< Σ|δv_i|, m/s
};

/// Flies the exchanges in order. Throws std::invalid_argument when a time is not finite, a catch
/// is not after its throw, or a throw is before the previous catch; the problem is validated as
/// exchange() does (ProblemError).
[[nodiscard]] CampaignFlight fly_campaign(const ExchangeProblem& p,
                                          std::span<const ExchangeTimes> times);

/// Most event times of a campaign_sensitivity: a throw and a catch per exchange.
inline constexpr int max_campaign_events = 2 * max_campaign_exchanges;

/// ∂(something)/∂(event times): one column per event time, in the order t_e1, t_m1, t_e2, ...
template <int Rows>
using EventJacobian = Eigen::Matrix<double, Rows, Eigen::Dynamic, 0, Rows, max_campaign_events>;

/// Where a campaign ends and how it moves with its event times.
struct CampaignSensitivity {
    /// As CampaignFlight::ok (fly_campaign says why not); nothing below is set unless ok.
    bool ok = true;
    Constants final = Constants::Zero(); ///< relative constants (0 − 1) after the last catch, m
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, max_campaign_exchanges, 1> speeds; ///< |δv_i|, m/s
    /// The derivatives below are set. False when they were not asked for, or when a flight is
    /// within sensitivity_flight_tolerance of a multiple of half a period (there the throw keeps
    /// δẏ = 0 rather than solving eq. (8) out of plane, and has no derivative in closed form).
    bool has_gradient = false;
    EventJacobian<6> dfinal_dt; ///< ∂final/∂t_j, m/s
    /// (i, j): ∂|δv_i|/∂t_j, m/s²
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_campaign_exchanges,
                  max_campaign_events>
        dspeeds_dt;
};

/// |sin u| of a flight u = ω(t_m − t_e) at or below which campaign_sensitivity gives no
/// derivatives (solve_throw's out-of-plane singularity is below 3e-9 for u ≤ 2π).
inline constexpr double sensitivity_flight_tolerance = 1e-8;

/// The end of fly_campaign(p, times) (the same up to rounding) and, with `gradient`, its
/// derivatives in every event time by the chain rule through the exchanges: the CW propagation
/// between events (dΦ(τ)/dτ = F Φ(τ), eq. 1), each throw of eq. (8) linear in the two states at
/// its throw plus its ∂δv/∂t_m (throw.hpp), the momentum of the throw and the catch, and the
/// constants of eq. (4) (dC/dt = −K F s along a free trajectory). It builds no ExchangeResult:
/// reshape's search evaluates it at every point and verifies its answers with fly_campaign.
/// Throws as fly_campaign does, and std::invalid_argument beyond max_campaign_exchanges.
[[nodiscard]] CampaignSensitivity campaign_sensitivity(const ExchangeProblem& p,
                                                       std::span<const ExchangeTimes> times,
                                                       bool gradient = true);

/// The motion of both satellites (named "thrower" and "catcher" as in the problem) and of the
/// payload in flight, from the epoch to one period after the last catch, every `step` seconds
/// and at each event (twice: before and after), plus "relative" (satellite 0 − satellite 1) every
/// `step` seconds. Throws std::invalid_argument if the flight is not ok or step is not positive
/// or gives more than max_samples per body.
[[nodiscard]] std::vector<BodySample> campaign_trajectory(const ExchangeProblem& p,
                                                          const CampaignFlight& f, double step);

/// Standard gravity, m/s² (CGPM 1901), for specific impulses in s.
inline constexpr double standard_gravity = 9.80665;

/// Propellant a thruster of specific impulse `isp` (s) burns to give `initial_mass` (kg) a
/// velocity change dv (m/s), by the rocket equation: m (1 − exp(−dv / (g0 Isp))), kg.
[[nodiscard]] double propellant_mass(double initial_mass, double dv, double isp);

/// The limits every exchange of a campaign obeys.
struct CampaignLimits {
    double min_gap = 0.0;   ///< s, shortest time from a catch to the next throw
    double flight_lo = 0.0; ///< s, t_m − t_e ≥ flight_lo (and > 0)
    double flight_hi = 0.0; ///< s, t_m − t_e ≤ flight_hi
    double horizon = 0.0;   ///< s: every throw and catch in [epoch, epoch + horizon]
    double max_throw_speed = std::numeric_limits<double>::infinity(); ///< |δv_i| ≤ this, m/s
};

/// Throws std::invalid_argument naming the field when a limit is not finite (the speed may be
/// +∞), negative, or the flight window is empty or not inside the horizon.
void validate(const CampaignLimits& lim);

/// The relative orbit wanted: size and zero drift, optionally the phases (eq. 6).
struct ReshapeTarget {
    double A = 0.0, B = 0.0;        ///< m, ≥ 0
    std::optional<double> phi, psi; ///< rad: C2 = A cos φ, C3 = A sin φ; C5 = B sin ψ, C6 = B cos ψ
};

/// The target's conditions at constants C, m, each wanted 0: C1; then A: |(C2, C3)| − A, or
/// C2 − A cos φ and C3 − A sin φ with φ, or C2 and C3 when A = 0; then B likewise with C5, C6.
[[nodiscard]] std::vector<double> target_residuals(const ReshapeTarget& t, const Constants& c);

/// How a flown campaign meets the limits and the target (each 0 when met).
struct CampaignCheck {
    double residual = 0.0;     ///< largest |target residual|, m
    double gap_short = 0.0;    ///< largest shortfall of a gap below min_gap, s
    double flight_out = 0.0;   ///< largest excursion of a flight time out of its window, s
    double horizon_out = 0.0;  ///< largest excursion of an event out of the horizon, s
    double speed_excess = 0.0; ///< largest |δv_i| above max_throw_speed, m/s
    bool flown = true;         ///< every throw reached its catcher
    /// Met: flown, residual ≤ tolerance (m), the time limits to `time_slack` s and the speed to
    /// 1e-9 relative.
    [[nodiscard]] bool meets(double tolerance, double time_slack) const;
};

/// Slack allowed on the time limits when a campaign is verified, s: the event times come from
/// sums of durations, rounded.
inline constexpr double campaign_time_slack = 1e-6;

/// How one exchange meets the limits, thrown at t_e with |δv| = speed and caught at t_m, after
/// the catch `previous_catch` (none for a campaign's first exchange): gap, flight time, horizon
/// (from the epoch `epoch`) and speed, each 0 when met (residual 0, flown true). The one check
/// of a campaign's limits: check_campaign folds it over a flight, and a campaign re-targeted in
/// truth is checked with it again (reports.hpp).
[[nodiscard]] CampaignCheck check_exchange(double epoch, const CampaignLimits& lim,
                                           std::optional<double> previous_catch, double t_e,
                                           double t_m, double speed);

/// Checks a flight against the limits and (when given) the target: check_exchange of every
/// exchange, the largest of each.
[[nodiscard]] CampaignCheck check_campaign(const ExchangeProblem& p, const CampaignFlight& f,
                                           const CampaignLimits& lim,
                                           const ReshapeTarget* target);

struct ReshapeOptions {
    int max_exchanges = 2;
    double tolerance = 1e-6;       ///< on every target residual, m
    std::size_t max_starts = 256;  ///< grid starts per number of exchanges, at most
    std::size_t max_runner_ups = 5;
};

/// A sequence found by reshape, verified by flying it again.
struct ReshapeCandidate {
    std::vector<ExchangeTimes> times;
    CampaignFlight flight;
    CampaignCheck check;
    bool meets = false; ///< check.meets(tolerance, campaign_time_slack)
};

struct ReshapeResult {
    bool found = false;  ///< best meets the target and every limit
    std::string reason;  ///< when not found: why, one line
    ReshapeCandidate best; ///< the answer; when not found, the closest sequence seen
    std::vector<ReshapeCandidate> runner_ups; ///< other distinct sequences meeting it, cheapest first
    std::vector<std::string> notes; ///< numbers of exchanges not tried, and why
    std::size_t starts = 0, local_solves = 0, evaluations = 0;
};

/// The cheapest sequence of 0..max_exchanges exchanges reaching the target within the limits.
/// Throws std::invalid_argument on invalid limits, target or options.
[[nodiscard]] ReshapeResult reshape(const ExchangeProblem& p, const ReshapeTarget& target,
                                    const CampaignLimits& lim, const ReshapeOptions& o = {});

} // namespace massx
