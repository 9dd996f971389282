#include "massx/slice.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace massx;

namespace {

/// Brute force: sign changes of f on a uniform grid of n intervals, bisected to the last bit.
template <class F> std::vector<double> brute_roots(F&& f, double lo, double hi, int n) {
    std::vector<double> out;
    double a = lo, fa = f(lo);
    if (fa == 0.0) out.push_back(lo);
    for (int i = 1; i <= n; ++i) {
        const double b = i == n ? hi : lo + (hi - lo) * i / n, fb = f(b);
        if (fb == 0.0) out.push_back(b);
        else if (fa != 0.0 && (fa < 0.0) != (fb < 0.0)) {
            double l = a, h = b, fl = fa;
            for (int k = 0; k < 200 && h - l > 0.0; ++k) {
                const double m = 0.5 * (l + h), fm = f(m);
                if (m <= l || m >= h) break;
                if ((fm < 0.0) == (fl < 0.0)) {
                    l = m;
                    fl = fm;
                } else {
                    h = m;
                }
            }
            out.push_back(0.5 * (l + h));
        }
        a = b;
        fa = fb;
    }
    return out;
}

} // namespace

TEST(slice, sin_linear_closed_form_cases) {
    // sin θ on [−1, 7]: roots 0, π, 2π; extrema π/2, 3π/2 (5π/2 > 7)
    const SinLinear s{0.0, 1.0, 0.0, 0.0};
    const auto r = sin_linear_roots(s, -1.0, 7.0);
    ASSERT_EQ(r.size(), 3u);
    EXPECT_NEAR(r[0], 0.0, 1e-15);
    EXPECT_NEAR(r[1], pi, 4e-15);
    EXPECT_NEAR(r[2], 2.0 * pi, 8e-15);
    const auto e = sin_linear_extrema(s, -1.0, 7.0);
    ASSERT_EQ(e.size(), 2u);
    EXPECT_NEAR(e[0], pi / 2, 1e-15);
    EXPECT_NEAR(e[1], 3 * pi / 2, 1e-15);
    // θ − 2 sin θ: roots 0 and ±1.895494267033981 (θ = 2 sin θ), extrema at cos θ = 1/2
    const SinLinear t{0.0, -2.0, 0.0, 1.0};
    const auto rt = sin_linear_roots(t, -3.0, 6.0);
    ASSERT_EQ(rt.size(), 3u);
    EXPECT_NEAR(rt[0], -1.895494267033981, 1e-14);
    EXPECT_NEAR(rt[1], 0.0, 1e-15);
    EXPECT_NEAR(rt[2], 1.895494267033981, 1e-14);
    const auto et = sin_linear_extrema(t, -3.0, 6.0);
    ASSERT_EQ(et.size(), 3u); // −π/3, π/3, 5π/3
    EXPECT_NEAR(et[0], -pi / 3, 1e-15);
    EXPECT_NEAR(et[2], 5 * pi / 3, 1e-14);
    // monotone: |d| ≥ R has no extrema, one root
    const SinLinear m{0.5, 0.3, 0.4, 0.5};
    EXPECT_TRUE(sin_linear_extrema(m, -10.0, 10.0).empty());
    ASSERT_EQ(sin_linear_roots(m, -10.0, 10.0).size(), 1u);
    // an excluded low end
    EXPECT_TRUE(sin_linear_roots(s, 0.0, 1.0, false).empty());
    EXPECT_EQ(sin_linear_roots(s, 0.0, 1.0, true).size(), 1u);
}

