#pragma once
/// One flight in the truth model: N bodies (satellites and payloads) flown through an ordered
/// list of throws and catches, integrated once, with what callers want from it given to
/// observers of that one integration. Every truth output of massx (truth.hpp's fly_plan, its
/// drift, closest approach and trajectory, retarget's flights, the OEM file, a keep's coasts and
/// exchanges, a reshape flown in truth) is a flight with observers. (retarget's Newton steps
/// also fly the payload alone with its state transition matrix, fly_with_stm of
/// truth_model.hpp: a Jacobian, checked by the next flight.)
///
/// Bodies. Each has its own mass and drag body (c_d, A). A body may start aboard another (a
/// payload on its holder); aboard, it has no state of its own: it moves with its holder, whose
/// mass and ballistic coefficient c_d A / (mass + the masses aboard) include it.
///
/// Events, in time order (equal times in list order):
///  - throw{from, payload, t, δv}: the payload, aboard `from`, leaves it with `from`'s velocity
///    plus δv (inertial); `from` recoils by −(m / M') δv, M' its mass after the release (its own
///    plus what stays aboard), so that momentum is conserved.
///  - catch{payload, to, t, R}: when the payload, in flight, is within R of `to` (|r_p − r_to|
///    ≤ R), an inelastic merge at `to`'s position: v_to = (M v_to + m v_p) / (M + m), M `to`'s
///    mass with what it already holds. Otherwise the payload is missed: it flies on by itself,
///    and the event is recorded as missed. The miss r_p − r_to is recorded either way.
/// The bookkeeping is the same for any number of bodies.
///
/// Integration. Between two events every free body is flown in one system (truth_model.hpp's
/// force model; double or, with TruthModel::extended, long double states), by Boost.Odeint's
/// RKF78, controlled with relative tolerance rtol and absolute tolerance rtol · r, its steps
/// at most T/40 (T the reference period), T/80 with drag, each phase starting with a step of
/// min(span, T/200). The steps do not depend on the observers. With drag, the exponential
/// atmosphere's bands are kinks in the density that RKF78's error estimate does not see; at
/// T/40 the 30-day keep drifted 7.4 mm from keep_test's independent integration by its last
/// catch, at T/80 1.4 mm (the earlier stop-and-go flight at T/80: 2 mm).
///
/// Observers. A sample is every body's state at a requested time, interpolated inside a step
/// by two-point Hermite interpolation: a body's state by the septic one (position, velocity,
/// acceleration and jerk at both ends; the jerk's two-body part in closed form, J2's and drag's
/// by a central difference, computed only for steps where an absolute state is asked for):
/// error r (ωh)⁸ / 1.03e7 ≤ 2.5e-7 m at r = 7e6 m and steps of T/40; the separation of two
/// bodies (FlightSample::relative) by the quintic one of the separation itself: ρ (ωh)⁶ /
/// 46080 ≤ 3e-10 ρ. Both far below the integration's own error at the default tolerance
/// (flight_test measures them). A sample at an event's time is taken after the event; an event
/// gives every body's state before and after it. Orekit separates an impulse (an event) from
/// output (a step handler) the same way.
///
/// Units: kg, m, m/s, s (absolute times). Inertial axes as truth_model.hpp.

#include "massx/truth_model.hpp"

#include <array>
#include <cstddef>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace massx {

/// One body of a flight.
struct FlightBody {
    std::string name;
    double mass = 0.0;    ///< kg, its own (without what it holds)
    DragBody drag;        ///< c_d and A (m²); A = 0 or a model without drag: none
    Inertial state = Inertial::Zero(); ///< at the flight's start (ignored while aboard)
    int aboard = -1;      ///< index of the body holding it at the start; −1: flying on its own
};

enum class EventKind { throw_payload, catch_payload };

