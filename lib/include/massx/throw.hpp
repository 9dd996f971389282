#pragma once
/// The throw (paper §1.2): the payload velocity that makes it reach the catcher at t_m.
///
/// Generalises eq. (8) to a catcher on an arbitrary CW trajectory: with τ = t_m − t_e and
/// u = ωτ, the payload leaves the thrower's position r_t(t_e) and must arrive at the catcher's
/// position r_c(t_m), so
///     Φ_rv(τ) · v_s = r_c(t_m) − Φ_rr(τ) · r_t(t_e),
/// where Φ_rr, Φ_rv are blocks of the state transition matrix. In-plane (x, z) the determinant
/// of Φ_rv is −Δ/ω² with Δ = 3u sin u − 8(1 − cos u); out of plane it is sin u / ω.
/// Frame: the paper's (cw.hpp). Units: m, m/s, s.

#include "massx/cw.hpp"

#include <string>
#include <string_view>

namespace massx {

enum class ThrowStatus {
    ok,
    nonpositive_flight_time, ///< u = ω(t_m − t_e) < min_flight_angle: no flight
    in_plane_singular,       ///< Δ = 0: no in-plane velocity reaches the catcher (or not uniquely)
    out_of_plane_singular,   ///< sin u = 0 with a cross-track offset to make up
};

/// Short machine-readable name of a status ("ok", "nonpositive_flight_time", ...).
[[nodiscard]] std::string_view to_string(ThrowStatus s);

/// One sentence saying why a throw with this status has no solution.
[[nodiscard]] std::string_view explain(ThrowStatus s);

/// Δ = 3u sin u − 8(1 − cos u), the in-plane determinant of eq. (8) (times −ω²).
[[nodiscard]] double throw_determinant(double u);

/// Relative tolerance under which Φ_rv counts as singular: the ratio of its smallest to its
/// largest singular value in-plane, |sin u| out of plane.
inline constexpr double singular_tolerance = 1e-10;

/// Shortest flight accepted, in radians of the reference orbit (u = ωτ).
inline constexpr double min_flight_angle = 1e-9;

/// Condition number σ_max/σ_min of Φ_rv's in-plane block above which a throw is reported as
/// ill-conditioned (a warning "ill_conditioned_throw"; truth --retarget names it as the cause
/// of a failure). Measured by scripts/conditioning_experiment.py (--cases 400, seed 25 with
/// --near-singular 0.05 and seed 26 with --near-singular 0.3 periods; table in
/// docs/conditioning.md): of the drift-stop plans with a condition number below 1000, 10
/// of 215 (5%) could not be retargeted in truth; at or above it 63 of 186 (34%), about a third
/// in each of the bins [1e3, 3e3), [3e3, 1e4) and above 1e4. σ_max itself does not separate
/// them: it depends on the flight time alone (about 3τ for long flights) and was 1.9e4–3.3e4 m
/// per m/s for the failed and the retargeted plans alike.
inline constexpr double ill_conditioned_threshold = 1000.0;

/// How sensitive a throw is: what an execution error does to the catch, and how close the
/// transfer is to singular. Φ_rv(τ) maps a δv error to the payload's position at t_m, so
/// σ_max(Φ_rv) is the largest miss per unit δv error (paper §4.2 bounds ε by R/σ_max); solving
/// the throw maps an aim point to δv by Φ_rv⁻¹, so 1/σ_min is the largest change of δv per
/// metre the aim point (or the model's prediction of it) moves. Near Δ = 0 the in-plane block
/// is nearly singular: its condition number σ_max/σ_min (in-plane) grows without bound, while
/// σ_max stays of order 3τ. Frame: the paper's; units as stated.
struct ThrowConditioning {
    double miss_per_dv = 0.0;      ///< σ_max(Φ_rv(τ)), m per m/s
    double dv_per_miss = 0.0;      ///< 1/σ_min(Φ_rv(τ)), m/s per m (all three axes)
    double condition_number = 0.0; ///< σ_max/σ_min of Φ_rv's in-plane (x, z) block, ≥ 1
    /// ∂miss/∂t_e with δv and t_m held (the throw made late from the thrower's state then):
    /// −Φ_vv(τ) δv, m/s (error_budget's timing sensitivity)
    Vec3 miss_per_te = Vec3::Zero();
    /// condition_number > ill_conditioned_threshold
    [[nodiscard]] bool ill_conditioned() const { return condition_number > ill_conditioned_threshold; }
};

/// The conditioning of a throw δv (paper frame, m/s) over a flight of τ s. σ_max, σ_min from the
/// block structure: in-plane σ_max σ_min = |Δ|/ω², σ_max² + σ_min² = ‖Φ_rv,xz‖_F²; out of plane
/// |sin u|/ω. Requires ω > 0 and τ > 0; a singular transfer gives +∞ for dv_per_miss and
/// condition_number.
[[nodiscard]] ThrowConditioning throw_conditioning(double flight_time, double omega, const Vec3& dv);

/// The warning of an ill-conditioned throw, prefixed by `label`: "the throw is ill-conditioned:
/// 1 mm/s of dv error moves the catch by X m; ..." with 1/σ_min and the condition number.
[[nodiscard]] std::string ill_conditioned_message(const ThrowConditioning& k, const std::string& label = "");

/// dσ_max(Φ_rv(τ))/dτ (dimensionless): u₁ᵀ Φ_vv(τ) v₁ for the leading singular pair, since
/// dΦ_rv/dτ = Φ_vv. Where two singular values tie (in-plane and cross-track) it is one of the two
/// one-sided derivatives.
[[nodiscard]] double miss_per_dv_rate(double flight_time, double omega);

struct ThrowSolution {
    ThrowStatus status = ThrowStatus::ok;
    double u = 0.0;     ///< ω (t_m − t_e), rad
    double delta = 0.0; ///< Δ(u)
    Vec3 payload_velocity = Vec3::Zero(); ///< payload velocity just after release, m/s
    Vec3 dv = Vec3::Zero();               ///< ejection velocity relative to the thrower, m/s
    State arrival = State::Zero();        ///< payload state at t_m (position = catcher's)
    Vec3 ddv_dte = Vec3::Zero();          ///< ∂δv/∂t_e at fixed t_m, m/s²
    Vec3 ddv_dtm = Vec3::Zero();          ///< ∂δv/∂t_m at fixed t_e, m/s²
    ThrowConditioning conditioning;       ///< of dv over the flight (set when status is ok)
};

/// Ejection velocity that makes the payload reach the catcher at t_m = t_e + flight_time,
/// eq. (8) generalised. `thrower` is the state of thrower-plus-payload just before release and
/// `catcher` the catcher's state, both at t_e. When sin u = 0 and there is no cross-track
/// offset, every ẏ reaches the catcher: the one with δẏ = 0 (least |δv|) is returned.
/// A singular or non-positive flight returns its status and zero vectors, never NaN (so does a
/// throw whose velocities overflow a double). Non-finite states throw std::invalid_argument.
[[nodiscard]] ThrowSolution solve_throw(const State& thrower, const State& catcher,
                                        double flight_time, double omega);

} // namespace massx
