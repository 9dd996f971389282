#pragma once
/// Station keeping by mass exchange (issue 14's goal "keep"): two satellites flown in the truth
/// model (two-body + J2, optional drag) for days to weeks, the payload thrown back and forth
/// whenever their relative motion would leave a box.
///
/// The box bounds satellite 0's position relative to satellite 1 (relative_state of truth.hpp:
/// satellite 1's own local frame, x along-track, y cross-track along its orbit normal, z radial
/// along its position; rectilinear), m.
///
/// The loop. The relative motion is sampled keep_samples_per_rev times per revolution of the
/// scenario's reference orbit. At every revolution boundary t the coming keep_lookahead_revs
/// revolutions are flown; when a sample leaves the box, an exchange is planned at t:
///  1. the CW problem at t: a circular Kepler reference through the catching satellite (the one
///     without the payload) at t, radius |r|, its orbit plane and argument of latitude; both
///     satellites' states mapped into it (inertial_to_cw);
///  2. the drift-stopping throws in CW: optimize (min-dv: the cheapest; or closest: the size of
///     the relative orbit kept) with t_e in one revolution from max(t, last catch + min_gap), the
///     flight window and the throw-speed limit (when the mechanism reloads beyond the coming
///     revolution, the plan waits for the revolution it reloads in);
///  3. each CW optimum in turn, cheapest first (at most keep_max_candidates): retargeted in
///     truth (truth.hpp's retarget: it hits the catcher to retarget_miss_tol and stops the truth
///     drift over drift_revs revolutions), then flown with the box checked from t to
///     keep_lookahead_revs after the catch. The first that keeps the box is flown; when none
///     does, the one leaving it least.
/// The satellite that caught the payload throws it next time; masses and ballistic coefficients
/// follow the payload (c_d A of the satellite over its mass, plus the payload's mass while it
/// holds it). Violations are the samples outside the box, merged into intervals.
///
/// Units: kg, m, m/s, s. Absolute times, like the problem's epoch.

#include "massx/campaign.hpp"
#include "massx/optimize.hpp"
#include "massx/truth.hpp"

#include <array>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace massx {

/// Samples of the relative motion per revolution of the reference orbit: the box is checked at
/// these; a peak between two samples is underestimated by at most A (1 − cos(π/80)) = 7.7e-4 A
/// for an ellipse of size A.
inline constexpr int keep_samples_per_rev = 80;

/// Revolutions flown ahead of every check, and after every planned catch.
inline constexpr int keep_lookahead_revs = 3;

/// CW optima tried in truth per planned exchange, at most.
inline constexpr std::size_t keep_max_candidates = 4;

/// Longest keep, s (100 days: a 30-day keep at 500 km takes well under a second).
inline constexpr double max_keep_duration = 100.0 * 86400.0;

/// Most exchanges a keep makes (the scenario's max_exchanges, default this).
inline constexpr std::size_t max_keep_exchanges = 10000;

/// One axis of the box, m: lo < hi.
struct BoxAxis {
    double lo = 0.0, hi = 0.0;
};

struct KeepBox {
    BoxAxis along_track, cross_track, radial;
    /// How far a relative position (x along-track, y cross-track, z radial) lies outside, m (0
    /// inside), and on which axis ("along_track", "cross_track" or "radial"; "" inside).
    [[nodiscard]] double excess(const Vec3& rho, const char** axis = nullptr) const;
};

struct KeepOptions {
    KeepBox box;
    double duration = 0.0;  ///< s, from the problem's epoch, in (0, max_keep_duration]
    double min_gap = 0.0;   ///< s, shortest time from a catch to the next throw
    double flight_lo = 0.0, flight_hi = 0.0; ///< s, every flight time t_m − t_e
    double max_throw_speed = std::numeric_limits<double>::infinity(); ///< m/s
    int drift_revs = 10;    ///< revolutions the truth drift after each catch is measured over
    /// How each exchange is chosen among the drift-stopping throws: min_dv (the cheapest throw,
    /// the default) or closest (the relative orbit's size kept as it is at the planning time).
    Objective objective = Objective::min_dv;
    std::size_t max_exchanges = max_keep_exchanges; ///< the keep fails when it needs more
    /// A catch merges within this distance (m); a candidate whose payload misses is not flown.
    double capture_radius = 1.0;
};

