#include "massx/drift_stop.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace massx;

namespace {

using test::paper21;

template <class F> double bisect(F&& f, double a, double b) {
    double fa = f(a);
    for (int i = 0; i < 200; ++i) {
        const double m = 0.5 * (a + b), fm = f(m);
        if ((fa < 0) == (fm < 0)) {
            a = m;
            fa = fm;
        } else {
            b = m;
        }
    }
    return 0.5 * (a + b);
}

} // namespace

TEST(drift_stop, paper_section21_roots) {
    const ExchangeProblem p = paper21();
    const DriftStopResult r = solve_drift_stop(p, 0.0, 2);
    ASSERT_EQ(r.status, DriftStopStatus::ok);
    ASSERT_EQ(r.solutions.size(), 2u);
    // Eq. (12) typed from the paper, solved here by bisection: an independent route.
    const double k = 1.0 / 20, c1 = 10.0, x0 = 242, z0 = 62;
    auto eq12 = [&](double s) {
        return c1 * (8 * std::sin(s) - 6 * s * std::cos(s)) +
               k * (k + 2) / ((k + 1) * (k + 1)) * (x0 * std::cos(s) - 2 * z0 * std::sin(s));
    };
    const double s1 = bisect(eq12, 4.2, 4.6), s2 = bisect(eq12, 7.5, 7.9);
    const double got1 = 0.5 * r.solutions[0].thrown.u, got2 = 0.5 * r.solutions[1].thrown.u;
    EXPECT_NEAR(got1, s1, 1e-10);
    EXPECT_NEAR(got2, s2, 1e-10);
    // Printed: s = 4.4386, t_m = 8070 s, |δv| = 0.85 m/s; s = 7.6994, t_m = 13999 s, |δv| ≈ 1.42.
    EXPECT_NEAR(got1, 4.4386, 5e-5);
    EXPECT_NEAR(got2, 7.6994, 5e-5);
    EXPECT_NEAR(r.solutions[0].t_m, 8070, 0.5);
    EXPECT_NEAR(r.solutions[1].t_m, 13999, 0.5);
    EXPECT_NEAR(r.solutions[0].thrown.dv.norm(), 0.85, 0.005);
    EXPECT_NEAR(r.solutions[1].thrown.dv.norm(), 1.42, 0.005);
    // Eq. (13) as printed: 15098 sin s + 4961 cos s − 13230 s cos s = 0 (4-digit coefficients).
    auto eq13 = [](double s) { return 15098 * std::sin(s) + 4961 * std::cos(s) - 13230 * s * std::cos(s); };
    EXPECT_NEAR(bisect(eq13, 4.2, 4.6), got1, 2e-4);
    EXPECT_NEAR(bisect(eq13, 7.5, 7.9), got2, 2e-4);
    for (const auto& s : r.solutions) EXPECT_NEAR(s.relative[0], 0.0, 1e-11);
}

TEST(drift_stop, paper_section22_both_closed) {
    const double a = 100, b = 100, w = 0.0011;
    ExchangeProblem p = paper21();
    p.thrower.state << 2 * a, -std::sqrt(3.0) * b, -b, 2 * b * w, std::sqrt(3.0) * a * w, a * w;
    // radius² = 4(a² + b²) and the orbit is in the plane ⟂ (0, −1, √3), at every time
    for (double t : {0.0, 1000.0, 3000.0}) {
        const State s = propagate(p.thrower.state, t, w);
        EXPECT_NEAR(s.head<3>().squaredNorm(), 4 * (a * a + b * b), 1e-8);
        EXPECT_NEAR(-s[1] + std::sqrt(3.0) * s[2], 0.0, 1e-9);
    }
    const DriftStopResult r = solve_both_closed(p, 0.0, 3);
    ASSERT_EQ(r.status, DriftStopStatus::ok);
    ASSERT_EQ(r.solutions.size(), 3u);
    for (std::size_t n = 0; n < 3; ++n) { // a cos(u/2) + b sin(u/2) = 0: u = 3π/2 + 2πn
        EXPECT_NEAR(r.solutions[n].thrown.u, 1.5 * pi + 2 * pi * double(n), 1e-9);
        EXPECT_NEAR(r.solutions[n].thrower[0], 0.0, 1e-9);
        EXPECT_NEAR(r.solutions[n].catcher[0], 0.0, 1e-9);
    }
    // The paper's 2.1 example drifts: closing both orbits is impossible, and said so.
    const DriftStopResult no = solve_both_closed(paper21(), 0.0, 3);
    EXPECT_EQ(no.status, DriftStopStatus::system_drifts);
    EXPECT_NE(no.reason.find("cannot be closed"), std::string::npos);
    EXPECT_TRUE(no.solutions.empty());
}

