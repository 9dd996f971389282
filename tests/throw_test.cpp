#include "massx/throw.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace massx;

namespace {

/// Eq. (8) of the paper, typed from the text: catcher at rest at the origin.
Vec3 paper_eq8(const State& s, double u, double w) {
    const double x0 = s[0], y0 = s[1], z0 = s[2];
    const double d = 3 * u * std::sin(u) - 8 * (1 - std::cos(u));
    return {-s[3] - 2 * z0 * w + (x0 * w * std::sin(u) + 2 * z0 * w * (std::cos(u) - 1)) / d,
            -s[4] - y0 * w * std::cos(u) / std::sin(u),
            -s[5] - (2 * x0 * w * (1 - std::cos(u)) + z0 * w * (3 * u * std::cos(u) - 4 * std::sin(u))) / d};
}

} // namespace

TEST(throw_, matches_paper_eq8_for_a_catcher_at_rest) {
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> uu(0.05, 20.0);
    for (int i = 0; i < 1000; ++i) {
        const ExchangeProblem p = test::random_problem(rng, true);
        const double u = uu(rng);
        if (std::abs(std::sin(u)) < 1e-3 || std::abs(throw_determinant(u)) < 1e-3) continue;
        const ThrowSolution th = solve_throw(p.thrower.state, State::Zero(), u / p.omega, p.omega);
        ASSERT_EQ(th.status, ThrowStatus::ok);
        const Vec3 ref = paper_eq8(p.thrower.state, u, p.omega);
        EXPECT_LE(test::rel(th.dv, ref, 1e-3), 1e-9) << "u=" << u << " " << test::describe(p);
    }
}

TEST(throw_, payload_reaches_a_moving_catcher) {
    std::mt19937 rng(test::seed + 1);
    std::uniform_real_distribution<double> uu(0.01, 25.0);
    int checked = 0;
    for (int i = 0; i < 1000; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double tau = uu(rng) / p.omega;
        const ThrowSolution th = solve_throw(p.thrower.state, p.catcher.state, tau, p.omega);
        if (th.status != ThrowStatus::ok) continue;
        ++checked;
        State payload = p.thrower.state;
        payload.tail<3>() = th.payload_velocity;
        const State arrive = propagate(payload, tau, p.omega);
        const State catcher = propagate(p.catcher.state, tau, p.omega);
        const double scale = 1.0 + p.thrower.state.head<3>().norm() + catcher.head<3>().norm();
        EXPECT_LE((arrive.head<3>() - catcher.head<3>()).norm(), 1e-9 * scale) << test::describe(p);
        EXPECT_LE((arrive - th.arrival).norm(), 1e-9 * (1.0 + arrive.norm()));
        EXPECT_LE((th.dv - (th.payload_velocity - p.thrower.state.tail<3>())).norm(), 1e-15);
    }
    EXPECT_GT(checked, 990);
}

TEST(throw_, derivatives_match_finite_differences) {
    std::mt19937 rng(test::seed + 2);
    std::uniform_real_distribution<double> uu(0.05, 12.0);
    for (int i = 0; i < 300; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double u = uu(rng);
        if (std::abs(std::sin(u)) < 0.2 || std::abs(throw_determinant(u)) < 0.2 * u) continue;
        const double te = p.epoch + 100.0, tm = te + u / p.omega, h = 1e-4 / p.omega;
        auto dv = [&](double a, double b) {
            return solve_throw(propagate(p.thrower.state, a - p.epoch, p.omega),
                               propagate(p.catcher.state, a - p.epoch, p.omega), b - a, p.omega)
                .dv;
        };
        const ThrowSolution th = solve_throw(propagate(p.thrower.state, te - p.epoch, p.omega),
                                             propagate(p.catcher.state, te - p.epoch, p.omega),
                                             tm - te, p.omega);
        const Vec3 fd_te = (dv(te + h, tm) - dv(te - h, tm)) / (2 * h);
        const Vec3 fd_tm = (dv(te, tm + h) - dv(te, tm - h)) / (2 * h);
        // central differences err by O((h/d)²), d the distance to a singular flight
        EXPECT_LE((fd_te - th.ddv_dte).norm(), 1e-5 * th.ddv_dte.norm() + 1e-14)
            << "u=" << u << " " << test::describe(p);
        EXPECT_LE((fd_tm - th.ddv_dtm).norm(), 1e-5 * th.ddv_dtm.norm() + 1e-14)
            << "u=" << u << " " << test::describe(p);
    }
}

TEST(throw_, singular_and_degenerate_flights_have_a_status) {
    const double w = 0.0011;
    State t;
    t << 242, 67, 62, -0.1254, 0.11, 0.11;
    EXPECT_EQ(solve_throw(t, State::Zero(), 0.0, w).status, ThrowStatus::nonpositive_flight_time);
    EXPECT_EQ(solve_throw(t, State::Zero(), -5.0, w).status, ThrowStatus::nonpositive_flight_time);
    EXPECT_EQ(solve_throw(t, State::Zero(), std::nan(""), w).status,
              ThrowStatus::nonpositive_flight_time);
    // u = 2π: Δ = 0 and sin u = 0.
    const ThrowSolution full = solve_throw(t, State::Zero(), 2 * pi / w, w);
    EXPECT_EQ(full.status, ThrowStatus::in_plane_singular);
    EXPECT_TRUE(full.dv.allFinite());
    // u = π with a cross-track offset: no ẏ reaches y = 0.
    EXPECT_EQ(solve_throw(t, State::Zero(), pi / w, w).status, ThrowStatus::out_of_plane_singular);
    // u = π without a cross-track offset: every ẏ reaches; δẏ = 0 is returned.
    State flat = t;
    flat[1] = 0.0;
    const ThrowSolution ok = solve_throw(flat, State::Zero(), pi / w, w);
    ASSERT_EQ(ok.status, ThrowStatus::ok);
    EXPECT_EQ(ok.dv[1], 0.0);
    // Δ = 0 away from 2πn: tan(u/2) = 3u/8, found here by bisection on the formula.
    double a = 8.0, b = 9.3;
    auto d = [](double u) { return 3 * u * std::sin(u) - 8 * (1 - std::cos(u)); };
    ASSERT_LT(d(a) * d(b), 0.0);
    for (int i = 0; i < 200; ++i) {
        const double m = 0.5 * (a + b);
        (d(a) * d(m) <= 0 ? b : a) = m;
    }
    EXPECT_EQ(solve_throw(t, State::Zero(), 0.5 * (a + b) / w, w).status,
              ThrowStatus::in_plane_singular);
    // Just off it, the throw is regular (and large).
    EXPECT_EQ(solve_throw(t, State::Zero(), (0.5 * (a + b) + 1e-4) / w, w).status, ThrowStatus::ok);
}

TEST(throw_, short_flights_are_well_conditioned) {
    const double w = 0.0011;
    State t;
    t << 1, 0.5, -0.25, 0, 0, 0;
    for (double u : {1e-2, 1e-4, 1e-6, 1e-8}) {
        const ThrowSolution th = solve_throw(t, State::Zero(), u / w, w);
        ASSERT_EQ(th.status, ThrowStatus::ok) << u;
        // straight line at these speeds: v ≈ −r/τ
        const Vec3 straight = -Vec3(t.head<3>()) * w / u;
        EXPECT_LE((th.payload_velocity - straight).norm(), 2 * u * straight.norm()) << u;
    }
}
