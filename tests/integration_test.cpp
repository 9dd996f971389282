// Tier 3: an independent check. The three bodies' equations of motion (1) are integrated
// numerically with Boost.Odeint (code of its own here, no STM, no constants), the momentum of
// each event is applied here, and the result is compared with the library's orbits afterwards.

#include "massx/drift_stop.hpp"

#include "odeint_util.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace massx;
using test::fly;

namespace {

void check_case(const ExchangeProblem& p, double te, double tm) {
    const ExchangeResult r = exchange(p, te, tm);
    ASSERT_TRUE(r.ok()) << test::describe(p);
    const double w = p.omega, mt = p.thrower.mass, mc = p.catcher.mass, m = p.payload_mass;
    const State thrower_te = fly(p.thrower.state, p.epoch, te, w);
    const State catcher_tm = fly(p.catcher.state, p.epoch, tm, w);
    // payload: released from the thrower with the library's ejection velocity
    State payload = thrower_te;
    payload.tail<3>() += r.thrown.dv;
    const State payload_tm = fly(payload, te, tm, w);
    const double pos_scale = 1.0 + thrower_te.head<3>().norm() + catcher_tm.head<3>().norm();
    for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(payload_tm[i], catcher_tm[i], 1e-9 * pos_scale) << test::describe(p);
    // momentum, applied here
    State thrower_after = thrower_te, catcher_after = catcher_tm;
    for (int i = 3; i < 6; ++i) {
        thrower_after[i] -= m / mt * r.thrown.dv[i - 3];
        catcher_after[i] = (mc * catcher_tm[i] + m * payload_tm[i]) / (mc + m);
    }
    // both orbits afterwards, well past the exchange, against the library's constants
    for (double later : {0.0, 0.7, 2.3}) {
        const double t = tm + later * period(w);
        const State a = fly(thrower_after, te, t, w);
        const State c = fly(catcher_after, tm, t, w);
        const State lib_a = state_from_constants(r.thrower, t, w);
        const State lib_c = state_from_constants(r.catcher, t, w);
        const State lib_rel = state_from_constants(r.relative, t, w);
        const double sa = a.head<3>().norm() + a.tail<3>().norm() / w + 1.0;
        const double sc = c.head<3>().norm() + c.tail<3>().norm() / w + 1.0;
        EXPECT_LE((a - lib_a).norm() / sa, 1e-9) << test::describe(p) << " later=" << later;
        EXPECT_LE((c - lib_c).norm() / sc, 1e-9) << test::describe(p) << " later=" << later;
        EXPECT_LE(((a - c) - lib_rel).norm() / (sa + sc), 1e-9) << test::describe(p);
    }
}

} // namespace

TEST(integration, exchange_agrees_with_numerical_integration) {
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> uu(0.05, 15.0), ut(-1.0, 1.0);
    int n = 0;
    for (int i = 0; i < 80; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double u = uu(rng);
        if (std::abs(std::sin(u)) < 1e-2 || std::abs(throw_determinant(u)) < 1e-2) continue;
        const double te = p.epoch + ut(rng) / p.omega;
        check_case(p, te, te + u / p.omega);
        ++n;
    }
    EXPECT_GT(n, 60);
}

TEST(integration, drift_stop_roots_leave_no_relative_drift) {
    // After a drift-stopping exchange the integrated relative motion is periodic: the separation
    // one period later is the same (a drifting one moves by 6π·C̄1 along-track).
    std::mt19937 rng(test::seed + 1);
    for (int i = 0; i < 20; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const DriftStopResult r = solve_drift_stop(p, p.epoch, 2, 3 * period(p.omega));
        for (const auto& s : r.solutions) {
            const double w = p.omega, T = period(w);
            const State a = fly(s.thrower_after, s.t_e, s.t_m, w), c = s.catcher_after;
            const State a1 = fly(a, s.t_m, s.t_m + T, w), c1 = fly(c, s.t_m, s.t_m + T, w);
            const double sep0 = std::hypot(a[0] - c[0], a[2] - c[2]);
            const double dx = (a1[0] - c1[0]) - (a[0] - c[0]);
            EXPECT_LE(std::abs(dx), 1e-8 * (1.0 + sep0 + s.thrown.dv.norm() / w)) << test::describe(p);
        }
    }
}