/// Throws std::invalid_argument naming the field on an empty box axis, a non-positive or too
/// long duration, a negative gap or an empty flight window.
void validate(const KeepOptions& o);

/// One exchange of a keep, as flown.
struct KeepExchange {
    int from = 0, to = 1;      ///< throwing and catching satellite (0: the problem's thrower)
    double planned_at = 0.0;   ///< s: the check that saw the exit coming
    double exit_at = 0.0;      ///< s: the first sample outside the box without this exchange
    double t_e = 0.0, t_m = 0.0;
    Vec3 dv = Vec3::Zero();          ///< throw velocity, local reference axes at t_e (paper frame)
    Vec3 dv_inertial = Vec3::Zero(); ///< the same, inertial
    Vec3 dv_cw = Vec3::Zero();       ///< the CW plan's, before retargeting
    Vec3 dv_from = Vec3::Zero(), dv_to = Vec3::Zero(); ///< the satellites' velocity changes, inertial
    double miss_norm = 0.0;      ///< truth, after retargeting, in the keep's flight, m
    bool caught = true;          ///< within capture_radius (a keep flies only caught exchanges)
    double drift_per_rev = 0.0;  ///< truth, over drift_revs after the catch, m/rev
    RetargetStatus retarget_status = RetargetStatus::ok; ///< ok, or which solve did not converge
    Constants after = Constants::Zero(); ///< relative orbit (satellite 0 − 1) at the catch, CW
                                         ///< constants in satellite 1's frame at rate q.omega
    double A = 0.0, B = 0.0;
    std::size_t candidate = 0;   ///< which CW optimum was flown (0: the cheapest)
    /// Both satellites' inertial states at planned_at (0, 1) and just after the catch, so that
    /// each exchange can be flown again on its own.
    std::array<Inertial, 2> states_planned{Inertial::Zero(), Inertial::Zero()};
    std::array<Inertial, 2> states_after{Inertial::Zero(), Inertial::Zero()};
    double excess = 0.0;         ///< how far its check left the box, m (0: kept)
};

/// A sample of the relative motion: satellite 0 about satellite 1, m.
struct KeepSample {
    double t = 0.0;
    Vec3 rho = Vec3::Zero(); ///< x along-track, y cross-track, z radial
};

/// A stretch of time outside the box.
struct KeepViolation {
    double t_start = 0.0, t_end = 0.0; ///< first and last sample outside, s
    double worst = 0.0;                 ///< largest excess, m
    std::string axis;                   ///< of the largest excess
};

struct KeepResult {
    bool held = true;   ///< no violation and every exchange retargeted
    std::string reason; ///< when not held: the first thing that went wrong, one line
    std::vector<KeepExchange> exchanges;
    std::vector<KeepViolation> violations;
    std::vector<KeepSample> samples; ///< every sample, time-ordered (at an event: after it)
    double end = 0.0; ///< s: epoch + duration, or the last catch when it comes later
    Inertial final0 = Inertial::Zero(), final1 = Inertial::Zero(); ///< at `end`, inertial
    int holder = 0;                  ///< who holds the payload at the end
    double final_drift_per_rev = 0.0; ///< truth drift over drift_revs from `end` (no more exchanges), m/rev
    double total_dv = 0.0;           ///< Σ|δv_i| of the throws, m/s
    double satellite_dv[2] = {0.0, 0.0}; ///< Σ|Δv| of each satellite's velocity changes, m/s
    std::size_t plans = 0;           ///< exchanges planned (CW searches)
    std::size_t retargets = 0;       ///< candidates retargeted in truth
};

/// Called after each revolution simulated and each exchange: (time simulated, s; exchanges).
using KeepProgress = std::function<void(double, std::size_t)>;

