#pragma once
/// Clohessy–Wiltshire relative motion (paper §1.1).
///
/// Frame: the paper's orbital frame Oxyz ("OCK"): x along-track, y along the orbit normal
/// (direction of the orbital angular momentum), z along the radius vector, away from Earth.
/// Equations of motion, eq. (1):
///     x'' + 2ω z' = 0,   y'' + ω² y = 0,   z'' − 2ω x' − 3ω² z = 0.
/// A state is (x, y, z, ẋ, ẏ, ż) in m and m/s; time is absolute, in s.
/// Source: Shestakov & Ivanov, KIAM preprint 69 (2014); Clohessy & Wiltshire (1960).

#include <Eigen/Dense>

#include <cstddef>
#include <vector>

namespace massx {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using State = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
/// The six constants C1..C6 of eq. (4), stored at indices 0..5, in m.
using Constants = Eigen::Matrix<double, 6, 1>;
/// Constants produced by a unit velocity change: column j is dC/d(v_j), in s.
using ImpulseMap = Eigen::Matrix<double, 6, 3>;

/// Earth's gravitational parameter, m³/s² (IERS Conventions 2010, GM⊕ = 3.986004418e14).
inline constexpr double mu_earth = 3.986004418e14;
inline constexpr double pi = 3.14159265358979323846;

/// Mean motion ω = sqrt(μ/ρ³) of the circular reference orbit, s⁻¹.
[[nodiscard]] double mean_motion(double radius, double mu = mu_earth);

/// Orbital period 2π/ω of the reference orbit, s.
[[nodiscard]] double period(double omega);

/// Checks ω > 0 and finite; throws std::invalid_argument naming `where` otherwise.
void check_mean_motion(double omega, const char* where);

/// The constants C1..C6 of the trajectory through `state` at absolute time t, eq. (4).
[[nodiscard]] Constants constants_from_state(const State& state, double t, double omega);

/// The state at absolute time t on the trajectory with constants C, eqs. (5) and (7).
[[nodiscard]] State state_from_constants(const Constants& c, double t, double omega);

/// State transition matrix Φ(τ): state(t0 + τ) = Φ(τ) · state(t0). CW is time-invariant, so Φ
/// depends only on the elapsed time τ (s, any sign).
[[nodiscard]] Mat6 stm(double tau, double omega);

/// The system matrix F of eq. (1): d(state)/dt = F · state.
[[nodiscard]] Mat6 system_matrix(double omega);

/// Propagates `state` by τ seconds.
[[nodiscard]] State propagate(const State& state, double tau, double omega);

/// dC/dv: the constants of the trajectory of a pure velocity change applied at absolute time t
/// at the origin, i.e. constants_from_state((0, δv), t) = impulse_map(t) · δv.
[[nodiscard]] ImpulseMap impulse_map(double t, double omega);

/// d(impulse_map)/dt.
[[nodiscard]] ImpulseMap impulse_map_rate(double t, double omega);

/// impulse_map(t) and impulse_map_rate(t) together, from one sine and cosine (the same values).
struct ImpulseMaps {
    ImpulseMap map, rate;
};
[[nodiscard]] ImpulseMaps impulse_maps(double t, double omega);

/// A state at an absolute time.
struct Sample {
    double t; ///< s
    State state;
};

/// Most samples sample_trajectory returns.
inline constexpr std::size_t max_samples = 1000000;

/// States at t = from, from + step, ..., to (the last one exactly `to`) of the trajectory through
/// `state` at time t0. Throws std::invalid_argument if step ≤ 0, to < from, a value is not finite
/// or more than max_samples would result.
[[nodiscard]] std::vector<Sample> sample_trajectory(const State& state, double t0, double from,
                                                    double to, double step, double omega);

/// Shape of a CW trajectory, eq. (6).
struct Shape {
    double A;             ///< in-plane amplitude sqrt(C2² + C3²), m
    double B;             ///< out-of-plane amplitude sqrt(C5² + C6²), m
    double phi;           ///< in-plane phase: cos φ = C2/A, sin φ = C3/A, rad (0 when A = 0)
    double psi;           ///< out-of-plane phase: sin ψ = C5/B, cos ψ = C6/B, rad (0 when B = 0)
    double drift_per_rev; ///< d = 6π·C1, m; x changes by −6π·C1 over one revolution
};

/// A, B, φ, ψ and the drift per revolution of the trajectory with constants C.
[[nodiscard]] Shape shape(const Constants& c);

} // namespace massx
