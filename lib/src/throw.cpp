#include "massx/throw.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <Eigen/SVD>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace massx {

std::string_view to_string(ThrowStatus s) {
    switch (s) {
    case ThrowStatus::ok: return "ok";
    case ThrowStatus::nonpositive_flight_time: return "nonpositive_flight_time";
    case ThrowStatus::in_plane_singular: return "in_plane_singular";
    case ThrowStatus::out_of_plane_singular: return "out_of_plane_singular";
    }
    return "ok";
}

std::string_view explain(ThrowStatus s) {
    switch (s) {
    case ThrowStatus::ok: return "the throw reaches the catcher";
    case ThrowStatus::nonpositive_flight_time: {
        static const std::string text = fmt::format(
            "the catch time must be later than the throw time, by at least {0} rad of the "
            "reference orbit (u = omega*(t_m - t_e) >= {0})",
            min_flight_angle);
        return text;
    }
    case ThrowStatus::in_plane_singular:
        return "singular transfer: Delta = 3u sin u - 8(1 - cos u) = 0, no in-plane ejection "
               "velocity reaches the catcher";
    case ThrowStatus::out_of_plane_singular:
        return "singular transfer: sin u = 0 with a cross-track offset, no out-of-plane ejection "
               "velocity reaches the catcher";
    }
    return "";
}

double throw_determinant(double u) {
    const double h = std::sin(0.5 * u);
    return 3.0 * u * std::sin(u) - 16.0 * h * h;
}

namespace {

/// When sin u = 0, a cross-track offset to cover below this times the problem's size counts as
/// none: every ẏ reaches the catcher.
constexpr double out_of_plane_tolerance = 1e-12;

/// The largest singular value, squared, of the in-plane block of ω Φ_rv(τ),
/// [[4s − 3u, −2(1 − c)], [2(1 − c), s]]: with σ_max σ_min = |det| = |Δ| and
/// σ_max² + σ_min² = ‖m‖_F².
double in_plane_smax2(double u, double s, double omc, double delta) {
    const double a = 4.0 * s - 3.0 * u;
    const double fro2 = a * a + s * s + 8.0 * omc * omc;
    return 0.5 * (fro2 + std::sqrt(std::max(0.0, fro2 * fro2 - 4.0 * delta * delta)));
}

/// Solves Φ_rv(τ) v = w for v, or reports why it cannot.
struct PositionFromVelocity {
    double u, s, omc, delta, w;
    bool in_plane_ok;
    bool sin_ok;

    PositionFromVelocity(double u_, double omega) : u(u_), w(omega) {
        s = std::sin(u);
        const double h = std::sin(0.5 * u);
        omc = 2.0 * h * h;
        delta = 3.0 * u * s - 8.0 * omc;
        const double smax2 = in_plane_smax2(u, s, omc, delta);
        in_plane_ok = delta != 0.0 && std::abs(delta) > singular_tolerance * smax2;
        // out of plane the block is sin u: singular relative to the in-plane scale
        sin_ok = std::abs(s) > singular_tolerance * std::sqrt(smax2);
    }

    /// In-plane solution (components x, z); requires in_plane_ok.
    [[nodiscard]] Eigen::Vector2d in_plane(double wx, double wz) const {
        return {-w * (s * wx + 2.0 * omc * wz) / delta,
                w * (2.0 * omc * wx - (4.0 * s - 3.0 * u) * wz) / delta};
    }
};

} // namespace

ThrowConditioning throw_conditioning(double flight_time, double omega, const Vec3& dv) {
    check_mean_motion(omega, "throw_conditioning");
    const double u = omega * flight_time;
    if (!(u > 0.0) || !std::isfinite(u) || !dv.allFinite())
        throw std::invalid_argument(fmt::format(
            "throw_conditioning: the flight must be positive and finite and dv finite, got u = {}", u));
    const double s = std::sin(u), c = std::cos(u);
    const double h = std::sin(0.5 * u);
    const double omc = 2.0 * h * h;
    const double delta = 3.0 * u * s - 8.0 * omc;
    const double in_max = std::sqrt(in_plane_smax2(u, s, omc, delta));
    const double in_min = std::abs(delta) / in_max;
    const double cross = std::abs(s);
    ThrowConditioning k;
    k.miss_per_dv = std::max(in_max, cross) / omega;
    const double smin = std::min(in_min, cross) / omega;
    k.dv_per_miss = smin > 0.0 ? 1.0 / smin : std::numeric_limits<double>::infinity();
    k.condition_number = in_min > 0.0 ? in_max / in_min : std::numeric_limits<double>::infinity();
    // Φ_vv(τ) (cw.hpp's stm): [[1 − 4(1 − c), 0, −2s], [0, c, 0], [2s, 0, c]]
    k.miss_per_te = -Vec3((1.0 - 4.0 * omc) * dv[0] - 2.0 * s * dv[2], c * dv[1], 2.0 * s * dv[0] + c * dv[2]);
    return k;
}

