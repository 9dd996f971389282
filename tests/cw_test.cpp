#include "massx/cw.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace massx;

namespace {

State random_state(std::mt19937& rng, double omega) {
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    State s;
    for (int i = 0; i < 3; ++i) {
        s[i] = 1000.0 * uni(rng);
        s[i + 3] = 2.0 * omega * 500.0 * uni(rng);
    }
    return s;
}

} // namespace

// Tier 1: closed forms.

TEST(cw, stm_at_zero_is_identity) {
    EXPECT_LE((stm(0.0, 0.0011) - Mat6::Identity()).norm(), 1e-15);
}

TEST(cw, paper_section3_initial_shape) {
    // Hand arithmetic from eq. (4) at t0 = 0: C1 = -0.2244/0.0011 + 2*140 = -204 + 280 = 76,
    // C2 = vz/w = 100, C3 = 2 vx/w + 3 z = -408 + 420 = 12, C5 = vy/w = 100, C6 = y0 = 67.
    State s;
    s << 242, 67, 140, -0.2244, 0.11, 0.11;
    const Constants c = constants_from_state(s, 0.0, 0.0011);
    EXPECT_NEAR(c[0], 76.0, 1e-11);
    EXPECT_NEAR(c[1], 100.0, 1e-11);
    EXPECT_NEAR(c[2], 12.0, 1e-11);
    EXPECT_NEAR(c[3], 242.0 - 200.0, 1e-11);
    EXPECT_NEAR(c[4], 100.0, 1e-11);
    EXPECT_NEAR(c[5], 67.0, 1e-11);
    const Shape sh = shape(c);
    EXPECT_NEAR(sh.A, std::sqrt(10144.0), 1e-11); // paper: 100.7 m
    EXPECT_NEAR(sh.B, std::sqrt(14489.0), 1e-11); // paper: 120.4 m
    EXPECT_NEAR(sh.drift_per_rev, 6.0 * pi * 76.0, 1e-9);
}

TEST(cw, paper_section21_drift_constant) {
    State s;
    s << 242, 67, 62, -0.1254, 0.11, 0.11;
    EXPECT_NEAR(constants_from_state(s, 0.0, 0.0011)[0], 10.0, 1e-12); // printed C1 = 10 m
}

TEST(cw, closed_orbit_returns_after_one_period) {
    std::mt19937 rng(test::seed);
    for (int i = 0; i < 200; ++i) {
        const double w = 0.0011;
        State s = random_state(rng, w);
        s[3] = -2.0 * w * s[2]; // C1 = 0
        const State back = propagate(s, period(w), w);
        EXPECT_LE(test::rel(back, s), 1e-12) << s.transpose();
    }
}

TEST(cw, eq6_amplitude_phase_form) {
    std::mt19937 rng(test::seed + 1);
    const double w = 0.0011;
    for (int i = 0; i < 100; ++i) {
        const State s0 = random_state(rng, w);
        const Constants c = constants_from_state(s0, 123.0, w);
        const Shape sh = shape(c);
        for (double t : {0.0, 777.0, 4000.0}) {
            const State s = state_from_constants(c, t, w);
            EXPECT_NEAR(s[0], -3.0 * c[0] * w * t + 2.0 * sh.A * std::cos(w * t - sh.phi) + c[3], 1e-9);
            EXPECT_NEAR(s[1], sh.B * std::cos(w * t - sh.psi), 1e-9);
            EXPECT_NEAR(s[2], 2.0 * c[0] + sh.A * std::sin(w * t - sh.phi), 1e-9);
        }
    }
}

