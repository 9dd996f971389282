#include "massx/error_budget.hpp"

#include "massx/roots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

namespace massx {

Vec3 timing_miss(const ExchangeProblem& p, double t_e, double t_m, const Vec3& dv, double eps) {
    State payload = thrower_state(p, t_e + eps);
    payload.tail<3>() += dv;
    const State at_tm = propagate(payload, t_m - t_e - eps, p.omega);
    return at_tm.head<3>() - catcher_state(p, t_m).head<3>();
}

MissEllipsoid miss_ellipsoid(const Mat3& position_from_velocity, const Mat3& cov) {
    const Mat3& prv = position_from_velocity;
    const Mat3 s = prv * cov * prv.transpose();
    Eigen::SelfAdjointEigenSolver<Mat3> es(0.5 * (s + s.transpose()));
    MissEllipsoid e;
    for (int i = 0; i < 3; ++i) { // eigenvalues ascend: reverse to largest first
        e.sigma[i] = std::sqrt(std::max(0.0, es.eigenvalues()[2 - i]));
        Vec3 a = es.eigenvectors().col(2 - i);
        Eigen::Index k = 0;
        (void)a.cwiseAbs().maxCoeff(&k);
        e.axes.col(i) = a[k] < 0.0 ? Vec3(-a) : a;
    }
    return e;
}

std::array<double, 4> paper_velocity_coefficients(double u) {
    const double s = std::sin(u), c = std::cos(u);
    return {8.0 * (1.0 - c) + 12.0 * s * (s - 2.0 * u) + 9.0 * u * u, s * s,
            5.0 + 3.0 * c * c - 8.0 * c, 6.0 * (s - u) * (c - 1.0)};
}

namespace {

/// The timing-bound scan (exact_timing_bound): its step is a quarter of the linear bound, at
/// most the window over timing_window_steps; timing_near_steps such steps are scanned first,
/// then the rest of the window in at most timing_far_steps.
constexpr double timing_step_fraction = 0.25;
constexpr double timing_window_steps = 64.0;
constexpr double timing_near_steps = 4096.0;
constexpr double timing_far_steps = 1e6;
/// Steps of one ulp towards 0 to reach the captured side of a timing root.
constexpr int timing_root_nudges = 4;

/// A late throw is searched up to this fraction of the flight time (at the full flight time the
/// payload would leave as it should arrive).
constexpr double max_late_fraction = 0.999;

/// Most threads monte_carlo() starts, and the fewest samples for which it starts more than one.
constexpr unsigned max_threads = 64;
constexpr std::uint64_t min_parallel_samples = 4096;

/// The 97.5 % quantile of the standard normal distribution, for the Wilson 95 % interval.
constexpr double z_95 = 1.959963984540054;

/// Largest |ε| in direction `sign` with |miss(ε')| ≤ R for all 0 ≤ |ε'| ≤ |ε| (up to `cap`):
/// the first root of |miss| − R after 0, by the shared scan (roots.hpp), so that a brief exit
/// from the sphere between two samples (a local maximum of the miss) is caught as a double
/// crossing. A miss that is not a number counts as outside.
double exact_timing_bound(const ExchangeProblem& p, double t_e, double t_m, const Vec3& dv,
                          double R, double linear, double sign, double cap) {
    auto f = [&](double e) {
        const double d = timing_miss(p, t_e, t_m, dv, sign * e).norm() - R;
        return std::isfinite(d) ? d : std::numeric_limits<double>::max();
    };
    if (f(0.0) > 0.0) return 0.0;
    // a quarter of the linear bound: the miss is close to linear over one step
    const double widest = cap / timing_window_steps;
    const double h =
        std::min(std::isfinite(linear) ? timing_step_fraction * linear : widest, widest);
    // timing_near_steps such steps, then (if the miss is still inside, which needs a miss that
    // stops growing) the rest of the window in at most timing_far_steps
    const double near = std::min(cap, timing_near_steps * h);
    // The scan runs in units of the step, x = ε / h: roots are told apart from the excluded end
    // ε = 0 and from each other to 1e-9 in x (roots.hpp, root_tolerance), not 1e-9 s, so a bound
    // far below a nanosecond (a capture radius of 1e-30 m) is found, not taken for the end and
    // lost (a fuzz finding: the bound came out as the whole window, after a million-step scan).
    auto g = [&](double x) { return f(x * h); };
    auto roots = find_roots(g, RootWindow{0.0, near / h, false}, 1.0, 1);
    if (roots.empty() && near < cap)
        roots = find_roots(g, RootWindow{near / h, cap / h, false},
                           std::max(1.0, (cap - near) / (h * timing_far_steps)), 1);
    if (roots.empty()) return cap;
    // the captured side of the crossing (a root a hair outside would overstate the bound)
    double x = roots.front() * h;
    for (int i = 0; i < timing_root_nudges && f(x) > 0.0 && x > 0.0; ++i)
        x = std::nextafter(x, 0.0);
    return f(x) > 0.0 ? 0.0 : x;
}

std::uint64_t splitmix64(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

/// Uniform in (0, 1] from a counter: the k-th number of sample i.
double uniform(std::uint64_t seed, std::uint64_t i, std::uint64_t k) {
    const std::uint64_t r = splitmix64(splitmix64(seed ^ (i * 0xD1B54A32D192ED03ull)) + k);
    return (static_cast<double>(r >> 11) + 1.0) * 0x1.0p-53;
}

/// Four pairs of standard normals for sample i (Box–Muller).
std::array<double, 8> normals(std::uint64_t seed, std::uint64_t i) {
    std::array<double, 8> z{};
    for (std::uint64_t k = 0; k < 4; ++k) {
        const double r = std::sqrt(-2.0 * std::log(uniform(seed, i, 2 * k)));
        const double a = 2.0 * pi * uniform(seed, i, 2 * k + 1);
        z[2 * k] = r * std::cos(a);
        z[2 * k + 1] = r * std::sin(a);
    }
    return z;
}

double percentile(std::vector<double>& v, double q) {
    if (v.empty()) return 0.0;
    auto rank = static_cast<std::size_t>(std::ceil(q / 100.0 * static_cast<double>(v.size())));
    rank = std::clamp<std::size_t>(rank, 1, v.size()) - 1;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(rank), v.end());
    return v[rank];
}

} // namespace

ErrorBudget error_budget(const ExchangeProblem& p, double t_e, double t_m, double capture_radius) {
    const double R = capture_radius;
    if (!std::isfinite(R) || !(R > 0.0))
        throw std::invalid_argument(
            fmt::format("error_budget: capture radius must be positive and finite, got {}", R));
    const ExchangeResult ex = exchange(p, t_e, t_m);
    if (!ex.ok())
        throw std::invalid_argument(fmt::format("error_budget: the planned throw is singular: {}",
                                                explain(ex.thrown.status)));
    ErrorBudget b;
    b.t_e = t_e;
    b.t_m = t_m;
    b.capture_radius = R;
    const double w = p.omega, tau = t_m - t_e;
    const Mat6 phi = stm(tau, w);
    const Vec3& dv = ex.thrown.dv;

    // §4.1: d(miss)/dε = −[Φ(τ) F (0, δv)]_r, since the thrower's own motion cancels.
    State kick = State::Zero();
    kick.tail<3>() = dv;
    b.timing.sensitivity = -(phi * (system_matrix(w) * kick)).head<3>();
    const double sn = b.timing.sensitivity.norm();
    b.timing.max_error_linear = sn > 0.0 ? R / sn : std::numeric_limits<double>::max();
    b.timing.max_late = exact_timing_bound(p, t_e, t_m, dv, R, b.timing.max_error_linear, 1.0,
                                           max_late_fraction * tau);
    b.timing.max_early = exact_timing_bound(p, t_e, t_m, dv, R, b.timing.max_error_linear, -1.0,
                                            period(w));

    // §4.2
    VelocityBudget& v = b.velocity;
    v.position_from_velocity = phi.topRightCorner<3, 3>();
    const auto k = paper_velocity_coefficients(w * tau);
    v.A = k[0];
    v.B = k[1];
    v.C = k[2];
    v.D = k[3];
    // R ω / sqrt(A + B + C + 2D) = R / |Φ_rv (1, 1, 1)|, computed the second way: the first
    // cancels catastrophically for short flights
    v.equal_component_bound = R / (v.position_from_velocity * Vec3(1, 1, 1)).norm();
    // singular values of Φ_rv: square roots of the eigenvalues of Φ_rvᵀ Φ_rv (ascending)
    const Eigen::SelfAdjointEigenSolver<Mat3> es(v.position_from_velocity.transpose() *
                                                 v.position_from_velocity);
    v.worst_direction_bound = R / std::sqrt(es.eigenvalues()[2]);
    v.worst_direction = es.eigenvectors().col(2);
    v.best_direction_bound = R / std::sqrt(std::max(es.eigenvalues()[0], 0.0));
    v.best_direction = es.eigenvectors().col(0);
    for (Vec3* d : {&v.worst_direction, &v.best_direction}) { // sign: largest component > 0
        Eigen::Index i = 0;
        (void)d->cwiseAbs().maxCoeff(&i);
        if ((*d)[i] < 0.0) *d = -*d;
    }

    // §4.3: the catcher's constants change by L(t_m)(δr, 0); the relative ones by minus that.
    OffCenterBudget& o = b.offcenter;
    const double mu = p.payload_mass / (p.catcher.mass + p.payload_mass);
    o.com_shift = mu * R;
    Eigen::Matrix<double, 6, 3> lpos;
    for (int j = 0; j < 3; ++j) {
        State e = State::Zero();
        e[j] = 1.0;
        lpos.col(j) = constants_from_state(e, t_m, w);
    }
    o.worst_direction = Vec3(0, 0, 1); // C̄1 = ẋ/ω + 2z feels only the radial offset
    o.delta_constants = -lpos * (o.com_shift * o.worst_direction);
    o.max_delta_c1 = std::abs(o.delta_constants[0]);
    o.max_drift_per_rev = 6.0 * pi * o.max_delta_c1;
    for (int i = 0; i < 6; ++i) o.max_delta_constants[i] = o.com_shift * lpos.row(i).norm();
    return b;
}

bool has_error_source(const ErrorModel& m) {
    return m.throw_time_sigma != 0.0 || m.velocity_covariance.cwiseAbs().maxCoeff() != 0.0 ||
           m.release_position_sigma.cwiseAbs().maxCoeff() != 0.0 ||
           m.catch_offset_sigma.cwiseAbs().maxCoeff() != 0.0;
}

Warning no_error_source_warning(std::uint64_t samples) {
    return {"monte_carlo_error_sources", 0.0, 0.0,
            fmt::format("the Monte Carlo has no error source (every sigma and the covariance in "
                        "the errors block are 0 or absent): all {} samples are the nominal throw, "
                        "so its capture probability says nothing",
                        samples)};
}

PlannedThrow plan_throw(const ExchangeProblem& p, std::string_view plan, double t_e,
                        const DriftStopOptions& drift_stop, const SearchWindow& window) {
    PlannedThrow out;
    if (plan == "drift-stop") {
        DriftStopOptions o = drift_stop;
        o.max_roots = 1;
        const DriftStopResult r = solve_drift_stop(p, t_e, o);
        if (r.status != DriftStopStatus::ok) {
            out.reason = r.reason;
            return out;
        }
        out = {true, "", r.solutions[0].t_e, r.solutions[0].t_m};
        return out;
    }
    const auto objective = parse_objective(plan);
    if (!objective)
        throw std::invalid_argument(fmt::format("plan_throw: unknown plan \"{}\"", plan));
    const OptimizeResult r = optimize(p, *objective, window);
    if (r.status != OptimizeStatus::ok) {
        out.reason = r.reason;
        return out;
    }
    out = {true, "", r.optima[0].exchange.t_e, r.optima[0].exchange.t_m};
    return out;
}

MonteCarloResult monte_carlo(const ExchangeProblem& p, double t_e, double t_m,
                             const ErrorModel& model, unsigned threads, const MonteCarloProgress& progress) {
    const ExchangeResult ex = exchange(p, t_e, t_m);
    if (!ex.ok())
        throw std::invalid_argument("monte_carlo: the planned throw is singular");
    if (model.samples == 0 || model.samples > monte_carlo_max_samples)
        throw std::invalid_argument(fmt::format("monte_carlo: samples must be in [1, {}], got {}",
                                                monte_carlo_max_samples, model.samples));
    Mat3 lv = Mat3::Zero();
    if (model.velocity_covariance.squaredNorm() > 0.0) {
        Eigen::SelfAdjointEigenSolver<Mat3> es(model.velocity_covariance);
        if (es.eigenvalues().minCoeff() <
            -covariance_tolerance * es.eigenvalues().cwiseAbs().maxCoeff())
            throw std::invalid_argument(
                fmt::format("monte_carlo: velocity covariance is not positive semi-definite, has "
                            "eigenvalue {}",
                            es.eigenvalues().minCoeff()));
        lv = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
    }
    const double w = p.omega, tau = t_m - t_e, R = model.capture_radius;
    const double m = p.payload_mass, kt = m / p.thrower.mass, mu = m / (p.catcher.mass + m);
    const State xt = thrower_state(p, t_e);
    const State xc = catcher_state(p, t_m);
    const Vec3 dv = ex.thrown.dv;
    const std::uint64_t n = model.samples;
    std::vector<double> miss(n), drift(n);

    auto run = [&](std::uint64_t lo, std::uint64_t hi) {
        for (std::uint64_t i = lo; i < hi; ++i) {
            const auto z = normals(model.seed, i);
            const double et = model.throw_time_sigma * z[0];
            const Vec3 ev = lv * Vec3(z[1], z[2], z[3]);
            const Vec3 er = model.release_position_sigma.cwiseProduct(Vec3(z[4], z[5], z[6]));
            const State thrower = propagate(xt, et, w); // the thrower when the throw happens
            State payload = thrower;
            payload.head<3>() += er;
            payload.tail<3>() += dv + ev;
            const State arrive = propagate(payload, tau - et, w);
            const Vec3 d = arrive.head<3>() - xc.head<3>();
            miss[i] = d.norm();
            // C̄1 after a capture at offset d (plus the holding offset): the combined centre of
            // mass moves by μ times it; only its radial part changes C1 = ẋ/ω + 2z
            const double vt_x = thrower[3] - kt * (dv[0] + ev[0]);
            const double c1t = vt_x / w + 2.0 * thrower[2];
            const double vc_x = (1.0 - mu) * xc[3] + mu * arrive[3];
            const double hold_z = d[2] + model.catch_offset_sigma[2] * z[7];
            const double c1c = vc_x / w + 2.0 * (xc[2] + mu * hold_z);
            drift[i] = 6.0 * pi * (c1t - c1c);
        }
    };
    // block by block, so that a progress callback runs between them; each sample depends on
    // its index alone, so the blocks and the threads change no result
    const unsigned nt = std::max(1u, std::min(threads, max_threads));
    for (std::uint64_t b0 = 0; b0 < n; b0 += monte_carlo_progress_block) {
        const std::uint64_t b1 = std::min(n, b0 + monte_carlo_progress_block), bn = b1 - b0;
        if (nt == 1 || bn < min_parallel_samples) {
            run(b0, b1);
        } else {
            std::vector<std::thread> pool;
            const std::uint64_t chunk = (bn + nt - 1) / nt;
            for (unsigned t = 0; t < nt; ++t) {
                const std::uint64_t lo = b0 + t * chunk, hi = std::min(b1, lo + chunk);
                if (lo < hi) pool.emplace_back(run, lo, hi);
            }
            for (auto& th : pool) th.join();
        }
        if (progress) progress(b1, n);
    }

    MonteCarloResult r;
    r.samples = n;
    r.seed = model.seed;
    std::vector<double> captured_drift;
    double sum = 0.0;
    for (std::uint64_t i = 0; i < n; ++i) { // in index order: the same bytes for any thread count
        if (miss[i] <= R) {
            ++r.captured;
            sum += drift[i];
            captured_drift.push_back(std::abs(drift[i]));
        }
    }
    const double nn = static_cast<double>(n), ph = static_cast<double>(r.captured) / nn;
    const double z = z_95, z2 = z * z;
    const double centre = (ph + z2 / (2 * nn)) / (1 + z2 / nn);
    const double half = z * std::sqrt(ph * (1 - ph) / nn + z2 / (4 * nn * nn)) / (1 + z2 / nn);
    r.capture_probability = ph;
    r.ci95 = {std::max(0.0, centre - half), std::min(1.0, centre + half)};
    r.drift_mean = r.captured ? sum / static_cast<double>(r.captured) : 0.0;
    for (std::size_t k = 0; k < percentile_levels.size(); ++k) {
        r.miss_percentiles[k] = percentile(miss, percentile_levels[k]);
        r.drift_percentiles[k] = percentile(captured_drift, percentile_levels[k]);
    }
    return r;
}

} // namespace massx