TEST(drift_stop, every_root_stops_the_drift_and_none_is_missed) {
    // Brute force: C̄1(t_m) from the full exchange on a dense grid; sign changes are bisected and
    // classified as roots (|C̄1| → 0) or poles (|C̄1| grows). No use of drift_stop_residual.
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> ut(-5000.0, 5000.0);
    int total_roots = 0;
    for (int i = 0; i < 1000; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double w = p.omega, te = p.epoch + ut(rng) * 1e-3 / w;
        const double window = 3 * period(w);
        const DriftStopResult r = solve_drift_stop(p, te, 100, window);
        const double scale = 1.0 + thrower_constants(p).cwiseAbs().maxCoeff() +
                             catcher_constants(p).cwiseAbs().maxCoeff();
        for (const auto& s : r.solutions) {
            ASSERT_TRUE(s.ok());
            EXPECT_LE(std::abs(s.relative[0]), 1e-9 * (scale + s.thrown.dv.norm() / w))
                << test::describe(p) << " te=" << te;
            EXPECT_GT(s.t_m, te);
            EXPECT_LE(s.t_m, te + window * (1 + 1e-12));
        }
        for (std::size_t k = 1; k < r.solutions.size(); ++k)
            EXPECT_LT(r.solutions[k - 1].t_m, r.solutions[k].t_m);
        total_roots += static_cast<int>(r.solutions.size());
        if (i >= 150) continue; // the brute force is slow: check completeness on the first 150
        auto c1bar = [&](double u) {
            const ExchangeResult e = exchange(p, te, te + u / w);
            return e.ok() ? e.relative[0] : std::nan("");
        };
        // C̄1 has poles where Δ = 0, and a root next to a pole would cancel its sign change:
        // scan C̄1·Δ instead (Δ from the formula), then keep the zeros where C̄1 itself vanishes.
        auto smooth = [&](double u) {
            const double d = 3 * u * std::sin(u) - 8 * (1 - std::cos(u));
            const double c = c1bar(u);
            return std::isfinite(c) ? c * d : 0.0;
        };
        const int n = 6000;
        const double umax = w * window, h = umax / n;
        std::vector<double> brute;
        double prev = smooth(h);
        for (int j = 2; j <= n; ++j) {
            const double cur = smooth(j * h);
            if ((prev < 0) != (cur < 0) && prev != 0 && cur != 0) {
                const double root = bisect(smooth, (j - 1) * h, j * h);
                const double c = c1bar(root);
                if (std::isfinite(c) && std::abs(c) < 1e-6 * scale) brute.push_back(root);
            }
            prev = cur;
        }
        // a root within a grid step of the window's ends may be seen by one and not the other
        std::vector<double> found;
        for (const auto& s : r.solutions) found.push_back(s.thrown.u);
        auto inner = [&](const std::vector<double>& v) {
            std::vector<double> o;
            for (double x : v)
                if (x > 2 * h && x < umax - 2 * h) o.push_back(x);
            return o;
        };
        const auto fb = inner(brute), ff = inner(found);
        ASSERT_EQ(ff.size(), fb.size()) << test::describe(p) << " te=" << te;
        for (std::size_t k = 0; k < fb.size(); ++k) EXPECT_NEAR(ff[k], fb[k], 1e-6);
    }
    EXPECT_GT(total_roots, 1000);
}

