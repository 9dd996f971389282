#include "massx/error_budget.hpp"

#include "odeint_util.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

using namespace massx;

namespace {

using test::paper21;

constexpr double tm21 = 8070.199152; // first drift-stop root of paper 2.1 (reference script)

/// The same root to full precision, for checks that need C̄1 = 0 exactly.
double exact_tm21() {
    // bisection on C̄1 of the full exchange around the reference root
    double a = tm21 - 1.0, b = tm21 + 1.0;
    auto f = [](double tm) { return exchange(paper21(), 0.0, tm).relative[0]; };
    for (int i = 0; i < 100; ++i) {
        const double m = 0.5 * (a + b);
        ((f(a) < 0) == (f(m) < 0) ? a : b) = m;
    }
    return 0.5 * (a + b);
}

/// Miss at t_m of a throw ε_t late with the planned δv and a velocity error, integrated here.
Vec3 integrated_miss(const ExchangeProblem& p, double te, double tm, const Vec3& dv, double et,
                     const Vec3& ev = Vec3::Zero()) {
    State s = test::fly(p.thrower.state, p.epoch, te + et, p.omega);
    s.tail<3>() += dv + ev;
    const State a = test::fly(s, te + et, tm, p.omega);
    const State c = test::fly(p.catcher.state, p.epoch, tm, p.omega);
    return a.head<3>() - c.head<3>();
}

} // namespace

TEST(error_budget, paper_section41_timing) {
    const ExchangeProblem p = paper21();
    const ErrorBudget b = error_budget(p, 0.0, tm21, 1.0);
    const Vec3 dv = exchange(p, 0.0, tm21).thrown.dv;
    // linear sensitivity = central difference of the integrated miss
    const double h = 1e-3;
    const Vec3 fd = (integrated_miss(p, 0, tm21, dv, h) - integrated_miss(p, 0, tm21, dv, -h)) / (2 * h);
    EXPECT_LE((fd - b.timing.sensitivity).norm(), 1e-8);
    // the reference script's values (numerical integration): (−0.18696, 0.00928, −0.82959)
    EXPECT_NEAR(b.timing.sensitivity[0], -0.1869592, 1e-6);
    EXPECT_NEAR(b.timing.sensitivity[1], 0.0092799, 1e-6);
    EXPECT_NEAR(b.timing.sensitivity[2], -0.8295883, 1e-6);
    EXPECT_NEAR(b.timing.max_error_linear, 1.175855, 1e-6);
    // exact bounds: just inside is captured, just outside is not (integrated here)
    for (const double e : {b.timing.max_late, -b.timing.max_early}) {
        EXPECT_LE(integrated_miss(p, 0, tm21, dv, e * (1 - 1e-7)).norm(), 1.0);
        EXPECT_GT(integrated_miss(p, 0, tm21, dv, e * (1 + 1e-7)).norm(), 1.0);
    }
    EXPECT_NEAR(b.timing.max_late, 1.175750, 2e-6);
    EXPECT_NEAR(b.timing.max_early, 1.175959, 2e-6);
}

TEST(error_budget, linear_bounds_agree_with_exact_in_the_small_error_limit) {
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> uu(0.2, 6.0);
    for (int i = 0; i < 200; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double u = uu(rng);
        if (std::abs(std::sin(u)) < 0.1 || std::abs(throw_determinant(u)) < 0.1 * u) continue;
        const double tm = p.epoch + u / p.omega;
        const double R = 1e-2; // small: the miss is linear in the error
        const ErrorBudget b = error_budget(p, p.epoch, tm, R);
        EXPECT_NEAR(b.timing.max_late / b.timing.max_error_linear, 1.0, 1e-3) << test::describe(p);
        EXPECT_NEAR(b.timing.max_early / b.timing.max_error_linear, 1.0, 1e-3) << test::describe(p);
        // worst velocity direction: the bound is exact (the miss is linear in ε)
        const Vec3 dv = exchange(p, p.epoch, tm).thrown.dv;
        const double vb = b.velocity.worst_direction_bound;
        const Vec3 d = b.velocity.worst_direction;
        EXPECT_NEAR(integrated_miss(p, p.epoch, tm, dv, 0.0, vb * d).norm(), R, 1e-6 * R) << test::describe(p);
        const double bb = b.velocity.best_direction_bound;
        EXPECT_NEAR(integrated_miss(p, p.epoch, tm, dv, 0.0, bb * b.velocity.best_direction).norm(), R, 1e-5 * R);
        EXPECT_GE(bb, vb);
        // equal components: the paper's quadratic form
        const double e = b.velocity.equal_component_bound;
        EXPECT_NEAR(integrated_miss(p, p.epoch, tm, dv, 0.0, Vec3(e, e, e)).norm(), R, 1e-6 * R);
        EXPECT_GE(e * std::sqrt(3.0), vb * (1 - 1e-12));
    }
}

