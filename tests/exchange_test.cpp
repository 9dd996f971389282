#include "massx/exchange.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace massx;

TEST(exchange, momentum_is_conserved_at_each_event) {
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> uu(0.02, 20.0), ut(-3000.0, 3000.0);
    int checked = 0;
    for (int i = 0; i < 1500; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double te = p.epoch + ut(rng), tm = te + uu(rng) / p.omega;
        const ExchangeResult r = exchange(p, te, tm);
        if (!r.ok()) continue;
        ++checked;
        const double mt = p.thrower.mass, mc = p.catcher.mass, m = p.payload_mass;
        // throw: (M_t + m) v_t0 = M_t v_t + m v_s
        const Vec3 before = (mt + m) * r.thrower_before.tail<3>();
        const Vec3 after = mt * r.thrower_after.tail<3>() + m * r.payload_release.tail<3>();
        EXPECT_LE((after - before).norm(), 1e-12 * (before.norm() + m * r.thrown.dv.norm()))
            << test::describe(p);
        // catch: M_c v_c0 + m v_s(t_m) = (M_c + m) v_c
        const Vec3 in = mc * r.catcher_before.tail<3>() + m * r.payload_arrival.tail<3>();
        const Vec3 out = (mc + m) * r.catcher_after.tail<3>();
        EXPECT_LE((out - in).norm(), 1e-12 * (in.norm() + 1e-30)) << test::describe(p);
        // the payload is at the catcher, and positions are unchanged by the events
        EXPECT_LE((r.payload_arrival.head<3>() - r.catcher_before.head<3>()).norm(),
                  1e-9 * (1.0 + r.catcher_before.head<3>().norm() + r.thrower_before.head<3>().norm()));
        EXPECT_EQ(r.thrower_after.head<3>(), r.thrower_before.head<3>());
        // the relative constants by linearity agree with those of the explicit states
        const Constants lin = relative_constants(p, te, r.thrown.dv);
        EXPECT_LE((lin - r.relative).norm(), 1e-9 * (1.0 + r.relative.norm() + r.thrower.norm()))
            << test::describe(p);
    }
    EXPECT_GT(checked, 1400);
}

TEST(exchange, closed_form_drift_stop_velocity_matches_numerical_root) {
    // C̄1 as a function of the along-track ejection velocity alone, from explicit states after
    // the two momentum exchanges (no use of the library's closed forms): its root is δẋ*.
    std::mt19937 rng(test::seed + 1);
    for (int i = 0; i < 1000; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double mt = p.thrower.mass, mc = p.catcher.mass, m = p.payload_mass, w = p.omega;
        const State xt = p.thrower.state, xc = p.catcher.state;
        auto c1 = [&](const State& s) { return s[3] / w + 2 * s[2]; };
        auto rel_c1 = [&](double dvx) {
            State t = xt, s = xt, c = xc;
            t[3] -= m / mt * dvx; // thrower after
            s[3] += dvx;          // payload: C1 is conserved along its flight
            // catcher after: C1 of the combined body, payload caught at the catcher's position
            const double cc = (mc * c1(c) + m * c1(s)) / (mc + m);
            return c1(t) - cc;
        };
        double a = -1e3, b = 1e3;
        ASSERT_LT(rel_c1(a) * rel_c1(b), 0.0);
        for (int k = 0; k < 200; ++k) {
            const double mid = 0.5 * (a + b);
            (rel_c1(a) * rel_c1(mid) <= 0 ? b : a) = mid;
        }
        const double root = 0.5 * (a + b);
        EXPECT_NEAR(drift_stop_dvx(p), root, 1e-12 * (1.0 + std::abs(root))) << test::describe(p);
    }
}

