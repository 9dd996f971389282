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

namespace {

/// The CW state transition matrix over τ, typed from the closed form in the literature
/// (Clohessy & Wiltshire 1960, in the Hill-frame form of Vallado, Fundamentals of Astrodynamics
/// and Applications, ch. 6: x radial, y along-track, z cross-track), then reordered into the
/// paper's frame (x along-track, y orbit normal, z radial): no massx code.
Mat6 literature_stm(double tau, double n) {
    const double u = n * tau, s = std::sin(u), c = std::cos(u);
    // Hill frame, states (x, y, z, ẋ, ẏ, ż)
    Mat6 h;
    h << 4 - 3 * c, 0, 0, s / n, 2 * (1 - c) / n, 0,
         6 * (s - u), 1, 0, -2 * (1 - c) / n, (4 * s - 3 * u) / n, 0,
         0, 0, c, 0, 0, s / n,
         3 * n * s, 0, 0, c, 2 * s, 0,
         -6 * n * (1 - c), 0, 0, -2 * s, 4 * c - 3, 0,
         0, 0, -n * s, 0, 0, c;
    // paper index k is Hill index hill[k]: along-track = Hill y, normal = Hill z, radial = Hill x
    const int hill[6] = {1, 2, 0, 4, 5, 3};
    Mat6 p;
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) p(i, j) = h(hill[i], hill[j]);
    return p;
}

/// Singular values of Φ_rv by Eigen's SVD, largest first.
Vec3 rv_singular_values(double tau, double n) {
    const Mat3 rv = literature_stm(tau, n).topRightCorner<3, 3>();
    return Eigen::JacobiSVD<Mat3>(rv).singularValues();
}

/// The in-plane (x, z) block's condition number by Eigen's SVD.
double in_plane_condition(double tau, double n) {
    const Mat6 phi = literature_stm(tau, n);
    Eigen::Matrix2d m;
    m << phi(0, 3), phi(0, 5), phi(2, 3), phi(2, 5);
    const Eigen::Vector2d sv = Eigen::JacobiSVD<Eigen::Matrix2d>(m).singularValues();
    return sv[0] / sv[1];
}

} // namespace

TEST(throw_conditioning, matches_an_svd_of_the_literature_cw_matrix) {
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> uu(0.01, 20.0), ww(1e-4, 2e-3), vv(-5.0, 5.0);
    for (int i = 0; i < 2000; ++i) {
        const double n = ww(rng), u = uu(rng), tau = u / n;
        const Vec3 dv(vv(rng), vv(rng), vv(rng));
        const ThrowConditioning k = throw_conditioning(tau, n, dv);
        const Vec3 sv = rv_singular_values(tau, n);
        SCOPED_TRACE(::testing::Message() << "u = " << u << ", n = " << n);
        EXPECT_NEAR(k.miss_per_dv, sv[0], 1e-9 * sv[0]);
        // 1/σ_min and the condition number lose digits where Φ_rv is near singular
        if (sv[2] > 1e-6 * sv[0]) {
            EXPECT_NEAR(k.dv_per_miss, 1.0 / sv[2], 1e-6 / sv[2]);
        }
        const double cond = in_plane_condition(tau, n);
        if (cond < 1e6) {
            EXPECT_NEAR(k.condition_number, cond, 1e-6 * cond);
        }
        EXPECT_EQ(k.ill_conditioned(), k.condition_number > ill_conditioned_threshold);
    }
}

TEST(throw_conditioning, miss_per_throw_time_matches_finite_differences) {
    // The payload leaves the thrower's trajectory at t_e with the thrower's velocity plus δv and
    // flies to t_m (held): its position there, differentiated in t_e by central differences of
    // the literature's STM.
    std::mt19937 rng(test::seed + 1);
    std::uniform_real_distribution<double> uu(0.05, 15.0), xx(-200.0, 200.0), vv(-0.5, 0.5);
    const double n = 0.0011;
    for (int i = 0; i < 500; ++i) {
        State x0;
        x0 << xx(rng), xx(rng), xx(rng), vv(rng), vv(rng), vv(rng);
        const Vec3 dv(vv(rng), vv(rng), vv(rng));
        const double t_m = uu(rng) / n + 100.0, t_e = 100.0;
        auto arrival = [&](double te) {
            State release = literature_stm(te, n) * x0;
            release.tail<3>() += dv;
            return Vec3((literature_stm(t_m - te, n) * release).head<3>());
        };
        const double h = 1e-3;
        const Vec3 fd = (arrival(t_e + h) - arrival(t_e - h)) / (2 * h);
        const ThrowConditioning k = throw_conditioning(t_m - t_e, n, dv);
        SCOPED_TRACE(::testing::Message() << "case " << i);
        EXPECT_LE((k.miss_per_te - fd).norm(), 1e-6 * (1.0 + fd.norm()));
    }
}

TEST(throw_conditioning, rate_matches_finite_differences_of_the_svd) {
    const double n = 0.0011;
    for (double u = 0.1; u < 20.0; u += 0.37) {
        const double tau = u / n, h = 1e-3;
        const double fd = (rv_singular_values(tau + h, n)[0] - rv_singular_values(tau - h, n)[0]) / (2 * h);
        EXPECT_NEAR(miss_per_dv_rate(tau, n), fd, 1e-6 * (1.0 + std::abs(fd))) << "u = " << u;
    }
}

TEST(throw_conditioning, grows_without_bound_near_the_singular_flight) {
    // the first in-plane singular flight after 2π: tan(u/2) = 3u/8 (Δ = 0), by bisection
    double a = 2 * pi + 1e-9, b = 3 * pi - 1e-9;
    for (int i = 0; i < 200; ++i) {
        const double m = 0.5 * (a + b);
        (std::tan(0.5 * m) - 3 * m / 8 < 0 ? a : b) = m;
    }
    const double us = 0.5 * (a + b), n = 0.0011;
    EXPECT_NEAR(us / (2 * pi), 1.4065, 1e-3); // issue 25: "flights of about 1.4 revolutions"
    double last = 0.0;
    for (double off : {1e-1, 1e-2, 1e-3, 1e-4}) {
        const ThrowConditioning k = throw_conditioning((us + off) / n, n, Vec3::Zero());
        EXPECT_GT(k.condition_number, last) << off;
        EXPECT_NEAR(k.condition_number, in_plane_condition((us + off) / n, n),
                    1e-6 * k.condition_number) << off;
        last = k.condition_number;
    }
    EXPECT_TRUE(throw_conditioning((us + 1e-4) / n, n, Vec3::Zero()).ill_conditioned());
    EXPECT_FALSE(throw_conditioning(0.5 * pi / n, n, Vec3::Zero()).ill_conditioned());
    // solve_throw and the given exchange carry it
    State t;
    t << 60, 0, 10, 0, 0, 0;
    const ThrowSolution th = solve_throw(t, State::Zero(), (us + 1e-3) / n, n);
    ASSERT_EQ(th.status, ThrowStatus::ok);
    EXPECT_NEAR(th.conditioning.condition_number, in_plane_condition((us + 1e-3) / n, n),
                1e-6 * th.conditioning.condition_number);
    EXPECT_NEAR(th.conditioning.miss_per_dv, rv_singular_values((us + 1e-3) / n, n)[0], 1e-6);
}
