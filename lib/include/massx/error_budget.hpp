#pragma once
/// Execution errors of the throw (paper §4): capture inside a sphere of radius R about the
/// catcher's centre of mass at the planned catch time t_m.
///   §4.1 throw-time error ε_t: the payload leaves at t_e + ε_t from the thrower's actual state
///        then, with the planned δv; the miss is measured at the planned t_m.
///   §4.2 throw-velocity error ε: miss = Φ_rv(τ) ε.
///   §4.3 off-centre catch: the combined centre of mass moves by m/(M_c + m) times the offset.
/// Plus a Monte Carlo over all of them. Frame: the paper's; units m, m/s, s.

#include "massx/optimize.hpp"
#include "massx/validity.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace massx {

/// Most samples monte_carlo() takes (errors.samples in a scenario).
inline constexpr std::uint64_t monte_carlo_max_samples = 20000000;

/// Relative tolerance on a velocity covariance: an eigenvalue down to −tolerance times the
/// largest |eigenvalue| counts as 0 (positive semi-definite), and the scenario reader accepts an
/// asymmetry up to tolerance times the largest |entry|.
inline constexpr double covariance_tolerance = 1e-12;

/// Error model for the Monte Carlo, all zero-mean Gaussian, in the paper's frame.
struct ErrorModel {
    double capture_radius = 1.0;            ///< R, m
    double throw_time_sigma = 0.0;          ///< σ of ε_t, s
    Mat3 velocity_covariance = Mat3::Zero(); ///< of ε (m/s)²
    Vec3 release_position_sigma = Vec3::Zero(); ///< per axis, m
    /// Per axis, m: where the mechanism holds the caught payload, relative to where it arrived
    /// (the combined centre of mass moves by m/(M_c + m) times arrival offset plus this).
    Vec3 catch_offset_sigma = Vec3::Zero();
    std::uint64_t samples = 100000;
    std::uint64_t seed = 1;
};

struct TimingBudget {
    Vec3 sensitivity = Vec3::Zero();  ///< d(miss)/d(ε_t) at 0, m/s
    double max_error_linear = 0.0;    ///< R / |sensitivity|, s
    double max_early = 0.0;           ///< largest |ε_t| < 0 still captured, exactly, s
    double max_late = 0.0;            ///< largest ε_t > 0 still captured, exactly, s
};

struct VelocityBudget {
    double A = 0, B = 0, C = 0, D = 0;       ///< paper's coefficients: R²ω² = Aεx² + Bεy² + Cεz² + 2Dεxεz
    double equal_component_bound = 0.0;      ///< ε ≤ Rω / sqrt(A + B + C + 2D), m/s
    double worst_direction_bound = 0.0;      ///< R / σ_max(Φ_rv), m/s
    Vec3 worst_direction = Vec3::Zero();     ///< unit vector (paper frame)
    double best_direction_bound = 0.0;       ///< R / σ_min(Φ_rv), m/s
    Vec3 best_direction = Vec3::Zero();
    Mat3 position_from_velocity = Mat3::Zero(); ///< Φ_rv(τ), s
};

struct OffCenterBudget {
    double com_shift = 0.0;          ///< max |δr| = m R / (M_c + m), m
    double max_delta_c1 = 0.0;       ///< max |ΔC̄1| = 2 δr over directions, m
    double max_drift_per_rev = 0.0;  ///< 6π max |ΔC̄1|, m
    Vec3 worst_direction = Vec3::Zero(); ///< offset direction giving it (radial), paper frame
    Constants delta_constants = Constants::Zero(); ///< ΔC̄ for the worst direction, m
    Constants max_delta_constants = Constants::Zero(); ///< max over directions of each |ΔC̄i|, m
};

struct MonteCarloResult {
    std::uint64_t samples = 0, seed = 0, captured = 0;
    double capture_probability = 0.0;
    std::array<double, 2> ci95{0.0, 0.0};        ///< Wilson score interval
    std::array<double, 5> miss_percentiles{};    ///< 50, 90, 95, 99, 100 %, m
    std::array<double, 5> drift_percentiles{};   ///< of |drift per rev| after capture, same levels, m
    double drift_mean = 0.0;                     ///< signed mean drift per rev after capture, m
};

inline constexpr std::array<double, 5> percentile_levels{50.0, 90.0, 95.0, 99.0, 100.0};

struct ErrorBudget {
    double t_e = 0.0, t_m = 0.0, capture_radius = 0.0;
    TimingBudget timing;
    VelocityBudget velocity;
    OffCenterBudget offcenter;
    std::optional<MonteCarloResult> monte_carlo;
};

/// 1σ miss ellipsoid at t_m for a throw-velocity error covariance: Σ = Φ_rv cov Φ_rvᵀ.
struct MissEllipsoid {
    Vec3 sigma = Vec3::Zero(); ///< semi-axes, largest first, m
    Mat3 axes = Mat3::Zero();  ///< unit axes as columns, paper frame
};
[[nodiscard]] MissEllipsoid miss_ellipsoid(const Mat3& position_from_velocity, const Mat3& cov);

/// Miss vector at t_m of a throw made ε_t late (negative: early) with the planned δv, m.
[[nodiscard]] Vec3 timing_miss(const ExchangeProblem& p, double t_e, double t_m, const Vec3& dv,
                               double eps_t);

/// The paper's §4.2 coefficients A, B, C, D at u.
[[nodiscard]] std::array<double, 4> paper_velocity_coefficients(double u);

/// The analytic parts (§4.1–§4.3) for the planned throw (t_e, t_m); throws std::invalid_argument
/// when the plan's throw is singular or R is not positive.
[[nodiscard]] ErrorBudget error_budget(const ExchangeProblem& p, double t_e, double t_m,
                                       double capture_radius);

/// A planned throw: from a drift-stop root (the first catch time after t_e that stops the drift,
/// in the window and under the speed limit of `drift_stop`) or from an optimum over a window.
struct PlannedThrow {
    bool ok = false;
    std::string reason; ///< when not ok
    double t_e = 0.0, t_m = 0.0;
};

/// `plan` is "drift-stop", "closest", "min-dv" or "min-time"; throws std::invalid_argument for
/// another name.
[[nodiscard]] PlannedThrow plan_throw(const ExchangeProblem& p, std::string_view plan, double t_e,
                                      const DriftStopOptions& drift_stop,
                                      const SearchWindow& window);

/// Whether any error of the model is non-zero (otherwise every Monte Carlo sample is the
/// nominal throw).
[[nodiscard]] bool has_error_source(const ErrorModel& m);

/// The warning for a Monte Carlo without an error source.
[[nodiscard]] Warning no_error_source_warning(std::uint64_t samples);

/// A long Monte Carlo's progress: called from the calling thread after each block of
/// monte_carlo_progress_block samples with the samples done and the total. It sees no result.
using MonteCarloProgress = std::function<void(std::uint64_t done, std::uint64_t total)>;
inline constexpr std::uint64_t monte_carlo_progress_block = std::uint64_t{1} << 20;

/// Monte Carlo over the error model; deterministic for a seed, whatever the thread count (and
/// with or without progress).
[[nodiscard]] MonteCarloResult monte_carlo(const ExchangeProblem& p, double t_e, double t_m,
                                           const ErrorModel& model, unsigned threads = 1,
                                           const MonteCarloProgress& progress = {});

} // namespace massx
