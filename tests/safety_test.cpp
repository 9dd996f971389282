// Formation safety against checks that share no code with it: a CW motion in closed form of
// the test's own, brute-force sampling of the distances, D'Amico's closed form for the
// radial–cross-track minimum and a least-squares fit of the e/i vectors.

#include "massx/safety.hpp"

#include "massx/drift_stop.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace massx;

namespace {

/// CW in closed form (eq. 1 integrated by hand): z̄ = 4 z0 + 2 ẋ0/ω, z = z̄ + (z0 − z̄) cos ωτ +
/// (ż0/ω) sin ωτ, ẋ = ẋ0 + 2ω (z0 − z), y = y0 cos ωτ + (ẏ0/ω) sin ωτ.
Vec3 position(const State& s, double tau, double w) {
    const double zb = 4 * s[2] + 2 * s[3] / w, c = std::cos(w * tau), sn = std::sin(w * tau);
    const double z = zb + (s[2] - zb) * c + s[5] / w * sn;
    // x = x0 + ∫ ẋ = x0 + (ẋ0 + 2ω z0 − 2ω z̄) τ − 2ω [(z0 − z̄) sin ωτ / ω + (ż0/ω)(1 − cos ωτ)/ω]
    const double x = s[0] + (s[3] + 2 * w * s[2] - 2 * w * zb) * tau -
                     2 * ((s[2] - zb) * sn + s[5] / w * (1 - c));
    const double y = s[1] * c + s[4] / w * sn;
    return {x, y, z};
}

/// The smallest |position| over [t0, t1] on n + 1 samples, and the largest speed seen.
std::pair<double, double> brute_min(const State& s, double t0, double t1, double w, int n) {
    double best = 1e300, vmax = 0;
    const double h = (t1 - t0) / n;
    for (int k = 0; k <= n; ++k) {
        const double tau = h * k;
        const Vec3 p = position(s, tau, w);
        best = std::min(best, p.norm());
        vmax = std::max(vmax, (position(s, tau + 1e-3, w) - position(s, tau - 1e-3, w)).norm() / 2e-3);
    }
    return {best, vmax};
}

State random_state(std::mt19937& rng, double size) {
    std::uniform_real_distribution<double> u(-1, 1);
    const double w = 0.0011;
    State s;
    s << size * u(rng), size * u(rng), size * u(rng), size * w * u(rng), size * w * u(rng), size * w * u(rng);
    return s;
}

} // namespace

TEST(safety, closest_approach_against_brute_force_sampling) {
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> u(0, 1);
    const double w = 0.0011, T = 2 * pi / w;
    for (int c = 0; c < 120; ++c) {
        State s = random_state(rng, 200);
        if (c % 3 == 0) s[3] = -2 * w * s[2]; // no drift: closed relative orbits
        if (c % 5 == 0) s.head<3>() *= 1e-3;  // a near-collision at the start
        const double t0 = 1000 * u(rng) - 500, t1 = t0 + T * (0.05 + 3 * u(rng));
        const auto got = closest_approach(s, t0, t1, w);
        ASSERT_TRUE(got);
        const int n = 40000;
        const auto [brute, vmax] = brute_min(s, 0.0, t1 - t0, w, n);
        const double slack = vmax * (t1 - t0) / n;
        EXPECT_LE(got->distance, brute + 1e-9) << "case " << c;
        EXPECT_GE(got->distance, brute - slack) << "case " << c;
        EXPECT_NEAR(position(s, got->t - t0, w).norm(), got->distance, 1e-9 * (1 + brute)) << "case " << c;
        // and by cw.hpp's transition matrix (tested against numerical integration in cw_test)
        EXPECT_NEAR(propagate(s, got->t - t0, w).head<3>().norm(), got->distance, 1e-9 * (1 + brute)) << "case " << c;
        EXPECT_GE(got->t, t0);
        EXPECT_LE(got->t, t1);
    }
}