struct FlightEvent {
    EventKind kind = EventKind::throw_payload;
    double t = 0.0;       ///< s
    std::size_t payload = 0;
    std::size_t body = 0; ///< the thrower (throw) or the catcher (catch)
    Vec3 dv = Vec3::Zero(); ///< throw: the payload's velocity relative to the thrower, inertial, m/s
    double capture_radius = std::numeric_limits<double>::infinity(); ///< catch, m
};

[[nodiscard]] FlightEvent throw_event(std::size_t from, std::size_t payload, double t, const Vec3& dv_inertial);
[[nodiscard]] FlightEvent catch_event(std::size_t payload, std::size_t to, double t,
                                      double capture_radius = std::numeric_limits<double>::infinity());

/// Every body's state at one time (a body aboard another: its holder's), and who holds whom.
struct FlightState {
    double t = 0.0;
    std::vector<Inertial> x;
    std::vector<int> aboard; ///< per body: its holder, −1 when free
    [[nodiscard]] bool free(std::size_t k) const { return aboard[k] < 0; }
};

/// An event as it happened.
struct EventRecord {
    FlightEvent event;
    /// A throw: the payload left (false when it was not aboard its thrower then: lost at an
    /// earlier catch). A catch: the payload merged with the catcher (false: missed, or not in
    /// flight).
    bool happened = false;
    Vec3 miss = Vec3::Zero(); ///< a catch: payload − catcher position at t, inertial, m
    double miss_norm = 0.0;
    FlightState before, after;
};

namespace detail {
struct StepEnds;
/// The coefficients of a two-point Hermite interpolation at one point (flight.cpp).
template <std::size_t n> struct HermiteBasis {
    std::array<double, n> a{}, b{}, da{}, db{};
};
} // namespace detail

/// A sample of a flight: every body's state at one time. Inside a step they are interpolated;
/// relative() interpolates the separation of two bodies as such, which is far more accurate
/// than the difference of two absolute states (the header's comment).
class FlightSample {
  public:
    [[nodiscard]] double t() const { return state_.t; }
    /// Every body's state (interpolated on first use inside a step).
    [[nodiscard]] const FlightState& state() const;
    /// Who holds body k (−1: nobody), without interpolating anything.
    [[nodiscard]] int aboard(std::size_t k) const { return state_.aboard[k]; }
    /// Body k's state interpolated without its jerk (quintic): about 2e-3 m at 7e6 m and steps
    /// of T/40, enough for the axes and rate of its local frame, not for its position; cheap.
    [[nodiscard]] Inertial axes_of(std::size_t k) const;
    /// Body a's position and velocity minus body b's, inertial.
    [[nodiscard]] Inertial relative(std::size_t a, std::size_t b) const;

  private:
    friend class FlightRunner;
    [[nodiscard]] Inertial absolute(std::size_t k) const;
    [[nodiscard]] const detail::HermiteBasis<3>& quintic() const;
    mutable FlightState state_; ///< its x filled by state() when interpolated
    mutable detail::HermiteBasis<3> quintic_; ///< the quintic interpolation's coefficients at t
    mutable bool quintic_ready_ = false;
    const detail::StepEnds* ends_ = nullptr; ///< null: at a node, state_ is exact
};

/// What a caller wants from a flight. sample_times() is read once when the flight starts
/// (non-decreasing, within the flight's span: fly() refuses others); sample() is called at
/// each of them, event() at each event, in time order.
class FlightObserver {
  public:
    virtual ~FlightObserver() = default;
    [[nodiscard]] virtual std::vector<double> sample_times() const { return {}; }
    virtual void sample(const FlightSample& /*s*/) {}
    virtual void event(const EventRecord& /*e*/) {}
};

struct FlightResult {
    std::vector<EventRecord> events;
    FlightState end; ///< at t_end
};

