#pragma once
/// The truth model's forces and frames: two-body (+ J2, + drag) gravity about a circular
/// Kepler reference orbit, the maps between its CW frame and inertial space, and plain flights
/// of bodies without events (flight.hpp flies bodies through throws and catches).
///
/// Reference orbit. The CW reference point moves on the circular Kepler orbit of radius r with
/// inclination i, right ascension of the ascending node Ω and argument of latitude
/// u(t) = u0 + ω (t − epoch), ω = sqrt(μ/r³). Its unit vectors (inertial, EME2000-like axes):
///   P = (cos Ω, sin Ω, 0), Q = (−sin Ω cos i, cos Ω cos i, sin i), e_n = (sin Ω sin i, −cos Ω sin i, cos i),
///   e_r = cos u P + sin u Q (radial), e_t = −sin u P + cos u Q (along-track).
/// From CW to inertial (rectilinear): with ρ = z e_r + x e_t + y e_n (paper frame: x along-track,
/// y orbit normal, z radial),
///   r = r_ref + ρ,   v = v_ref + ż e_r + ẋ e_t + ẏ e_n + ω e_n × ρ.
///
/// Integration: Boost.Odeint's Runge–Kutta–Fehlberg 7(8), controlled, relative tolerance rtol
/// and absolute tolerance rtol · r; all bodies of a phase in one system, so that they share the
/// step sequence and their differences are accurate far below a millimetre. fly() here has no
/// events and no cap on its steps (the tests' reference flights use it); the library's flights
/// are flight.hpp's.
///
/// Precision: in double the absolute position stops improving at about 1.5e-6 m after 10
/// revolutions (rtol ≲ 1e-15: the rounding of 7e6 m positions, ulp 1e-9 m, over the steps).
/// TruthModel::extended integrates on long double states instead (x86-64: the 80-bit x87
/// format, 64-bit significand, ulp 2048 times finer; where long double is double, as with MSVC,
/// it changes nothing): the state, the time, the RKF78 coefficients and the tolerances, in
/// fly and every flight of flight.hpp (the plans of truth.hpp, keeps, OEM files). Inputs and outputs
/// stay double (Inertial). Against Kepler's equation it reaches 7.9e-7 m at rtol 3e-16 and
/// 3.2e-7 m at 1e-16 (docs/truth.md, "Precision"), at 5–9 times double's cost. fly_with_stm stays in double whatever the model says: its STM is only
/// the Jacobian of retarget's Newton steps, whose convergence is checked by a fly_plan.

#include "massx/exchange.hpp"
#include "massx/safety.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace massx {

/// Earth, as the truth model's defaults (IERS 2010 / EGM2008); its μ is mu_earth (cw.hpp).
inline constexpr double earth_equatorial_radius = 6378136.3; ///< m
inline constexpr double earth_j2 = 1.0826266835e-3;

/// Most revolutions flown after the catch to measure the drift.
inline constexpr int max_truth_revs = 1000;

struct ReferenceOrbit {
    double radius = 0.0;      ///< m
    double mu = mu_earth;     ///< m³/s²
    double inclination = 0.0; ///< rad
    double raan = 0.0;        ///< rad
    double arg_latitude = 0.0; ///< at the epoch, rad
    double epoch = 0.0;       ///< s
    [[nodiscard]] double omega() const;
};

/// Earth's rotation rate (IERS), rad/s: the atmosphere co-rotates with it.
inline constexpr double earth_rotation_rate = 7.292115e-5;

/// Cannonball drag of one body: a = −½ ρ(h) (c_d A / m) |v_r| v_r, v_r = v − ω_E × r.
struct DragBody {
    double cd = 0.0;   ///< drag coefficient
    double area = 0.0; ///< m²
};

/// The drag model: per body, the thrower (holding the payload before the throw, with mass
/// M_t + m), the payload in flight, and the catcher (holding it after the catch, M_c + m).
struct DragModel {
    DragBody thrower, payload, catcher;
    double rotation_rate = earth_rotation_rate; ///< of the atmosphere, rad/s, about +z
};