TEST(safety, interior_minima_only_count_inside_the_window) {
    const double w = 0.0011, T = 2 * pi / w;
    // a body moving straight away from the origin in the radial direction at first: with
    // interior_only, the start (distance 0) does not count
    State away;
    away << 0, 0, 0, 0, 0, 0.5;
    const auto near_start = closest_approach(away, 0.0, 0.1 * T, w, true);
    EXPECT_FALSE(near_start) << near_start->distance;
    // a closed relative orbit comes back: its interior minimum is found
    State closed;
    closed << 0, 0, 50, -2 * w * 50, 0, 0;
    const auto back = closest_approach(closed, 0.0, 2 * T, w, true);
    ASSERT_TRUE(back);
    const auto [brute, vmax] = brute_min(closed, 0.0, 2 * T, w, 200000);
    EXPECT_NEAR(back->distance, brute, vmax * 2 * T / 200000);
}

TEST(safety, radial_cross_track_minimum_is_damicos_closed_form) {
    std::mt19937 rng(test::seed + 1);
    const double w = 0.0011, T = 2 * pi / w;
    for (int c = 0; c < 300; ++c) {
        State s = random_state(rng, 300);
        s[3] = -2 * w * s[2]; // drift-free: z̄ = 0
        if (c % 4 == 0) {     // e/i vectors nearly perpendicular or parallel
            s[1] = 0;
        }
        const double t = 5000.0 * c, u = 0.7 + 0.01 * c;
        const PassiveSafety ps = passive_safety(s, t, w, u);
        // the e/i vectors by a least-squares fit of the test's own samples over one period:
        // z = −de_x cos u − de_y sin u, y = di_x sin u − di_y cos u
        Eigen::MatrixXd X(64, 2);
        Eigen::VectorXd Z(64), Y(64);
        for (int k = 0; k < 64; ++k) {
            const double tau = T * k / 64, uk = u + w * tau;
            const Vec3 p = position(s, tau, w);
            X.row(k) << std::cos(uk), std::sin(uk);
            Z[k] = p[2];
            Y[k] = p[1];
        }
        const Eigen::Vector2d cz = X.colPivHouseholderQr().solve(Z), cy = X.colPivHouseholderQr().solve(Y);
        const Eigen::Vector2d de(-cz[0], -cz[1]), di(cy[1], -cy[0]);
        EXPECT_LT((ps.de - de).norm(), 1e-9 * (1 + de.norm())) << "case " << c;
        EXPECT_LT((ps.di - di).norm(), 1e-9 * (1 + di.norm())) << "case " << c;
        EXPECT_NEAR(ps.radial_offset, 0.0, 1e-9 * 300);
        // D'Amico & Montenbruck (2006): √2 |δe·δi| / sqrt(δe² + δi² + |δe + δi| |δe − δi|)
        const double want = std::sqrt(2.0) * std::abs(de.dot(di)) /
                            std::sqrt(de.squaredNorm() + di.squaredNorm() + (de + di).norm() * (de - di).norm());
        EXPECT_NEAR(ps.min_radial_cross_track.distance, want, 1e-8 * (1 + want)) << "case " << c;
        if (ps.ei_angle_deg) {
            const double ang = std::acos(de.dot(di) / (de.norm() * di.norm())) * 180 / pi;
            EXPECT_NEAR(*ps.ei_angle_deg, ang, 1e-6);
        }
    }
}