/// Flies `bodies` from t0 to t_end through `events`. Throws std::invalid_argument when the
/// events are out of order or outside [t0, t_end], a throw's payload could not be aboard its
/// thrower or a catch's payload could not be in flight (whatever earlier catches do), a
/// payload that holds or catches others (a payload is a leaf: nothing rides on it), an index
/// is out of range, a mass is not positive, or a state is not finite. Throws InputError, naming
/// the body and the time, when a free body falls below the Earth's surface (the model's
/// earth_radius) or its state stops being finite. A throw whose payload is not aboard its
/// thrower then (lost at an earlier catch) is recorded with happened = false; a catch is tried
/// on any payload in flight.
[[nodiscard]] FlightResult fly(const TruthModel& m, const std::vector<FlightBody>& bodies,
                               const std::vector<FlightEvent>& events, double t0, double t_end,
                               const std::vector<FlightObserver*>& observers = {});

// ---- observers ----------------------------------------------------------------------------

/// Every body's state on a grid (t0, t0 + step, ..., t1 and each event time, before and after
/// it), for trajectory files and OEM: per body, time-ordered; a body aboard another is its
/// holder's state. At an event a body whose state jumps has two rows at its time, before and
/// after; a throw or catch at the first row replaces it (no one-point segment).
class TrajectoryRecorder : public FlightObserver {
  public:
    /// `pairs`: (a, b) whose separation is also recorded at each grid time (PairRow).
    TrajectoryRecorder(double t0, double t1, double step, std::size_t bodies,
                       std::vector<std::pair<std::size_t, std::size_t>> pairs = {});
    [[nodiscard]] std::vector<double> sample_times() const override { return times_; }
    void sample(const FlightSample& s) override;
    void event(const EventRecord& e) override;
    struct Row {
        double t;
        Inertial state;
        bool free; ///< flying on its own (else the state is its holder's)
    };
    /// Body b's state and a's separation from it (interpolated as such), at a grid time.
    struct PairRow {
        double t;
        std::size_t a, b;
        Inertial b_state, separation;
    };
    [[nodiscard]] const std::vector<std::vector<Row>>& rows() const { return rows_; }
    [[nodiscard]] const std::vector<PairRow>& relative_rows() const { return pair_rows_; }

  private:
    void add(std::size_t k, double t, const Inertial& x, bool free);
    std::vector<double> times_;
    std::vector<std::vector<Row>> rows_;
    std::vector<std::pair<std::size_t, std::size_t>> pairs_;
    std::vector<PairRow> pair_rows_;
};

/// The along-track separation of body a from body b (b's radius times the signed angle from b's
/// position to a's about b's orbit normal, truth.hpp) at the given times.
class AlongTrackRecorder : public FlightObserver {
  public:
    AlongTrackRecorder(std::size_t a, std::size_t b, std::vector<double> times);
    [[nodiscard]] std::vector<double> sample_times() const override { return times_; }
    void sample(const FlightSample& s) override;
    [[nodiscard]] const std::vector<double>& times() const { return times_; }
    [[nodiscard]] const std::vector<double>& along() const { return along_; }

  private:
    std::size_t a_, b_;
    std::vector<double> times_, along_;
};

/// The closest approach of bodies a and b over [t0, t1]: their separation sampled every
/// ≤ `step` (events are nodes too); on each interval where ρ·ρ̇ turns from negative to
/// positive, the minimum of |ρ| on the cubic Hermite interpolant of ρ by golden section.
class ClosestApproach : public FlightObserver {
  public:
    ClosestApproach(std::size_t a, std::size_t b, double t0, double t1, double step);
    [[nodiscard]] std::vector<double> sample_times() const override { return times_; }
    void sample(const FlightSample& s) override;
    void event(const EventRecord& e) override;
    [[nodiscard]] double t() const { return best_t_; }
    [[nodiscard]] double distance() const { return best_; }

  private:
    void node(double t, const Inertial& x1);
    std::size_t a_, b_;
    double t0_, t1_;
    std::vector<double> times_;
    bool have_ = false;
    double last_t_ = 0.0;
    Inertial last_ = Inertial::Zero();
    double best_ = std::numeric_limits<double>::infinity(), best_t_ = 0.0;
};

} // namespace massx