TEST(exchange, paper_constants_eq9_eq10_eq11_for_catcher_at_rest) {
    // The paper's printed C1,s (9), C1,t, C5,t, C6,t (10), C1,c (11) for M_t = M_c = M, k = m/M.
    std::mt19937 rng(test::seed + 2);
    std::uniform_real_distribution<double> uu(0.1, 12.0), ut(-2000.0, 2000.0);
    for (int i = 0; i < 500; ++i) {
        ExchangeProblem p = test::random_problem(rng, true);
        p.catcher.mass = p.thrower.mass;
        const double u = uu(rng);
        if (std::abs(std::sin(u)) < 1e-2 || std::abs(throw_determinant(u)) < 1e-2) continue;
        const double w = p.omega, te = p.epoch + ut(rng), tm = te + u / w;
        const State s0 = propagate(p.thrower.state, te - p.epoch, w); // "x0.." of the paper
        const double x0 = s0[0], y0 = s0[1], z0 = s0[2], vx = s0[3], vy = s0[4];
        const double k = p.payload_mass / p.thrower.mass, th = w * te;
        const double d = 3 * u * std::sin(u) - 8 * (1 - std::cos(u));
        const double ctg = std::cos(u) / std::sin(u);
        const double c1s = (x0 * std::sin(u) + 2 * z0 * (std::cos(u) - 1)) / d;
        const double c1t = (k + 1) * (vx / w + 2 * z0) + k / d * (2 * z0 * (1 - std::cos(u)) - x0 * std::sin(u));
        const double c5t = y0 * std::sin(th) + (k + 1) * vy / w * std::cos(th) + k * y0 * std::cos(th) * ctg;
        const double c6t = y0 * std::cos(th) - (k + 1) * vy / w * std::sin(th) - k * y0 * std::sin(th) * ctg;
        const double c1c = k / (k + 1) * c1s;
        const ExchangeResult r = exchange(p, te, tm);
        ASSERT_TRUE(r.ok());
        const double scale = 1.0 + s0.head<3>().norm() + s0.tail<3>().norm() / w;
        EXPECT_NEAR(r.thrower[0], c1t, 1e-9 * scale);
        EXPECT_NEAR(r.thrower[4], c5t, 1e-9 * scale * (1 + std::abs(ctg)));
        EXPECT_NEAR(r.thrower[5], c6t, 1e-9 * scale * (1 + std::abs(ctg)));
        EXPECT_NEAR(r.catcher[0], c1c, 1e-9 * scale);
        EXPECT_NEAR(constants_from_state(r.payload_release, te, w)[0], c1s, 1e-9 * scale);
    }
}

TEST(exchange, system_c1_is_conserved) {
    std::mt19937 rng(test::seed + 3);
    for (int i = 0; i < 300; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const ExchangeResult r = exchange(p, p.epoch, p.epoch + 1.3 / p.omega);
        ASSERT_TRUE(r.ok());
        const double mt = p.thrower.mass, mc = p.catcher.mass, m = p.payload_mass;
        const double after = (mt * r.thrower[0] + (mc + m) * r.catcher[0]) / (mt + mc + m);
        EXPECT_NEAR(after, system_c1(p), 1e-9 * (1.0 + std::abs(r.thrower[0]) + std::abs(r.catcher[0])));
    }
}

TEST(exchange, drift_stop_velocity_is_independent_of_the_mass_scale) {
    // δẋ* depends on mass ratios only: scaling every mass by 1e-160 or 1e200 changes nothing
    std::mt19937 rng(test::seed + 4);
    for (int i = 0; i < 100; ++i) {
        ExchangeProblem p = test::random_problem(rng);
        const double ref = drift_stop_dvx(p);
        for (double f : {1e-160, 1e200}) {
            ExchangeProblem q = p;
            q.thrower.mass *= f;
            q.catcher.mass *= f;
            q.payload_mass *= f;
            EXPECT_NEAR(drift_stop_dvx(q), ref, 1e-13 * std::abs(ref)) << f;
        }
    }
}

TEST(exchange, bad_problems_are_refused) {
    ExchangeProblem p;
    p.omega = 0.0011;
    p.thrower.mass = 20;
    p.catcher.mass = 20;
    p.payload_mass = 0.0;
    EXPECT_THROW((void)exchange(p, 0, 100), std::invalid_argument);
    p.payload_mass = 1.0;
    p.thrower.state[0] = std::nan("");
    EXPECT_THROW((void)exchange(p, 0, 100), std::invalid_argument);
    p.thrower.state[0] = 0.0; // now thrower and catcher coincide: nothing to exchange
    EXPECT_THROW((void)exchange(p, 0, 100), std::invalid_argument);
    p.thrower.state[0] = 5.0;
    EXPECT_THROW((void)exchange(p, 0, INFINITY), std::invalid_argument);
    EXPECT_FALSE(exchange(p, 100, 100).ok());
    EXPECT_FALSE(exchange(p, 100, 100 + 1e-10 / p.omega).ok()); // below min_flight_angle
    // far beyond the CW domain after a long drift: refused, not computed
    p.thrower.state[3] = 1.0; // drifts ~ 3e3 m per revolution... for 1e6 revolutions
    EXPECT_THROW((void)exchange(p, 1e6 * period(p.omega), 1e6 * period(p.omega) + 100),
                 std::invalid_argument);
}