TEST(error_budget, timing_bounds_far_below_a_nanosecond_are_found) {
    // a fuzz finding: with a capture radius of 1.4e-101 m the timing root (6e-101 s) was closer
    // to ε = 0 than the scan's 1e-9 root tolerance, taken for the excluded end and lost; the
    // bound came out as the whole window (5706 s) after a million-step scan. The throw is at
    // t = 0, so ε is not absorbed into the time; the fuzz case lands exactly (both bodies at
    // the origin, a nominal miss of 0), the random ones to ~1e-13 m, so R = 1e-9 m there.
    ExchangeProblem p;
    p.omega = 0.0011112056732177735;
    p.thrower.mass = p.catcher.mass = 20.0;
    p.payload_mass = 1.0;
    p.thrower.state << 0, 0, 0, 0, 0.10999999999967258, 0.11;
    p.catcher.state.setZero();
    std::mt19937 rng(test::seed + 3);
    for (int i = 0; i < 20; ++i) {
        if (i > 0) {
            p = test::random_problem(rng);
            p.epoch = 0.0;
        }
        for (const double R : {1e-9, 1e-30, 1.4287342391028437e-101}) {
            if (i > 0 && R < 1e-9) continue;
            const double tm = i == 0 ? 5711.977131347656 : 2.0 / p.omega;
            const ErrorBudget b = error_budget(p, 0.0, tm, R);
            // the random throws' nominal miss (roundoff, ~1e-12 m) shifts their bound by ~1e-3 of R
            const double tol = i == 0 ? 1e-6 : 1e-2;
            EXPECT_NEAR(b.timing.max_late / b.timing.max_error_linear, 1.0, tol) << "R " << R << " " << test::describe(p);
            EXPECT_NEAR(b.timing.max_early / b.timing.max_error_linear, 1.0, tol) << "R " << R << " " << test::describe(p);
        }
    }
}

TEST(error_budget, paper_section42_coefficients) {
    // At the paper's printed u the coefficients as defined by its own formulas; the printed
    // A values (1.0013, 2.3825, 0.8932) are those with 9u in place of 9u² (docs/errata.md).
    for (const auto& [u, A, B, C, D] : {std::array<double, 5>{0.9966, 0.970762, 0.704977, 1.53979, 0.430263},
                                        std::array<double, 5>{0.6798, 0.423439, 0.395185, 0.592857, 0.068241},
                                        std::array<double, 5>{0.1100, 0.0120518, 0.0120513, 0.0121974, 8.03957e-06}}) {
        const auto k = paper_velocity_coefficients(u);
        EXPECT_NEAR(k[0], A, 1e-6 + 1e-5 * A);
        EXPECT_NEAR(k[1], B, 1e-6);
        EXPECT_NEAR(k[2], C, 1e-5);
        EXPECT_NEAR(k[3], D, 1e-5 * std::abs(D) + 1e-10);
    }
}

TEST(error_budget, paper_section43_offcenter) {
    const ErrorBudget b = error_budget(paper21(), 0.0, tm21, 1.0);
    EXPECT_NEAR(b.offcenter.com_shift, 1.0 / 21.0, 1e-15);
    EXPECT_NEAR(b.offcenter.max_drift_per_rev, 12 * pi / 21, 1e-12); // printed ≈ 1.8 m
    // check by the momentum bookkeeping: a radial offset δ of the catch point changes C̄1 by −2δ
    const ExchangeResult r = exchange(paper21(), 0.0, tm21);
    State c = r.catcher_after;
    c[2] += 1.0 / 21.0;
    const double c1 = r.thrower[0] - constants_from_state(c, tm21, 0.0011)[0];
    EXPECT_NEAR(6 * pi * std::abs(c1 - r.relative[0]), b.offcenter.max_drift_per_rev, 1e-9);
}

