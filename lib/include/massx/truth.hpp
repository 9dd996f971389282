#pragma once
/// A CW plan flown in the truth model (truth_model.hpp) as one flight (flight.hpp): its miss and
/// drift measured, its closest approach and its trajectory, and the plan re-targeted so that it
/// really hits and really stops the drift.
///
/// The plan's exchange is flight.hpp's throw and catch: at t_e the payload leaves with the
/// thrower's inertial velocity plus δv (δv in the reference axes at t_e), the thrower recoils by
/// −(m/M_t) δv; at t_m, when the payload is within the capture radius of the catcher, it merges
/// with it inelastically at the catcher's position, else it is lost and flies on. The miss is
/// the payload's position minus the catcher's at t_m.
///
/// Drift in truth (same sign as CW's drift_per_rev = 6π C1): after the catch, thrower and catcher
/// are flown for `revs` revolutions; the along-track separation is the catcher's radius times the
/// signed angle from the catcher's position to the thrower's about the catcher's orbit normal,
/// sampled 40 times per revolution; a least-squares fit of a constant, a line and the first two
/// harmonics of the orbital period gives its slope; drift_per_rev = −slope · period.
///
/// retarget's Newton steps take their Jacobian ∂miss/∂δv from fly_with_stm (the payload alone
/// with its STM, truth_model.hpp); every flight whose result is reported is a fly_plan.