TEST(slice, sin_linear_roots_match_brute_force) {
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    int compared = 0;
    constexpr int n_grid = 50000;
    for (int i = 0; i < 1000; ++i) {
        SinLinear f{uni(rng), uni(rng), uni(rng), 0.0};
        // slopes of every kind, from none to more than R (monotone), many near |d| = R
        const double r = std::hypot(f.b, f.c);
        f.d = r * (i % 3 == 0 ? uni(rng) : (i % 3 == 1 ? 1.0 + 0.01 * uni(rng) : 0.3 * uni(rng)));
        f.a += f.d * 20.0 * uni(rng); // keep roots in the window despite the slope
        const double lo = 30.0 * uni(rng), hi = lo + 40.0 * (0.05 + std::abs(uni(rng)));
        const auto got = sin_linear_roots(f, lo, hi);
        const auto want = brute_roots(f, lo, hi, n_grid);
        const double scale = std::abs(f.a) + r + std::abs(f.d) * std::max(std::abs(lo), std::abs(hi));
        for (const double x : got) {
            EXPECT_GE(x, lo);
            EXPECT_LE(x, hi);
            EXPECT_LE(std::abs(f(x)), 1e-14 * scale) << i;
        }
        for (std::size_t k = 1; k < got.size(); ++k) EXPECT_GT(got[k], got[k - 1]);
        // every sign change of the dense grid is a root found (none missed)
        for (const double x : want) {
            const auto it = std::min_element(got.begin(), got.end(), [&](double p, double q) {
                return std::abs(p - x) < std::abs(q - x);
            });
            ASSERT_TRUE(it != got.end()) << "missed root " << x << " case " << i;
            EXPECT_LE(std::abs(*it - x), 1e-9 * (1.0 + std::abs(x))) << "case " << i;
        }
        // and nothing more, unless the grid missed a pair of roots closer than its step
        if (got.size() != want.size()) {
            bool close_pair = false;
            for (std::size_t k = 1; k < got.size(); ++k)
                close_pair |= got[k] - got[k - 1] < 2.0 * (hi - lo) / n_grid;
            EXPECT_TRUE(close_pair) << "case " << i << ": " << got.size() << " vs " << want.size();
        }
        ++compared;
    }
    EXPECT_EQ(compared, 1000);
}

TEST(slice, flight_form_roots_and_extrema_match_brute_force) {
    std::mt19937 rng(test::seed + 3);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    constexpr int n_grid = 50000;
    int roots = 0, extrema = 0;
    for (int i = 0; i < 1000; ++i) {
        // every mix of signs, including α + γ and γ of opposite signs (three zeros of f' per
        // branch of tan u possible) and near-cancelling α + γ
        FlightForm f{uni(rng), uni(rng), 0.1 * uni(rng)};
        if (i % 4 == 0) f.alpha = -f.gamma * (1.0 + 0.05 * uni(rng));
        const double lo = i % 3 == 0 ? 0.0 : 20.0 * std::abs(uni(rng));
        const double hi = lo + 30.0 * (0.05 + std::abs(uni(rng)));
        const double scale = std::abs(f.alpha) + std::abs(f.beta) + std::abs(f.gamma) * hi;
        const auto got = flight_form_roots(f, lo, hi, lo > 0.0);
        auto want = brute_roots(f, lo, hi, n_grid);
        if (lo == 0.0) want.erase(want.begin()); // f(0) = 0 is excluded
        for (const double x : got) EXPECT_LE(std::abs(f(x)), 1e-13 * scale) << i;
        for (const double x : want) {
            bool found = false;
            for (const double y : got) found |= std::abs(x - y) <= 1e-9 * (1.0 + x);
            EXPECT_TRUE(found) << "missed root " << x << " case " << i;
        }
        const auto ext = flight_form_extrema(f, lo, hi);
        const auto slope_roots = brute_roots([&](double u) { return f.slope(u); }, lo, hi, n_grid);
        for (const double x : slope_roots) {
            if (!(x > lo && x < hi)) continue;
            bool found = false;
            for (const double y : ext) found |= std::abs(x - y) <= 1e-9 * (1.0 + x);
            EXPECT_TRUE(found) << "missed extremum " << x << " case " << i;
        }
        roots += static_cast<int>(want.size());
        extrema += static_cast<int>(slope_roots.size());
    }
    EXPECT_GT(roots, 2000);
    EXPECT_GT(extrema, 2000);
}

TEST(slice, root_near_a_prediction_is_the_nearby_root_or_none) {
    // Newton from a prediction near a root (as the walk along a branch predicts): the same root
    // as the brute-force grid, to its precision; from a prediction with no root within reach:
    // nothing, or a true root within reach
    std::mt19937 rng(test::seed + 5);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    int found = 0, refused = 0;
    for (int i = 0; i < 500; ++i) {
        const SinLinear s{uni(rng), uni(rng), uni(rng), 0.2 * uni(rng)};
        const FlightForm f{uni(rng), uni(rng), 0.1 * uni(rng)};
        const double lo = 0.5 + 5.0 * std::abs(uni(rng)), hi = lo + 10.0;
        const double scale = 3.0 + std::abs(f.alpha) + std::abs(f.beta) + std::abs(f.gamma) * hi;
        auto check = [&](auto&& g, auto&& near, const std::vector<double>& roots) {
            for (const double r : roots) {
                const double x0 = r + 1e-6 * uni(rng);
                const auto got = near(x0, 1e-4);
                ASSERT_TRUE(got.has_value()) << "case " << i << " root " << r;
                EXPECT_NEAR(*got, r, 1e-9 * (1.0 + std::abs(r))) << "case " << i;
                ++found;
            }
            // halfway between neighbouring roots at least 1e-3 apart: none within 1e-4
            for (std::size_t k = 0; k + 1 < roots.size(); ++k) {
                if (roots[k + 1] - roots[k] < 1e-3) continue;
                const double x0 = 0.5 * (roots[k] + roots[k + 1]);
                const auto got = near(x0, 1e-4);
                if (!got) ++refused;
                else {
                    EXPECT_LE(std::abs(*got - x0), 1e-4) << "case " << i;
                    EXPECT_LE(std::abs(g(*got)), 1e-13 * scale) << "case " << i;
                }
            }
        };
        check(s, [&](double x0, double reach) { return sin_linear_root_near(s, x0, reach); },
              brute_roots(s, lo, hi, 20000));
        check(f, [&](double x0, double reach) { return flight_form_root_near(f, x0, reach); },
              brute_roots(f, lo, hi, 20000));
    }
    EXPECT_GT(found, 1000);
    EXPECT_GT(refused, 500);
}