/// Keeps the formation of p (states in the CW frame of m.reference at p.epoch) in the box for
/// o.duration in the truth model m. m.drag's thrower and catcher are satellites 0 and 1.
/// Throws std::invalid_argument on invalid options or an initial position outside the box
/// (initial_relative_position: the caller refuses a user's box first).
[[nodiscard]] KeepResult keep(const TruthModel& m, const ExchangeProblem& p, const KeepOptions& o,
                              const KeepProgress& progress = {});

/// Satellite 0's position about satellite 1 at p.epoch in the truth model m: the coordinates
/// the box bounds (along-track, cross-track, radial), m. What keep() requires inside the box.
[[nodiscard]] Vec3 initial_relative_position(const TruthModel& m, const ExchangeProblem& p);

/// One exchange of a CW campaign flown again in the truth model.
struct TruthCampaignStep {
    int from = 0, to = 1;
    double t_e = 0.0, t_m = 0.0;     ///< as flown: the plan's, but for the last catch (moved to stop the
                                     ///< drift) and, with a goal, the times TruthReach::moved
    Vec3 dv = Vec3::Zero();          ///< retargeted, the model's reference axes at t_e (paper frame)
    Vec3 dv_cw = Vec3::Zero();       ///< the CW plan's
    Vec3 dv_inertial = Vec3::Zero(); ///< retargeted, inertial
    double t_e_cw = 0.0, t_m_cw = 0.0; ///< the CW plan's throw and catch
    Retarget retarget;               ///< its status, miss and iterations
    State relative_after = State::Zero(); ///< satellite 0 about 1 in 1's frame just after the catch
    Constants after = Constants::Zero();  ///< CW constants of relative_after (rate: the reference's)
    double A = 0.0, B = 0.0;
    double drift_per_rev = 0.0;      ///< truth, over drift_revs after this catch, m/rev
};

/// Tolerance on A and B of a reshape flown in truth (issue 25), m.
inline constexpr double truth_reach_size_tol = 0.01;
/// The reach solve aims at this fraction of the tolerances (A, B and retarget_drift_tol) and
/// accepts anything within them.
inline constexpr double truth_reach_aim = 0.1;
/// Gauss–Newton steps of the reach solve, at most.
inline constexpr int truth_reach_max_steps = 12;

/// What the truth flight of a reshape is asked to end at, and within which limits its times move.
struct TruthReshapeGoal {
    ReshapeTarget target;  ///< A, B (the phases, when given, are not solved for in truth)
    CampaignLimits limits; ///< the gap, the flight window and the horizon bound every moved time
};

/// One condition of the target in truth: its value after the last catch and its tolerance.
struct TruthReachCondition {
    std::string name; ///< "A", "B" ("C2", "C3" for A = 0, "C5", "C6" for B = 0) or "drift"
    double value = 0.0;     ///< A − target (m), the constant itself (m) or the drift (m/rev)
    double tolerance = 0.0; ///< truth_reach_size_tol, or retarget_drift_tol
};

/// How the last exchanges of a reshape flown in truth were solved to end at the target.
///
/// "Ends at the target in truth" means: the relative orbit just after the last catch (satellite 0
/// about 1 in 1's frame, its CW constants at the reference's rate: TruthCampaignStep::A and B)
/// has |A − A_target| and |B − B_target| within truth_reach_size_tol, and the truth drift over
/// drift_revs revolutions after that catch (truth.hpp's fit) is within retarget_drift_tol.
struct TruthReach {
    bool tried = false;    ///< a goal was given and the sequence was flown
    bool reached = false;  ///< every condition within tolerance, in the solve and flown again
    std::vector<std::string> moved; ///< the times the solve moves, e.g. "t_m 1", "t_e 2", "t_m 2"
    std::vector<TruthReachCondition> conditions; ///< at the solution (or the closest point)
    int steps = 0;         ///< Gauss–Newton steps taken
    int flights = 0;       ///< truth evaluations of the moved exchanges (each: hits and drift)
    std::string blocked;   ///< a limit that stopped the last step ("" when none)
    /// The solution flown again from the epoch as one flight (every throw and catch as events,
    /// the drift over drift_revs after the last catch): its A, B (m) and drift (m/rev).
    bool verified = false;
    double check_A = 0.0, check_B = 0.0, check_drift_per_rev = 0.0;
};