#include "massx/flight.hpp"

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace massx {

/// A plan: the throw at t_e with δv (the payload's velocity relative to the thrower, in the
/// reference axes at t_e: paper frame), the catch at t_m, made when the payload is within
/// capture_radius of the catcher (else it is lost and flies on by itself).
struct TruthPlan {
    double t_e = 0.0, t_m = 0.0;
    Vec3 dv = Vec3::Zero();
    double capture_radius = std::numeric_limits<double>::infinity(); ///< m
};

/// The plan's bodies in a flight: the thrower (holding the payload), the catcher, the payload.
inline constexpr std::size_t plan_thrower = 0, plan_catcher = 1, plan_payload = 2;

/// The plan's three bodies at the problem's epoch (inertial, from its CW states; masses without
/// the payload; drag bodies of the model's DragModel).
[[nodiscard]] std::vector<FlightBody> plan_bodies(const TruthModel& m, const ExchangeProblem& p);

/// Its two events, the throw and the catch. Throws std::invalid_argument for t_e before the
/// epoch, t_m <= t_e or a non-finite δv (preconditions: a user's times are refused where read).
[[nodiscard]] std::vector<FlightEvent> plan_events(const TruthModel& m, const ExchangeProblem& p,
                                                   const TruthPlan& plan);

/// A vector in the reference axes at t (paper frame) to inertial axes, and back.
[[nodiscard]] Vec3 to_inertial(const ReferenceOrbit& ref, double t, const Vec3& v);
[[nodiscard]] Vec3 to_reference_axes(const ReferenceOrbit& ref, double t, const Vec3& v);

/// What a caller wants from a plan's flight, all from the one integration.
struct TruthOutputs {
    int revs = 0;             ///< revolutions of drift measured after the catch (0: none)
    double safety_revs = 0.0; ///< the closest approach from t_e to that many revolutions after t_m (0: none)
    double trajectory_step = 0.0; ///< every body's state every step s from the epoch (0: none)
    double trajectory_end = 0.0;  ///< s, with a trajectory: its end, after t_m
    bool with_stm = false;    ///< ∂miss/∂δv
};

/// What one plan does in the truth model.
struct TruthFlight {
    Vec3 miss = Vec3::Zero();   ///< payload − catcher at t_m, reference axes at t_m (paper frame), m
    double miss_norm = 0.0;
    bool captured = false;      ///< the payload within the capture radius at t_m: merged
    Inertial thrower_after;     ///< at t_m (after its recoil at t_e)
    Inertial catcher_after;     ///< at t_m, with the payload when captured
    Inertial catcher_before;    ///< at t_m, just before the catch
    Inertial payload_release;   ///< at t_e
    EventRecord throw_event, catch_event; ///< every body's state before and after each
    Mat3 miss_from_dv = Mat3::Zero(); ///< ∂miss/∂δv (inertial), s, when asked for
    double drift_per_rev = 0.0; ///< after the catch, m per revolution (0 when revs = 0)
    double drift_rate_per_day = 0.0; ///< how fast that drift changes (drift_rate_per_day()), m/rev per day
    double A = 0.0, B = 0.0;    ///< the relative orbit's CW size in the catcher's frame at t_m
    std::vector<double> sample_t, sample_along; ///< the drift samples, s and m
    std::optional<Approach> closest; ///< thrower–catcher, with TruthOutputs::safety_revs
    std::vector<std::vector<TrajectoryRecorder::Row>> trajectory; ///< per body, with a trajectory
    std::vector<TrajectoryRecorder::PairRow> trajectory_relative; ///< thrower about catcher
};

/// The drift of body a from body b of `bodies`, all flown together from t0 for revs
/// revolutions (the header's definition: the along-track separation sampled 40 times a
/// revolution, fitted with a constant, a line and two harmonics; drift_per_rev = −slope per
/// revolution). fly_plan's drift after the catch is this. Throws std::invalid_argument when revs is not in
/// [1, max_truth_revs].
struct TruthDrift {
    double drift_per_rev = 0.0;
    double drift_rate_per_day = 0.0; ///< drift_rate_per_day() of the samples, m/rev per day
    std::vector<double> sample_t, sample_along;
};
[[nodiscard]] TruthDrift truth_drift(const TruthModel& m, const std::vector<FlightBody>& bodies, std::size_t a,
                                     std::size_t b, double t0, int revs);

/// How fast the drift changes (with drag it grows), m/rev per day: the along-track samples
/// (t, along) from t0 fitted with a constant, a line, a parabola c₂ τ² (τ = (t − t0)/T in
/// revolutions), the first two harmonics of the period T and the first harmonic growing
/// linearly (τ cos, τ sin: J2 turns the relative ellipse, which fixed harmonics would leave as
/// a spurious parabola, 4.35 m/rev per day over 10 revolutions of the 2.1 plan without drag,
/// falling as 1/revs²); the drift −(c₁ + 2 c₂ τ) per revolution changes by −2 c₂ per
/// revolution, −2 c₂ · 86400/T per day. The same sign as drift_per_rev. Throws
/// std::invalid_argument with fewer than 10 samples or T not positive.
[[nodiscard]] double drift_rate_per_day(const std::vector<double>& t, const std::vector<double>& along, double t0,
                                        double T);

/// Flies the plan once (flight.hpp: its three bodies through its throw and its catch, from the
/// problem's epoch) with what `want` asks for. After a missed catch the drift and the closest
/// approach are those of the two satellites without the payload. Throws std::invalid_argument for a plan
/// plan_events() refuses, revs outside [0, max_truth_revs] or a safety horizon outside
/// (0, max_safety_revs] (or a flight longer than it).
[[nodiscard]] TruthFlight fly_plan(const TruthModel& m, const ExchangeProblem& p, const TruthPlan& plan,
                                   const TruthOutputs& want);

/// The plan with a catch that always merges: its drift over revs (> 0) and, with_stm, ∂miss/∂δv.
[[nodiscard]] TruthFlight fly_plan(const TruthModel& m, const ExchangeProblem& p, double t_e,
                                   double t_m, const Vec3& dv, int revs, bool with_stm = false);

/// The closest thrower–catcher approach of the plan in truth, from the throw t_e to revs
/// revolutions after the catch t_m: what Safety::min_distance is in CW (fly_plan's
/// ClosestApproach: every T/200, T the reference period; the throw and the catch are nodes;
/// the minimum of |ρ| on the cubic Hermite interpolant of ρ where ρ·ρ̇ turns from negative to
/// positive, an interpolation error of about |ρ| (2π/200)⁴/384 = 2.5e-9 |ρ|).
[[nodiscard]] Approach truth_min_distance(const TruthModel& m, const ExchangeProblem& p, double t_e,
                                          double t_m, const Vec3& dv, double revs);

/// One body's inertial state at one time, for OEM files.
struct TruthSample {
    double t;
    const char* body; ///< "thrower", "catcher" or "payload"
    Inertial state;
};

/// A plan's (or a campaign's) TrajectoryRecorder rows, bodies plan_thrower, plan_catcher and
/// plan_payload, as samples grouped by body in that order.
[[nodiscard]] std::vector<TruthSample> trajectory_samples(const std::vector<std::vector<TrajectoryRecorder::Row>>& rows);

/// How a re-targeting ended: converged, or which of its two solves did not.
enum class RetargetStatus { ok, no_convergence_hit, no_convergence_drift };

/// "ok" | "no_convergence_hit" | "no_convergence_drift" (the JSON's retarget.status).
[[nodiscard]] std::string_view to_string(RetargetStatus s);

struct Retarget {
    RetargetStatus status = RetargetStatus::ok;
    std::string reason;
    double t_e = 0.0, t_m = 0.0;
    Vec3 dv = Vec3::Zero();    ///< reference axes at t_e (paper frame)
    double miss_norm = 0.0, drift_per_rev = 0.0;
    int iterations = 0;        ///< truth flights of the payload (Newton steps), all told
    int drift_iterations = 0;  ///< steps of the 1-D solve on t_m
    /// Not converged, and the plan's throw is ill-conditioned (throw.hpp): the likely cause,
    /// which the reason then names.
    bool ill_conditioned = false;
    [[nodiscard]] bool ok() const { return status == RetargetStatus::ok; }
};

/// Tolerances of the re-targeting.
inline constexpr double retarget_miss_tol = 1e-4;  ///< m
inline constexpr double retarget_drift_tol = 1e-3; ///< m per revolution

/// Corrects the plan so that it works in truth: Newton on δv with the truth STM until the miss
/// is below retarget_miss_tol, then a secant solve on t_m (t_e held), re-hitting at every
/// step, until the drift after the catch is below retarget_drift_tol. When it does not converge
/// and the CW throw (t_e, t_m, dv) is ill-conditioned (throw_conditioning), the reason says so.
/// p gives ω.
[[nodiscard]] Retarget retarget(const TruthModel& m, const ExchangeProblem& p, double t_e,
                                double t_m, const Vec3& dv, int revs);

} // namespace massx