/// The exponential atmosphere of Vallado (Fundamentals of Astrodynamics, table 8-4):
/// ρ = ρ0 exp(−(h − h0)/H) in the band holding the altitude h = |r| − R_E (m), kg/m³; 0 above
/// 1000 km's band (the table's last band, extended).
[[nodiscard]] double atmosphere_density(double altitude);

/// The truth model's gravity (scenario truth.gravity, truth --gravity): "two-body" | "j2".
enum class Gravity { two_body, j2 };
/// The truth model's arithmetic (scenario truth.precision): "double" | "extended" (see
/// "Precision" above).
enum class Precision { double_precision, extended };

/// The names the scenario and the command line use, and back (nullopt: not a name).
[[nodiscard]] std::string_view to_string(Gravity g);
[[nodiscard]] std::string_view to_string(Precision p);
[[nodiscard]] std::optional<Gravity> parse_gravity(std::string_view name);
[[nodiscard]] std::optional<Precision> parse_precision(std::string_view name);

struct TruthModel {
    ReferenceOrbit reference;
    bool j2 = true;                       ///< false: two-body
    double earth_radius = earth_equatorial_radius;
    double j2_coefficient = earth_j2;
    double rtol = 1e-12;
    bool extended = false;                ///< long double states (see "Precision" above)
    std::optional<DragModel> drag;        ///< none: no atmosphere
};

/// The tightest rtol a scenario may ask for, per precision: below 1e-14 double's rounding
/// dominates and RKF78 only takes more steps; long double's goes ~2000 times further.
inline constexpr double min_rtol_double = 1e-14;
inline constexpr double min_rtol_extended = 1e-17;

/// Position and velocity, inertial, m and m/s.
using Inertial = State;

/// The reference point's inertial state at t, and its axes (columns e_r, e_t, e_n).
[[nodiscard]] Inertial reference_state(const ReferenceOrbit& ref, double t);
[[nodiscard]] Mat3 reference_axes(const ReferenceOrbit& ref, double t);

/// A CW state (paper frame) at t to inertial, and back (the map above and its inverse).
[[nodiscard]] Inertial cw_to_inertial(const ReferenceOrbit& ref, double t, const State& cw);
[[nodiscard]] State inertial_to_cw(const ReferenceOrbit& ref, double t, const Inertial& x);

/// The state of `body` relative to `origin` in the origin's own CW frame (paper frame: x along
/// its velocity's transverse direction, y along its orbit normal, z radial), rectilinear, with
/// the origin's instantaneous rate |h|/r². The relative orbit of two bodies in truth.
[[nodiscard]] State relative_state(const Inertial& body, const Inertial& origin);

/// Gravitational acceleration at r: −μ r/|r|³, plus J2 when the model has it.
[[nodiscard]] Vec3 gravity(const TruthModel& m, const Vec3& r);

/// Drag acceleration of a body with ballistic coefficient bc = c_d A / m (m²/kg).
[[nodiscard]] Vec3 drag_acceleration(const TruthModel& m, const Inertial& x, double bc);

/// Flies several bodies from t0 to t1 together (one step sequence); ballistic[k] = c_d A / m of
/// body k (empty: none; used only when the model has drag); no events (flight.hpp has them). Throws std::invalid_argument for
/// t1 < t0 or non-finite input.
[[nodiscard]] std::vector<Inertial> fly(const TruthModel& m, std::vector<Inertial> bodies,
                                        double t0, double t1,
                                        const std::vector<double>& ballistic = {});

/// One body with its 6×6 state transition matrix over [t0, t1].
struct FlightWithStm {
    Inertial state;
    Mat6 stm;
};
[[nodiscard]] FlightWithStm fly_with_stm(const TruthModel& m, const Inertial& x0, double t0,
                                         double t1, double ballistic = 0.0);

} // namespace massx