struct TruthCampaign {
    bool ok = true;     ///< every exchange retargeted (and, with a goal, the target reached)
    std::string reason; ///< else why, and the steps stop before the exchange that failed
    std::vector<TruthCampaignStep> steps;
    std::array<Inertial, 2> final{Inertial::Zero(), Inertial::Zero()}; ///< just after the last catch
    int holder = 0;
    double total_dv = 0.0; ///< Σ|δv_i| as flown, m/s
    TruthReach reach;      ///< with a goal
};

/// Flies a CW campaign (fly_campaign's, from the problem p in m's reference frame) in the truth
/// model, exchange by exchange from the truth states at the previous catch: each throw
/// retargeted (truth.hpp's retarget) so that it hits; the last one also so that the truth drift
/// over drift_revs revolutions after it is zero (its t_m moves; the earlier t_m are the plan's).
/// With a goal, the sequence so retargeted is then made to end at the goal's target in truth
/// (TruthReach): as many of the last event times as the target has conditions (t_m n, t_e n,
/// t_m n−1, ... for n exchanges: three for A, B and the drift) are solved by Gauss–Newton
/// (forward-difference Jacobian, steps of 1e-4 period; a least-squares step when fewer times
/// than conditions, a minimum-norm one otherwise) with the truth flight as the function: every
/// candidate re-flies the moved exchanges from the truth states before the first of them, each
/// throw retargeted to hit, then measures A, B after the last catch and the drift after it. A
/// step is cut to stay within the goal's gap, flight window and horizon (the speed limit is
/// check_truth_limits'); it is halved until it reduces the norm of the scaled residuals. The
/// solution is flown again from the epoch as one flight and must meet the tolerances there too;
/// else ok is false and the reason names the condition that is not met and by how much (and the
/// limit that blocks, when one does), the steps being the closest point found.
/// The satellites' roles, masses and drag follow the payload as in keep().
[[nodiscard]] TruthCampaign fly_campaign_in_truth(const TruthModel& m, const ExchangeProblem& p,
                                                  const CampaignFlight& f, int drift_revs,
                                                  const std::optional<TruthReshapeGoal>& goal = std::nullopt);

/// An exchange to fly again: who throws, when, and the throw velocity in inertial axes.
struct TruthEvent {
    int from = 0;
    double t_e = 0.0, t_m = 0.0;
    Vec3 dv_inertial = Vec3::Zero();
};

/// The three bodies' inertial motion through the exchanges, flown again from the problem's
/// states at its epoch to t_end as one flight (flight.hpp; a catch merges within
/// capture_radius, else the payload flies on), every `step` s and at each event, where a body
/// whose state jumps (the thrower's recoil, the payload's launch and catch, the catcher's
/// merge) has two samples, before and after (render_oem starts a new segment there):
/// "thrower" and "catcher" (the problem's satellites), "payload" (aboard its holder, the
/// holder's state, between flights), grouped by body, time-ordered, for OEM files. Over a month
/// its states differ from the planning flight's by about a millimetre (a different step
/// sequence; keep_test measures the floor). Throws std::invalid_argument when the events are
/// out of order or the samples would exceed 2e6. `records`, when given, receives the flight's
/// events (two per exchange: a catch that misses in this flight has happened = false).
[[nodiscard]] std::vector<TruthSample> campaign_states(const TruthModel& m, const ExchangeProblem& p,
                                                       const std::vector<TruthEvent>& events, double t_end,
                                                       double step,
                                                       double capture_radius = std::numeric_limits<double>::infinity(),
                                                       std::vector<EventRecord>* records = nullptr);

/// The circular Kepler reference through a body's inertial state at t: radius |r|, the plane of
/// r × v, argument of latitude of r, epoch t; mu of the model.
[[nodiscard]] ReferenceOrbit reference_through(const Inertial& x, double t, double mu);

} // namespace massx