TEST(error_budget, monte_carlo_matches_analytic_probabilities) {
    const ExchangeProblem p = paper21();
    const ErrorBudget b = error_budget(p, 0.0, tm21, 1.0);
    // 1-D: throw-time error only, nearly linear: P = erf(R / (|s| σ √2))
    ErrorModel m;
    m.capture_radius = 1.0;
    m.throw_time_sigma = 0.9;
    m.samples = 200000;
    m.seed = 42;
    const MonteCarloResult r1 = monte_carlo(p, 0.0, tm21, m, 2);
    const double p1 = std::erf(b.timing.max_error_linear / (m.throw_time_sigma * std::sqrt(2.0)));
    EXPECT_GE(p1, r1.ci95[0]);
    EXPECT_LE(p1, r1.ci95[1]);
    // 3-D: velocity covariance c (Φ_rvᵀΦ_rv)⁻¹ makes the miss isotropic: |miss|²/c ~ χ²(3).
    // The 95% interval must cover the exact probability for about 95% of independent seeds.
    const Mat3 prv = b.velocity.position_from_velocity;
    ErrorModel v;
    v.capture_radius = 1.0;
    v.velocity_covariance = 0.49 * (prv.transpose() * prv).inverse();
    v.samples = 20000;
    const double x = 1.0 / 0.7;
    const double p3 = std::erf(x / std::sqrt(2.0)) - std::sqrt(2.0 / pi) * x * std::exp(-x * x / 2);
    int covered = 0;
    double median = 0.0;
    for (int s = 1; s <= 60; ++s) {
        v.seed = static_cast<std::uint64_t>(s);
        const MonteCarloResult r3 = monte_carlo(p, 0.0, tm21, v, 2);
        covered += (p3 >= r3.ci95[0] && p3 <= r3.ci95[1]) ? 1 : 0;
        median += r3.miss_percentiles[0] / 60;
    }
    EXPECT_GE(covered, 51); // binomial(60, 0.95): mean 57, sd 1.7
    // the median miss of 0.7·χ(3): 0.7 · sqrt(2.365974)
    EXPECT_NEAR(median, 0.7 * std::sqrt(2.3659738843753377), 0.005);
    // no error at all: always captured, no drift
    ErrorModel none;
    none.samples = 1000;
    const double tm = exact_tm21();
    const MonteCarloResult r0 = monte_carlo(p, 0.0, tm, none, 1);
    EXPECT_EQ(r0.captured, 1000u);
    EXPECT_LE(r0.drift_percentiles[4], 1e-9);
}

TEST(error_budget, monte_carlo_is_deterministic_across_threads) {
    ErrorModel m;
    m.throw_time_sigma = 0.5;
    m.velocity_covariance = 1e-8 * Mat3::Identity();
    m.release_position_sigma = Vec3(0.1, 0.2, 0.05);
    m.samples = 50000;
    m.seed = 99;
    const MonteCarloResult a = monte_carlo(paper21(), 0.0, tm21, m, 1);
    const MonteCarloResult b = monte_carlo(paper21(), 0.0, tm21, m, 2);
    const MonteCarloResult c = monte_carlo(paper21(), 0.0, tm21, m, 7);
    EXPECT_EQ(a.captured, b.captured);
    EXPECT_EQ(a.captured, c.captured);
    EXPECT_EQ(a.miss_percentiles, b.miss_percentiles);
    EXPECT_EQ(a.drift_percentiles, c.drift_percentiles);
    EXPECT_EQ(a.drift_mean, b.drift_mean);
    m.seed = 100;
    EXPECT_NE(monte_carlo(paper21(), 0.0, tm21, m, 1).miss_percentiles, a.miss_percentiles);
}