TEST(cw, mean_motion_and_errors) {
    EXPECT_NEAR(mean_motion(7000e3), std::sqrt(3.986004418e14 / 343e18), 1e-18);
    EXPECT_THROW((void)stm(1.0, 0.0), std::invalid_argument);
    EXPECT_THROW((void)stm(1.0, std::nan("")), std::invalid_argument);
    EXPECT_THROW((void)mean_motion(-1.0), std::invalid_argument);
    EXPECT_THROW((void)sample_trajectory(State::Zero(), 0, 0, 10, 0.0, 0.001), std::invalid_argument);
    EXPECT_THROW((void)sample_trajectory(State::Zero(), 0, 0, 1e12, 1e-3, 0.001), std::invalid_argument);
    const auto v = sample_trajectory(State::Zero(), 0, 0, 10, 3, 0.001);
    ASSERT_EQ(v.size(), 5u); // 0 3 6 9 10
    EXPECT_EQ(v.back().t, 10.0);
}

// Tier 2: seeded property loops.

TEST(cw, properties_over_random_states) {
    std::mt19937 rng(test::seed + 2);
    std::uniform_real_distribution<double> ut(-20000.0, 20000.0);
    std::uniform_real_distribution<double> lw(std::log(7e-5), std::log(1.2e-3));
    for (int i = 0; i < 2000; ++i) {
        const double w = std::exp(lw(rng));
        const State s = random_state(rng, w);
        const double t0 = ut(rng), t1 = ut(rng), t2 = ut(rng);
        const Mat6 p1 = stm(t1, w), p2 = stm(t2, w);
        EXPECT_LE((stm(t1 + t2, w) - p2 * p1).norm() / (1.0 + p2.norm() * p1.norm()), 1e-12)
            << "w=" << w << " t1=" << t1 << " t2=" << t2;
        EXPECT_NEAR(p1.determinant(), 1.0, 1e-9) << "w=" << w << " t1=" << t1;
        // round trip state -> constants -> state
        const Constants c = constants_from_state(s, t0, w);
        EXPECT_LE(test::rel(state_from_constants(c, t0, w), s), 1e-12) << s.transpose();
        // constants do not change along the motion, and Φ agrees with eqs. (5), (7)
        const State s1 = propagate(s, t1, w);
        EXPECT_LE(test::rel(constants_from_state(s1, t0 + t1, w), c, c.norm() + 1.0), 1e-11);
        EXPECT_LE(test::rel(state_from_constants(c, t0 + t1, w), s1, s1.norm() + 1.0), 1e-11);
    }
}

TEST(cw, stm_derivative_is_system_matrix_times_stm) {
    std::mt19937 rng(test::seed + 3);
    std::uniform_real_distribution<double> ut(-8000.0, 8000.0);
    const double w = 0.0011, h = 1e-3;
    const Mat6 f = system_matrix(w);
    for (int i = 0; i < 200; ++i) {
        const double t = ut(rng);
        const Mat6 fd = (stm(t + h, w) - stm(t - h, w)) / (2 * h);
        EXPECT_LE((fd - f * stm(t, w)).norm(), 1e-8 * (1.0 + stm(t, w).norm()));
    }
}

TEST(cw, impulse_map_is_constants_of_a_velocity_change) {
    std::mt19937 rng(test::seed + 4);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    const double w = 0.0011;
    for (int i = 0; i < 500; ++i) {
        const double t = 10000.0 * uni(rng);
        const Vec3 dv(uni(rng), uni(rng), uni(rng));
        State s = State::Zero();
        s.tail<3>() = dv;
        EXPECT_LE(test::rel(Constants(impulse_map(t, w) * dv), constants_from_state(s, t, w)), 1e-12);
        const double h = 1e-2;
        const ImpulseMap fd = (impulse_map(t + h, w) - impulse_map(t - h, w)) / (2 * h);
        EXPECT_LE((fd - impulse_map_rate(t, w)).norm(), 1e-6);
        // both from one sine and cosine: the same values, bit for bit
        const ImpulseMaps both = impulse_maps(t, w);
        EXPECT_TRUE(both.map == impulse_map(t, w));
        EXPECT_TRUE(both.rate == impulse_map_rate(t, w));
    }
}