TEST(slice, coefficients_equal_the_residual_evaluated_directly) {
    // random general problems: moving catcher, unequal masses, any epoch
    std::mt19937 rng(test::seed + 1);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (int i = 0; i < 2000; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const DriftStopSlices slices(p);
        const double u = 4.0 * pi * uni(rng) + 1e-6;
        const FlightTrig flight(u);
        const SinLinear g = slices.at(flight);
        const double dvx = drift_stop_dvx(p);
        for (int k = 0; k < 5; ++k) {
            const double t_e = p.epoch + (uni(rng) - 0.3) * 3.0 * period(p.omega);
            const double theta = p.omega * (t_e - p.epoch);
            const double direct = drift_stop_residual(thrower_state(p, t_e), catcher_state(p, t_e),
                                                      dvx, flight, p.omega);
            // terms of size L (1 + u) (1 + θ), L the orbits' size: relative 1e-12 of that
            const double scale = length_scale(p) * (1.0 + u) * (1.0 + std::abs(theta));
            EXPECT_NEAR(g(theta), direct, 1e-12 * scale) << "u=" << u << " " << test::describe(p);
            // the other orientation: g(u) at this t_e
            EXPECT_NEAR(slices.at_throw(t_e)(u), direct, 1e-12 * scale) << "u=" << u << " " << test::describe(p);
            // ... and from the states at t_e, as solve-drift-stop takes it
            const FlightForm f = drift_stop_flight_form(thrower_state(p, t_e), catcher_state(p, t_e), dvx, p.omega);
            EXPECT_NEAR(f(u), direct, 1e-12 * scale) << "u=" << u << " " << test::describe(p);
            EXPECT_NEAR(slices.time(slices.theta(t_e)), t_e, 1e-12 * (1.0 + std::abs(t_e)));
        }
        // d = 3 sin u (C1_c − C1_t), the secular along-track term alone
        const double d = 3.0 * std::sin(u) * (catcher_constants(p)[0] - thrower_constants(p)[0]);
        EXPECT_NEAR(g.d, d, 1e-12 * length_scale(p) * (1.0 + u));
    }
}

TEST(slice, slice_roots_are_the_drift_stop_roots_of_a_dense_scan) {
    // the roots in t_e of the residual evaluated directly (states propagated), by a dense scan,
    // against the exact slice solver
    std::mt19937 rng(test::seed + 2);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    int roots = 0;
    for (int i = 0; i < 500; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const DriftStopSlices slices(p);
        const double u = 2.0 * pi * (0.02 + 0.96 * uni(rng));
        const FlightTrig flight(u);
        const double dvx = drift_stop_dvx(p);
        auto direct = [&](double theta) {
            const double t = slices.time(theta);
            return drift_stop_residual(thrower_state(p, t), catcher_state(p, t), dvx, flight, p.omega);
        };
        const double lo = -pi * uni(rng), hi = lo + 2.0 * pi * (0.2 + 1.8 * uni(rng));
        const auto got = sin_linear_roots(slices.at(flight), lo, hi);
        const auto want = brute_roots(direct, lo, hi, 20000);
        for (const double x : want) {
            bool found = false;
            for (const double y : got) found |= std::abs(x - y) <= 1e-8;
            EXPECT_TRUE(found) << "missed root " << x << " u=" << u << " " << test::describe(p);
        }
        roots += static_cast<int>(want.size());
    }
    EXPECT_GT(roots, 150);
}
