#pragma once
/// The exchange (paper §1.3): momentum at the throw and at the catch, the orbits afterwards.
///
/// Generalised to both satellites on arbitrary CW trajectories and three independent masses:
/// thrower M_t and catcher M_c (each without the payload) and payload m. The paper's case is
/// M_t = M_c = M, m = kM, catcher at rest at the origin.
///   throw, at t_e: (M_t + m) v_t0 = M_t v_t + m (v_t0 + δv)  ⇒  v_t = v_t0 − (m/M_t) δv
///   catch, at t_m: M_c v_c0 + m v_s(t_m) = (M_c + m) v_c      (inelastic, central)
/// The relative orbit is the thrower's minus the catcher's (catcher including the payload).
/// Frame: the paper's (cw.hpp). Units: kg, m, m/s, s.

#include "massx/errors.hpp"
#include "massx/throw.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace massx {

/// Limits on a problem: beyond them CW relative motion, or double precision, means nothing.
/// validate_fields() is the one place that checks them.
inline constexpr double min_mean_motion = 1e-9; ///< 1/s: a period of 200 years
inline constexpr double max_mean_motion = 1.0;  ///< 1/s: a period of 6.3 s
inline constexpr double max_position = 1e8;     ///< m, per component, at the epoch
inline constexpr double max_velocity = 1e4;     ///< m/s, per component, at the epoch

/// Largest |time|, s (about 32 000 years): a problem's epoch, and the throw and catch times a
/// scenario or the command line gives.
inline constexpr double max_time = 1e12;

/// Largest ratio between two of the three masses, beyond which an exchange loses all precision.
inline constexpr double max_mass_ratio = 1e15;

/// Largest distance from the reference point at which an exchange is computed, m.
inline constexpr double max_separation = 1e9;

/// A satellite: its mass without the payload and its state at the problem's epoch.
struct Body {
    double mass = 0.0; ///< kg
    State state = State::Zero();
};

/// Two satellites and a payload on the reference orbit; the payload starts on the thrower.
struct ExchangeProblem {
    double omega = 0.0; ///< mean motion of the reference orbit, s⁻¹
    double epoch = 0.0; ///< absolute time at which the states hold, s
    Body thrower;
    Body catcher;
    double payload_mass = 0.0; ///< kg
};

/// A field of an ExchangeProblem, as validate_fields() and validate() name it.
enum class ProblemField {
    omega,
    epoch,
    thrower_mass,
    thrower_state,
    catcher_mass,
    catcher_state,
    payload_mass,
};

/// The field's id: "omega", "epoch", "thrower.mass", "thrower.state", "catcher.mass",
/// "catcher.state" or "payload.mass".
[[nodiscard]] std::string_view field_name(ProblemField f);

/// A problem outside the limits above. what() is "exchange: FIELD: DETAIL" (FIELD as
/// field_name(), with "[i]" for one component of a state); detail() is DETAIL alone, with the
/// offending value and the limit, for callers that name the field their own way (the scenario
/// reader names it by its JSON path).
class ProblemError : public InputError {
  public:
    ProblemError(ProblemField field, int component, const std::string& detail);
    [[nodiscard]] ProblemField field() const noexcept { return field_; }
    /// For thrower_state and catcher_state, the offending component 0..5 of the state
    /// (x, y, z, ẋ, ẏ, ż; paper frame), or −1 when the whole state is meant; −1 for the other
    /// fields.
    [[nodiscard]] int component() const noexcept { return component_; }
    [[nodiscard]] const char* detail() const noexcept { return what() + detail_offset_; }

  private:
    ProblemField field_;
    int component_;
    std::size_t detail_offset_;
};

/// Throws ProblemError when a field is outside its limits: ω not in [min_mean_motion,
/// max_mean_motion]; the epoch not finite or beyond max_time; a mass not positive and finite,
/// or more than max_mass_ratio times the smallest; a state component not finite or beyond
/// max_position (m) or max_velocity (m/s). In that order: the first failure is thrown.
void validate_fields(const ExchangeProblem& p);

/// validate_fields(), and then that thrower and catcher do not share one state (ProblemError
/// naming catcher.state: there is nothing to exchange).
void validate(const ExchangeProblem& p);

/// State of the thrower (with its payload) and of the catcher at absolute time t, before any
/// exchange.
[[nodiscard]] State thrower_state(const ExchangeProblem& p, double t);
[[nodiscard]] State catcher_state(const ExchangeProblem& p, double t);

/// Constants (eq. 4) of thrower and catcher before the exchange.
[[nodiscard]] Constants thrower_constants(const ExchangeProblem& p);
[[nodiscard]] Constants catcher_constants(const ExchangeProblem& p);

