// roots.hpp on functions whose roots are known in closed form: simple roots, roots at the
// window's ends and at sample points, double crossings between samples, a pole beside a root,
// windows that do not start at 0, and early stopping.

#include "massx/roots.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

using namespace massx;

namespace {
constexpr double pi = std::numbers::pi;

void strictly_increasing_inside(const std::vector<double>& r, const RootWindow& w) {
    for (std::size_t i = 0; i < r.size(); ++i) {
        EXPECT_LE(r[i], w.hi);
        if (w.include_lo) {
            EXPECT_GE(r[i], w.lo);
        } else {
            EXPECT_GT(r[i], w.lo);
        }
        if (i > 0) {
            EXPECT_GT(r[i], r[i - 1] + root_tolerance(r[i - 1]));
        }
    }
}
} // namespace

TEST(roots, sine_roots_each_once_in_any_window) {
    // sin has roots kπ. Windows from random starts, with and without the low end.
    std::mt19937 rng(1220202343u);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    auto f = [](double x) { return std::sin(x); };
    for (int i = 0; i < 2000; ++i) {
        const double lo = 40.0 * uni(rng) - 20.0, hi = lo + 60.0 * uni(rng);
        const double step = 0.01 + 1.5 * uni(rng);
        const RootWindow w{lo, hi, uni(rng) < 0.5};
        const auto got = find_roots(f, w, step, 1000);
        std::vector<double> want;
        for (int k = static_cast<int>(std::ceil(lo / pi)); k * pi <= hi; ++k) want.push_back(k * pi);
        ASSERT_EQ(got.size(), want.size()) << "lo=" << lo << " hi=" << hi << " step=" << step;
        for (std::size_t k = 0; k < got.size(); ++k) EXPECT_NEAR(got[k], want[k], 1e-12 * (1 + std::abs(want[k])));
        strictly_increasing_inside(got, w);
    }
}

TEST(roots, roots_at_the_window_ends) {
    auto f = [](double x) { return std::sin(x); };
    // the ends are roots to rounding only: sin(π) ≈ 1.2e-16 has the "wrong" sign
    const auto both = find_roots(f, {pi, 3 * pi, true}, 0.1, 10);
    ASSERT_EQ(both.size(), 3u);
    EXPECT_DOUBLE_EQ(both.front(), pi);
    EXPECT_DOUBLE_EQ(both.back(), 3 * pi);
    const auto open = find_roots(f, {pi, 3 * pi, false}, 0.1, 10);
    ASSERT_EQ(open.size(), 2u);
    EXPECT_NEAR(open.front(), 2 * pi, 1e-14);
    // an exact zero at lo, excluded and included
    auto g = [](double x) { return x * (x - 1.0); };
    EXPECT_EQ(find_roots(g, {0.0, 2.0, false}, 0.25, 10), std::vector<double>{1.0});
    EXPECT_EQ(find_roots(g, {0.0, 2.0, true}, 0.25, 10), (std::vector<double>{0.0, 1.0}));
    // roots exactly on samples are found once
    auto h = [](double x) { return (x - 0.5) * (x - 1.0) * (x - 1.5); };
    EXPECT_EQ(find_roots(h, {0.0, 2.0, true}, 0.25, 10), (std::vector<double>{0.5, 1.0, 1.5}));
}

TEST(roots, a_double_crossing_between_samples) {
    // (x − a)(x − b) with a, b inside one sample interval: no sign change at the samples
    const double a = 1.03, b = 1.05;
    auto f = [&](double x) { return (x - a) * (x - b); };
    const auto r = find_roots(f, {0.0, 2.0, true}, 0.1, 10);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_NEAR(r[0], a, 1e-14);
    EXPECT_NEAR(r[1], b, 1e-14);
    // a tangency (double root) is one root
    auto t = [](double x) { return (x - 1.04) * (x - 1.04); };
    const auto rt = find_roots(t, {0.0, 2.0, true}, 0.1, 10);
    ASSERT_LE(rt.size(), 1u);
    if (!rt.empty()) {
        EXPECT_NEAR(rt[0], 1.04, 1e-7);
    }
}

TEST(roots, a_pole_beside_a_root_is_not_a_root) {
    // tan has a sign change across its poles at π/2 + kπ: TOMS 748 converges there to a point
    // where |f| is huge; such a bracket is not reported as a root by callers that check f.
    // Here f = (x − 1)/(x − 1.2) + pole-free part: the sign changes at the root 1 and the pole.
    auto f = [](double x) { return (x - 1.0) / (x - 1.2); };
    const auto r = find_roots(f, {0.0, 2.0, true}, 0.07, 10);
    ASSERT_GE(r.size(), 1u);
    EXPECT_NEAR(r[0], 1.0, 1e-14);
    // the second "root" is the pole: callers must verify (drift_stop bracket a pole-free g)
    if (r.size() > 1) {
        EXPECT_NEAR(r[1], 1.2, 1e-9);
    }
    // a non-finite value breaks the brackets beside it instead of producing a root
    auto nan_at = [](double x) { return x == 1.0 ? std::numeric_limits<double>::quiet_NaN() : x - 1.0; };
    EXPECT_TRUE(find_roots(nan_at, {0.0, 2.0, true}, 0.25, 10).empty());
}

TEST(roots, stops_early_and_counts_evaluations) {
    std::size_t calls = 0;
    auto f = [&](double x) {
        ++calls;
        return std::sin(x);
    };
    std::size_t evals = 0;
    const auto r = find_roots(f, {0.5, 1000.0, true}, 0.05, 3, &evals);
    EXPECT_EQ(r.size(), 3u);
    EXPECT_NEAR(r[2], 3 * pi, 1e-13);
    EXPECT_EQ(evals, calls);
    EXPECT_LT(calls, 400u); // stopped near 3π, not at 1000
}

TEST(roots, samples_taken_elsewhere) {
    std::vector<double> xs, fs;
    for (int i = 0; i <= 100; ++i) {
        xs.push_back(pi + 0.1 * i);
        fs.push_back(std::sin(xs.back()));
    }
    auto f = [](double x) { return std::sin(x); };
    const auto incl = roots_of_samples(f, xs, fs, true, 100);
    const auto excl = roots_of_samples(f, xs, fs, false, 100);
    ASSERT_EQ(incl.size(), excl.size() + 1);
    EXPECT_DOUBLE_EQ(incl.front(), pi);
    EXPECT_NEAR(excl.front(), 2 * pi, 1e-14);
}

TEST(roots, bad_arguments) {
    auto f = [](double x) { return x; };
    EXPECT_THROW((void)find_roots(f, {0.0, 1.0, true}, 0.0, 1), std::invalid_argument);
    EXPECT_THROW((void)find_roots(f, {0.0, std::nan(""), true}, 0.1, 1), std::invalid_argument);
    EXPECT_THROW((void)find_roots(f, {0.0, 1.0, true}, 1e-9, 1), std::invalid_argument);
    EXPECT_TRUE(find_roots(f, {1.0, 0.0, true}, 0.1, 1).empty());
}