TEST(drift_stop, roots_at_the_window_edges_and_windows_not_from_zero) {
    // Roots found exactly (no scan): a root at either end of the window is found once and at
    // the end; a window that starts just past a root does not list it; a window that starts
    // anywhere lists the same roots as the wide one, from there on.
    std::mt19937 rng(test::seed + 21);
    std::uniform_real_distribution<double> ut(-3.0, 3.0);
    int edges = 0;
    for (int i = 0; i < 200; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double w = p.omega, T = period(w), te = p.epoch + ut(rng) * T;
        const DriftStopResult all = solve_drift_stop(p, te, 100, 4 * T);
        if (all.solutions.size() < 3) continue;
        const double f1 = all.solutions[1].t_m - te, f2 = all.solutions[2].t_m - te;
        DriftStopOptions o;
        o.max_roots = 100;
        o.flight_lo = f1;
        o.flight_hi = f2;
        const DriftStopResult both = solve_drift_stop(p, te, o);
        ASSERT_EQ(both.solutions.size(), 2u) << test::describe(p) << " te=" << te;
        EXPECT_NEAR(both.solutions[0].t_m - te, f1, 1e-9 * T);
        EXPECT_NEAR(both.solutions[1].t_m - te, f2, 1e-9 * T);
        o.flight_lo = f1 + 1e-6 * T;
        const DriftStopResult past = solve_drift_stop(p, te, o);
        ASSERT_EQ(past.solutions.size(), 1u) << test::describe(p) << " te=" << te;
        EXPECT_NEAR(past.solutions[0].t_m - te, f2, 1e-9 * T);
        // from the middle of the first gap, open-ended: the wide window's roots from there on
        DriftStopOptions mid;
        mid.max_roots = all.solutions.size() - 1;
        mid.flight_lo = 0.5 * (all.solutions[0].t_m + all.solutions[1].t_m) - te;
        const DriftStopResult from_mid = solve_drift_stop(p, te, mid);
        ASSERT_EQ(from_mid.solutions.size(), all.solutions.size() - 1);
        for (std::size_t k = 0; k < from_mid.solutions.size(); ++k)
            EXPECT_NEAR(from_mid.solutions[k].t_m, all.solutions[k + 1].t_m, 1e-9 * T);
        ++edges;
    }
    EXPECT_GT(edges, 100);
}

TEST(drift_stop, the_singular_zeros_at_whole_periods_are_counted_whatever_the_window_start) {
    // g(2πk) = 0 exactly for every problem (1 − cos u = sin u = 0) and the throw is singular
    // there (Δ = 0): each whole period of flight in the window is one rejected zero, whether the
    // window starts at 0 (excluded) or just after it. The search takes a period of u at a time,
    // so these zeros sit on its chunks' shared ends (a review found them dropped there).
    std::mt19937 rng(test::seed + 22);
    std::uniform_real_distribution<double> uw(1.2, 9.7);
    for (int i = 0; i < 100; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double T = period(p.omega), window = uw(rng) * T;
        const auto periods = static_cast<std::size_t>(std::floor(window / T));
        for (const double lo : {0.0, 1e-6 * T}) {
            DriftStopOptions o;
            o.max_roots = 1000;
            o.flight_lo = lo;
            o.flight_hi = window;
            const DriftStopResult r = solve_drift_stop(p, p.epoch, o);
            EXPECT_EQ(r.rejected_singular, periods) << "lo=" << lo << " " << test::describe(p);
        }
    }
}

TEST(drift_stop, flight_times_beyond_max_time_are_refused) {
    // a period of u no longer advances a double there: refused, not searched forever
    DriftStopOptions o;
    o.flight_lo = 1e20;
    o.flight_hi = 1e20 + 3e5;
    EXPECT_THROW((void)solve_drift_stop(paper21(), 0.0, o), std::invalid_argument);
    EXPECT_THROW((void)solve_drift_stop(paper21(), 1e20, 3, 1000.0), std::invalid_argument);
}

TEST(drift_stop, poles_are_not_roots) {
    // Paper 2.1 in a window around the Δ = 0 pole near u ≈ 8.6 (tan(u/2) = 3u/8): the only zero
    // of C̄1 in (0, 2.9π] is the root s = 4.4386, not the pole.
    const DriftStopResult r = solve_drift_stop(paper21(), 0.0, 10, 2.9 * pi / 0.0011);
    ASSERT_EQ(r.solutions.size(), 1u);
    EXPECT_NEAR(0.5 * r.solutions[0].thrown.u, 4.4386, 5e-5);
}

TEST(drift_stop, empty_window_says_so) {
    const DriftStopResult r = solve_drift_stop(paper21(), 0.0, 3, 1000.0);
    EXPECT_EQ(r.status, DriftStopStatus::no_root_in_window);
    EXPECT_NE(r.reason.find("no catch time"), std::string::npos);
}