std::string ill_conditioned_message(const ThrowConditioning& k, const std::string& label) {
    return fmt::format("{}the throw is ill-conditioned: 1 mm/s of dv error moves the catch by up to {:.3g} m, "
                       "and 1 cm of error in where the catcher will be needs up to {:.3g} mm/s more dv "
                       "(condition number {:.4g} of the CW map from dv to the catch, above {:g}: the flight "
                       "is close to a singular one, 3u sin u = 8(1 - cos u)); a model error there can "
                       "defeat the re-targeting in truth",
                       label, 1e-3 * k.miss_per_dv, 10.0 * k.dv_per_miss, k.condition_number,
                       ill_conditioned_threshold);
}

double miss_per_dv_rate(double flight_time, double omega) {
    const Mat6 phi = stm(flight_time, omega);
    const Eigen::JacobiSVD<Mat3> svd(phi.topRightCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
    return svd.matrixU().col(0).dot(phi.bottomRightCorner<3, 3>() * svd.matrixV().col(0));
}

ThrowSolution solve_throw(const State& thrower, const State& catcher, double flight_time,
                          double omega) {
    check_mean_motion(omega, "solve_throw");
    if (!thrower.allFinite() || !catcher.allFinite())
        throw std::invalid_argument("solve_throw: the thrower's and the catcher's states must be finite");
    ThrowSolution sol;
    sol.u = omega * flight_time;
    if (!std::isfinite(sol.u) || !(sol.u >= min_flight_angle)) {
        sol.status = ThrowStatus::nonpositive_flight_time;
        return sol;
    }
    const PositionFromVelocity pv(sol.u, omega);
    sol.delta = pv.delta;
    if (!pv.in_plane_ok) {
        sol.status = ThrowStatus::in_plane_singular;
        return sol;
    }
    const Mat6 phi = stm(flight_time, omega);
    const auto prr = phi.topLeftCorner<3, 3>();
    const auto pvr = phi.bottomLeftCorner<3, 3>();
    const auto pvv = phi.bottomRightCorner<3, 3>();
    const Vec3 r_t = thrower.head<3>(), v_t = thrower.tail<3>();
    const State catcher_at_tm = phi * catcher;
    const Vec3 target = catcher_at_tm.head<3>();
    const Vec3 wv = target - prr * r_t;

    // Out of plane: y(t_m) = cos u · y_t + (sin u / ω) · ẏ_s.
    const double scale = std::max({r_t.norm(), target.norm(), 1.0});
    double vy = 0.0;
    if (pv.sin_ok) {
        vy = omega * wv[1] / pv.s;
    } else if (std::abs(wv[1]) <= out_of_plane_tolerance * scale) {
        vy = v_t[1]; // every ẏ reaches: keep δẏ = 0
    } else {
        sol.status = ThrowStatus::out_of_plane_singular;
        return sol;
    }
    const Eigen::Vector2d vxz = pv.in_plane(wv[0], wv[2]);
    const Vec3 v_s(vxz[0], vy, vxz[1]);
    if (!v_s.allFinite()) { // beyond double range: as singular as it gets
        sol.status = ThrowStatus::in_plane_singular;
        return sol;
    }

    // Solves Φ_rv q = rhs with the same factorisation (y row free when sin u = 0).
    auto apply_inverse = [&](const Vec3& rhs) {
        const Eigen::Vector2d q = pv.in_plane(rhs[0], rhs[2]);
        return Vec3(q[0], pv.sin_ok ? omega * rhs[1] / pv.s : 0.0, q[1]);
    };

    sol.payload_velocity = v_s;
    sol.dv = v_s - v_t;
    sol.arrival.head<3>() = target;
    sol.arrival.tail<3>() = pvr * r_t + pvv * v_s;
    // ∂v_s/∂t_m = Φ_rv⁻¹ (v_c(t_m) − v_s(t_m)); ∂v_s/∂t_e = Φ_rv⁻¹ (Φ_vr r_t − Φ_rr v_t + Φ_vv v_s)
    const Vec3 dvs_dtm = apply_inverse(Vec3(catcher_at_tm.tail<3>()) - Vec3(sol.arrival.tail<3>()));
    const Vec3 dvs_dte = apply_inverse(pvr * r_t - prr * v_t + pvv * v_s);
    const Mat6 f = system_matrix(omega);
    const Vec3 a_t = (f * thrower).tail<3>();
    sol.ddv_dtm = dvs_dtm;
    sol.ddv_dte = dvs_dte - a_t;
    if (!sol.dv.allFinite() || !sol.arrival.allFinite() || !sol.ddv_dte.allFinite() ||
        !sol.ddv_dtm.allFinite()) { // overflow: as singular as it gets
        ThrowSolution bad;
        bad.status = ThrowStatus::in_plane_singular;
        bad.u = sol.u;
        bad.delta = sol.delta;
        return bad;
    }
    sol.conditioning = throw_conditioning(flight_time, omega, sol.dv);
    return sol;
}

} // namespace massx