struct ExchangeResult {
    double t_e = 0.0, t_m = 0.0;
    ThrowSolution thrown;             ///< δv and its status; nothing below is set unless ok
    State thrower_before, thrower_after; ///< at t_e (thrower_before carries the payload)
    State payload_release;            ///< at t_e
    State payload_arrival;            ///< at t_m
    State catcher_before, catcher_after; ///< at t_m (catcher_after carries the payload)
    Constants thrower = Constants::Zero();  ///< thrower's constants after the throw
    Constants catcher = Constants::Zero();  ///< catcher's (with payload) after the catch
    Constants relative = Constants::Zero(); ///< thrower − catcher after the exchange
    bool given = false;               ///< δv given (not aimed at the catcher)
    Vec3 miss = Vec3::Zero();         ///< payload − catcher at t_m (0 for an aimed throw), m
    bool captured = true;             ///< merged at t_m (a given throw within the capture radius)
    [[nodiscard]] bool ok() const { return thrown.status == ThrowStatus::ok; }
};

/// The whole exchange for a throw at t_e caught at t_m (absolute times, s). Throws
/// std::invalid_argument when a satellite is farther than max_separation at t_e or t_m.
[[nodiscard]] ExchangeResult exchange(const ExchangeProblem& p, double t_e, double t_m);

/// The throw of exchange(p, t_e, t_m) alone (the payload aimed at the catcher), with the same
/// domain checks (InputError when a body is beyond where CW means anything); p is not
/// validated (validate(p) once for many throws). For the vectorised throw_dv.
[[nodiscard]] ThrowSolution aimed_throw(const ExchangeProblem& p, double t_e, double t_m);

/// The exchange of a given throw: δv (paper frame, relative to the thrower) at t_e, no aiming.
/// At t_m the payload is miss away from the catcher; within capture_radius it merges (as
/// above, at the catcher's position), else it is lost and the catcher keeps its orbit
/// (catcher_after = catcher_before; relative is the thrower's minus the catcher's own).
/// Throws std::invalid_argument like exchange(), and for a non-finite δv.
[[nodiscard]] ExchangeResult exchange(const ExchangeProblem& p, double t_e, double t_m, const Vec3& dv,
                                      double capture_radius);

/// Constants of the relative orbit after an exchange whose ejection velocity is δv at t_e, by
/// linearity of eq. (4): C̄ = (1 − μ)(C_t0 − C_c0) − (m/M_t + μ) G(t_e) δv, μ = m/(M_c + m),
/// G = impulse_map. Valid for any δv that reaches the catcher.
[[nodiscard]] Constants relative_constants(const ExchangeProblem& p, double t_e, const Vec3& dv);

/// The along-track ejection velocity that makes C̄1 = 0, in closed form:
///     δẋ* = ω M_t M_c (C1_t0 − C1_c0) / (m (M_t + M_c + m)).
/// It depends only on the initial orbits and the masses, not on t_e or t_m.
[[nodiscard]] double drift_stop_dvx(const ExchangeProblem& p);

/// A state of one body at a time, for trajectory files.
struct BodySample {
    double t;         ///< s
    const char* body; ///< "thrower", "payload", "catcher" or "relative" (thrower − catcher)
    State state;      ///< paper frame
};

/// The motion of thrower, payload and catcher from the epoch through the exchange r and one
/// period after the catch, every `step` seconds and at each event, plus the relative motion
/// after the exchange. Throws std::invalid_argument if r is not ok or step is not positive.
[[nodiscard]] std::vector<BodySample> exchange_trajectory(const ExchangeProblem& p,
                                                          const ExchangeResult& r, double step);

/// Size of the problem's orbits, for tolerances: the largest |C1|, |C2|, |C3|, |C5|, |C6| of
/// thrower and catcher, at least 1 m. C4 is left out: it grows with the epoch (3 C1 ω t0), and a
/// tolerance must not change with a shift of the time origin.
[[nodiscard]] double length_scale(const ExchangeProblem& p);

/// How far C̄1 of an exchange can be from 0 merely because t_e and t_m are doubles: the
/// sensitivity of C̄1 to each time times a few units in the last place of that time, m.
[[nodiscard]] double c1bar_time_resolution(const ExchangeProblem& p, const ExchangeResult& r);

/// C1 of the system's centre of mass weighted by mass, (M_t + m) C1_t0 + M_c C1_c0, divided by
/// the total mass: an exchange conserves it, so both orbits can be closed only when it is 0.
[[nodiscard]] double system_c1(const ExchangeProblem& p);

} // namespace massx