TEST(error_budget, monte_carlo_progress_counts_every_block_and_changes_nothing) {
    // more samples than two progress blocks, not a multiple of one: the callback sees each
    // block's end in order and the total last, and the result is the one without it
    ErrorModel m;
    m.throw_time_sigma = 0.5;
    m.velocity_covariance = 1e-8 * Mat3::Identity();
    m.samples = 2 * monte_carlo_progress_block + 4099;
    m.seed = 7;
    std::vector<std::uint64_t> seen;
    const MonteCarloResult a = monte_carlo(paper21(), 0.0, tm21, m, 2, [&](std::uint64_t done, std::uint64_t total) {
        EXPECT_EQ(total, m.samples);
        seen.push_back(done);
    });
    const std::vector<std::uint64_t> expected{monte_carlo_progress_block, 2 * monte_carlo_progress_block, m.samples};
    EXPECT_EQ(seen, expected);
    const MonteCarloResult b = monte_carlo(paper21(), 0.0, tm21, m, 1);
    EXPECT_EQ(a.captured, b.captured);
    EXPECT_EQ(a.miss_percentiles, b.miss_percentiles);
    EXPECT_EQ(a.drift_percentiles, b.drift_percentiles);
    EXPECT_EQ(a.drift_mean, b.drift_mean);
}

TEST(error_budget, refuses_bad_plans) {
    EXPECT_THROW((void)error_budget(paper21(), 0.0, 2 * pi / 0.0011, 1.0), std::invalid_argument);
    EXPECT_THROW((void)error_budget(paper21(), 0.0, tm21, 0.0), std::invalid_argument);
    ErrorModel m;
    m.velocity_covariance = -Mat3::Identity();
    EXPECT_THROW((void)monte_carlo(paper21(), 0.0, tm21, m, 1), std::invalid_argument);
}

TEST(error_budget, catch_offset_spreads_the_drift_by_its_radial_part) {
    // With only a holding offset σ_z, the drift after capture is 6π·2μ·σ_z·N(0,1):
    // its median |.| is 12π μ σ_z · 0.67449.
    const ExchangeProblem p = paper21();
    ErrorModel m;
    m.catch_offset_sigma = Vec3(0.0, 0.0, 0.2);
    m.samples = 100000;
    const MonteCarloResult r = monte_carlo(p, 0.0, exact_tm21(), m, 2);
    EXPECT_EQ(r.captured, m.samples);
    const double mu = 1.0 / 21.0;
    EXPECT_NEAR(r.drift_percentiles[0], 12 * pi * mu * 0.2 * 0.6744897501960817, 0.01);
    m.catch_offset_sigma = Vec3(0.3, 0.3, 0.0); // along-track and cross-track: no drift
    EXPECT_LE(monte_carlo(p, 0.0, exact_tm21(), m, 1).drift_percentiles[4], 1e-9);
}

TEST(error_budget, paper_coefficients_are_the_quadratic_form_of_the_stm) {
    // A + B + C + 2D = ω² |Φ_rv (1,1,1)|², the STM from cw.cpp (not the coefficient formulas)
    for (double u : {0.1, 0.6798, 0.9966, 2.0, 5.0, 8.0}) {
        const double w = 0.0011;
        const Mat3 prv = stm(u / w, w).topRightCorner<3, 3>();
        const auto k = paper_velocity_coefficients(u);
        EXPECT_NEAR(k[0] + k[1] + k[2] + 2 * k[3], w * w * (prv * Vec3(1, 1, 1)).squaredNorm(),
                    1e-12 * (1 + k[0])) << u;
        EXPECT_NEAR(k[0], w * w * (prv.col(0)).squaredNorm(), 1e-12 * (1 + k[0])) << u;
        EXPECT_NEAR(k[3], w * w * prv.col(0).dot(prv.col(2)), 1e-12 * (1 + std::abs(k[3]))) << u;
    }
}

TEST(error_budget, short_flights_and_planar_orbits_stay_finite) {
    ExchangeProblem p = paper21();
    // a very short flight: the equal-component bound by the stable route
    const ErrorBudget b = error_budget(p, 0.0, 1e-3, 1.0);
    EXPECT_TRUE(std::isfinite(b.velocity.equal_component_bound));
    EXPECT_GT(b.velocity.equal_component_bound, 0.0);
    // a planar orbit caught at u = π: no cross-track error ever misses, the best bound is infinite
    p.thrower.state[1] = p.thrower.state[4] = 0.0;
    const ErrorBudget planar = error_budget(p, 0.0, pi / 0.0011, 1.0);
    EXPECT_FALSE(std::isfinite(planar.velocity.best_direction_bound) && planar.velocity.best_direction_bound < 1e300);
}