TEST(safety, of_the_paper_21_first_root_against_each_body_sampled) {
    const ExchangeProblem p = test::paper21();
    const DriftStopResult d = solve_drift_stop(p, 0.0, 1);
    ASSERT_EQ(d.solutions.size(), 1U);
    const ExchangeResult& r = d.solutions.front();
    const Safety s = safety(p, r, 10.0);
    const double w = p.omega, T = 2 * pi / w;
    EXPECT_DOUBLE_EQ(s.horizon, 10 * T);
    // thrower − catcher by brute force on both legs
    const State flight0 = r.thrower_after - catcher_state(p, r.t_e);
    State thr_tm;
    {
        const Vec3 pos = position(r.thrower_after, r.t_m - r.t_e, w);
        const Vec3 dp = (position(r.thrower_after, r.t_m - r.t_e + 1e-3, w) -
                         position(r.thrower_after, r.t_m - r.t_e - 1e-3, w)) / 2e-3;
        thr_tm << pos, dp;
    }
    const State rel_after = thr_tm - r.catcher_after;
    const auto [b1, v1] = brute_min(flight0, 0.0, r.t_m - r.t_e, w, 200000);
    const auto [b2, v2] = brute_min(rel_after, 0.0, 10 * T, w, 400000);
    const double brute = std::min(b1, b2);
    EXPECT_LE(s.min_distance.distance, brute + 1e-9);
    EXPECT_GE(s.min_distance.distance, brute - std::max(v1 * (r.t_m - r.t_e) / 200000, v2 * 10 * T / 400000) - 1e-6);
    // the drift is stopped: no radial offset, and D'Amico's closed form holds
    EXPECT_NEAR(s.passive.radial_offset, 0.0, 1e-6);
    const Eigen::Vector2d de = s.passive.de, di = s.passive.di;
    const double want = std::sqrt(2.0) * std::abs(de.dot(di)) /
                        std::sqrt(de.squaredNorm() + di.squaredNorm() + (de + di).norm() * (de - di).norm());
    EXPECT_NEAR(s.passive.min_radial_cross_track.distance, want, 1e-6);
    // the payload: brute force on (t_e, t_m) for interior local minima
    auto interior_min = [&](const State& rel0) {
        const int n = 100000;
        const double L = r.t_m - r.t_e;
        std::optional<double> best;
        double prev2 = position(rel0, 0, w).norm(), prev = position(rel0, L / n, w).norm();
        for (int k = 2; k < n; ++k) {
            const double d = position(rel0, L * k / n, w).norm();
            if (prev < prev2 && prev < d && (!best || prev < *best)) best = prev;
            prev2 = prev;
            prev = d;
        }
        return best;
    };
    const auto pt = interior_min(r.payload_release - r.thrower_after);
    const auto pc = interior_min(r.payload_release - catcher_state(p, r.t_e));
    ASSERT_EQ(pt.has_value(), s.payload_thrower.has_value());
    ASSERT_EQ(pc.has_value(), s.payload_catcher.has_value());
    if (pt) {
        EXPECT_NEAR(s.payload_thrower->distance, *pt, 1e-3);
    }
    if (pc) {
        EXPECT_NEAR(s.payload_catcher->distance, *pc, 1e-3);
    }
}

TEST(safety, rejects_a_bad_horizon_and_an_exchange_without_a_throw) {
    const ExchangeProblem p = test::paper21();
    const ExchangeResult r = exchange(p, 0.0, 8070.0);
    EXPECT_THROW((void)safety(p, r, 0.0), std::invalid_argument);
    EXPECT_THROW((void)safety(p, r, std::nan("")), std::invalid_argument);
    EXPECT_THROW((void)safety(p, r, max_safety_revs * 2), std::invalid_argument);
    ExchangeResult bad = r;
    bad.thrown.status = ThrowStatus::in_plane_singular;
    EXPECT_THROW((void)safety(p, bad, 1.0), std::invalid_argument);
    EXPECT_THROW((void)closest_approach(State::Zero(), 1.0, 0.0, 0.0011), std::invalid_argument);
    // a flight longer than the limit: refused, not scanned for minutes
    const ExchangeResult far = exchange(p, 0.0, 2 * pi / p.omega * (max_safety_revs + 1.3));
    ASSERT_TRUE(far.ok());
    EXPECT_THROW((void)safety(p, far, 1.0), std::invalid_argument);
}
