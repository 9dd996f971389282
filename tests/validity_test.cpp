// The CW validity warnings: each appears exactly when its threshold is crossed, names the value,
// and the sampled maximum distance agrees with a dense evaluation of the motion.

#include "massx/validity.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

using namespace massx;

TEST(validity, max_distance_against_a_dense_evaluation) {
    std::mt19937 rng(test::seed + 3);
    for (int i = 0; i < 40; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double per = period(p.omega);
        const ExchangeResult r = exchange(p, p.epoch + 0.2 * per, p.epoch + 0.9 * per);
        if (!r.ok()) continue;
        // dense: 20000 points per period, each body on its own leg
        double dense = 0.0;
        const double t0 = std::min(p.epoch, r.t_e), t1 = r.t_m + per;
        const int n = static_cast<int>(20000 * (t1 - t0) / per);
        for (int k = 0; k <= n; ++k) {
            const double t = t0 + (t1 - t0) * k / n;
            const State th = t < r.t_e ? propagate(p.thrower.state, t - p.epoch, p.omega)
                                       : propagate(r.thrower_after, t - r.t_e, p.omega);
            const State ca = t < r.t_m ? propagate(p.catcher.state, t - p.epoch, p.omega)
                                       : propagate(r.catcher_after, t - r.t_m, p.omega);
            dense = std::max({dense, th.head<3>().norm(), ca.head<3>().norm()});
            if (t >= r.t_e && t <= r.t_m)
                dense = std::max(dense, propagate(r.payload_release, t - r.t_e, p.omega).head<3>().norm());
        }
        const double sampled = max_distance_from_reference(p, r);
        EXPECT_LE(sampled, dense * (1 + 1e-9)) << test::describe(p);
        EXPECT_GE(sampled, dense * (1 - 5e-5)) << test::describe(p);
        EXPECT_GE(max_distance_bound(p, r), dense * (1 - 1e-12)) << test::describe(p);
    }
}

TEST(validity, warnings_appear_exactly_at_their_thresholds) {
    const ExchangeProblem p = test::paper21();
    const ExchangeResult r = exchange(p, 0.0, 8070.199);
    ASSERT_TRUE(r.ok());
    const double d = max_distance_from_reference(p, r);
    const double v = r.thrown.dv.norm();
    auto quantities = [&](double radius) {
        std::vector<std::string> q;
        for (const Warning& w : cw_validity(p, r, radius)) q.push_back(w.quantity);
        return q;
    };
    // distance: threshold 1% of the radius
    const double r_d = d / cw_max_distance_fraction;
    EXPECT_TRUE(quantities(r_d * (1 + 1e-12)).empty() ||
                quantities(r_d * (1 + 1e-12)) == std::vector<std::string>{"throw_speed"});
    const auto below = cw_validity(p, r, r_d * (1 - 1e-9));
    ASSERT_FALSE(below.empty());
    EXPECT_EQ(below.front().quantity, "max_distance_from_reference");
    EXPECT_DOUBLE_EQ(below.front().value, d);
    EXPECT_NEAR(below.front().threshold, cw_max_distance_fraction * r_d * (1 - 1e-9), 1e-9 * d);
    // speed: threshold 1% of ω r
    const double r_v = v / (cw_max_speed_fraction * p.omega);
    auto has_speed = [&](double radius) {
        const auto q = quantities(radius);
        return std::find(q.begin(), q.end(), "throw_speed") != q.end();
    };
    EXPECT_FALSE(has_speed(r_v * (1 + 1e-12)));
    EXPECT_TRUE(has_speed(r_v * (1 - 1e-12)));
    // the paper's case on a real orbit (ω = 0.0011: r = 6.9e6 m) is well inside the model
    EXPECT_TRUE(cw_validity(p, r, std::cbrt(mu_earth / (p.omega * p.omega))).empty());
    for (const Warning& w : cw_validity(p, r, 1.0)) {
        EXPECT_GT(w.value, w.threshold);
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.6g", w.value);
        EXPECT_NE(w.message.find(buf), std::string::npos) << w.message;
    }
}
