#include "massx/optimize.hpp"

#include "test_util.hpp"
#include "window_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

using namespace massx;

namespace {

using test::paper3;

/// Objective of an exchange, from its explicit after-states (not from evaluate()).
double objective_of(const ExchangeProblem& p, Objective o, const ExchangeResult& e) {
    switch (o) {
    case Objective::closest: {
        const State rel0 = p.thrower.state - p.catcher.state;
        const Shape s0 = shape(constants_from_state(rel0, p.epoch, p.omega));
        const Shape s1 = shape(e.relative);
        return (s1.A - s0.A) * (s1.A - s0.A) + (s1.B - s0.B) * (s1.B - s0.B);
    }
    case Objective::min_dv: return e.thrown.dv.squaredNorm();
    case Objective::min_time: return e.t_m - e.t_e;
    }
    return 0;
}

/// The thrower–catcher minimum of an exchange from t_e to `revs` periods after t_m, independently
/// of safety.cpp: the distance sampled 200 times per period with the transition matrix, each
/// sampled local minimum (and each end) refined by golden section on the distance itself.
double dense_separation(const ExchangeProblem& p, const ExchangeResult& e, double revs) {
    const double w = p.omega, T = period(w);
    auto dist = [&](double t) {
        const State c = t <= e.t_m ? catcher_state(p, t) : State(propagate(e.catcher_after, t - e.t_m, w));
        return (propagate(e.thrower_after, t - e.t_e, w) - c).head<3>().norm();
    };
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [t0, t1] : {std::pair{e.t_e, e.t_m}, std::pair{e.t_m, e.t_m + revs * T}}) {
        const int n = std::max(8, static_cast<int>(std::ceil(200.0 * (t1 - t0) / T)));
        std::vector<double> d(n + 1);
        for (int k = 0; k <= n; ++k) d[k] = dist(t0 + (t1 - t0) * k / n);
        best = std::min({best, d.front(), d.back()});
        for (int k = 0; k <= n; ++k) {
            if ((k > 0 && d[k - 1] < d[k]) || (k < n && d[k + 1] < d[k])) continue;
            double a = t0 + (t1 - t0) * std::max(k - 1, 0) / n, b = t0 + (t1 - t0) * std::min(k + 1, n) / n;
            const double g = 0.5 * (std::sqrt(5.0) - 1.0);
            for (int it = 0; it < 100 && b - a > 1e-9; ++it) {
                const double c = b - g * (b - a), dd = a + g * (b - a);
                if (dist(c) < dist(dd)) b = dd;
                else a = c;
            }
            best = std::min(best, dist(0.5 * (a + b)));
        }
    }
    return best;
}

/// Brute force: on a grid of throw times, every flight time where C̄1·Δ changes sign (C̄1 from
/// the full exchange), bisected; the best objective among the feasible throws.
double brute_force(const ExchangeProblem& p, Objective o, const SearchWindow& w, int n_te,
                   int n_tau) {
    double best = std::numeric_limits<double>::infinity();
    const double wm = p.omega;
    auto q = [&](double te, double tau) {
        const ExchangeResult e = exchange(p, te, te + tau);
        const double u = wm * tau;
        const double d = 3 * u * std::sin(u) - 8 * (1 - std::cos(u));
        return e.ok() ? e.relative[0] * d : 0.0;
    };
    const double scale = 1.0 + thrower_constants(p).cwiseAbs().maxCoeff() +
                         catcher_constants(p).cwiseAbs().maxCoeff();
    for (int i = 0; i <= n_te; ++i) {
        const double te = w.te_lo + (w.te_hi - w.te_lo) * i / n_te;
        double a = std::max(w.flight_lo, 1e-9 / wm), qa = q(te, a);
        for (int j = 1; j <= n_tau; ++j) {
            const double b = w.flight_lo + (w.flight_hi - w.flight_lo) * j / n_tau, qb = q(te, b);
            if (qa != 0 && qb != 0 && (qa < 0) != (qb < 0)) {
                double lo = a, hi = b, flo = qa;
                for (int k = 0; k < 80; ++k) {
                    const double m = 0.5 * (lo + hi), fm = q(te, m);
                    if ((fm < 0) == (flo < 0)) {
                        lo = m;
                        flo = fm;
                    } else {
                        hi = m;
                    }
                }
                const ExchangeResult e = exchange(p, te, te + 0.5 * (lo + hi));
                const bool speed_ok =
                    !w.max_throw_speed || e.thrown.dv.norm() <= *w.max_throw_speed;
                const bool separation_ok = !w.min_separation || !e.ok() ||
                                           dense_separation(p, e, w.separation_revs) >= *w.min_separation;
                if (e.ok() && std::abs(e.relative[0]) < 1e-7 * scale && speed_ok && separation_ok)
                    best = std::min(best, objective_of(p, o, e));
            }
            a = b;
            qa = qb;
        }
    }
    return best;
}

/// The three problems of the benchmark on paper-3: closest and min-dv over the default
/// window, min-time with flight times of at least 100 s.
std::vector<std::pair<Objective, SearchWindow>> benchmark_cases(const ExchangeProblem& p) {
    SearchWindow w100 = default_window(p);
    w100.flight_lo = 100.0;
    return {{Objective::closest, default_window(p)},
            {Objective::min_dv, default_window(p)},
            {Objective::min_time, w100}};
}

} // namespace

TEST(optimize, gradients_match_finite_differences) {
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> uu(0.2, 6.0), ut(-1.0, 1.0);
    int checked = 0;
    for (int i = 0; i < 300; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double u = uu(rng);
        if (std::abs(std::sin(u)) < 0.2 || std::abs(throw_determinant(u)) < 0.2 * u) continue;
        const double te = p.epoch + ut(rng) / p.omega, tau = u / p.omega, h = 1e-5 / p.omega;
        for (Objective o : {Objective::closest, Objective::min_dv, Objective::min_time}) {
            const ThrowEvaluation e = evaluate(p, o, te, tau);
            ASSERT_TRUE(e.ok);
            const ThrowEvaluation a = evaluate(p, o, te + h, tau), b = evaluate(p, o, te - h, tau);
            const ThrowEvaluation c = evaluate(p, o, te, tau + h), d = evaluate(p, o, te, tau - h);
            const Eigen::Vector2d fv((a.value - b.value) / (2 * h), (c.value - d.value) / (2 * h));
            const Eigen::Vector2d fc((a.c1bar - b.c1bar) / (2 * h), (c.c1bar - d.c1bar) / (2 * h));
            const Eigen::Vector2d fs((a.speed2 - b.speed2) / (2 * h), (c.speed2 - d.speed2) / (2 * h));
            EXPECT_LE((fv - e.d_value).norm(), 1e-5 * e.d_value.norm() + 1e-9 * std::abs(e.value) * p.omega)
                << to_string(o) << " u=" << u << " " << test::describe(p);
            EXPECT_LE((fc - e.d_c1bar).norm(), 1e-5 * e.d_c1bar.norm() + 1e-12) << test::describe(p);
            EXPECT_LE((fs - e.d_speed2).norm(), 1e-5 * e.d_speed2.norm() + 1e-15) << test::describe(p);
            // the value agrees with the explicit exchange
            EXPECT_NEAR(e.value, objective_of(p, o, exchange(p, te, te + tau)), 1e-9 * (1 + std::abs(e.value)));
        }
        ++checked;
    }
    EXPECT_GT(checked, 100);
}

TEST(optimize, evaluate_is_its_building_blocks_to_the_bit) {
    // evaluate() precomputes what depends on the problem alone and shares one STM and one
    // impulse-map angle; its values must be those of the public building blocks, bit for bit.
    std::mt19937 rng(test::seed + 16);
    std::uniform_real_distribution<double> uu(0.05, 12.0), ut(-20.0, 20.0);
    int checked = 0;
    for (int i = 0; i < 200; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double te = p.epoch + ut(rng) / p.omega, tau = uu(rng) / p.omega;
        const ThrowSolution th = solve_throw(thrower_state(p, te), catcher_state(p, te), tau, p.omega);
        for (Objective o : {Objective::closest, Objective::min_dv, Objective::min_time}) {
            const ThrowEvaluation e = evaluate(p, o, te, tau);
            ASSERT_EQ(e.ok, th.status == ThrowStatus::ok);
            if (!e.ok) continue;
            const double m = p.payload_mass;
            const double scale = m / p.thrower.mass + m / (p.catcher.mass + m);
            const Constants cbar = relative_constants(p, te, th.dv);
            const Vec3 d_te = th.ddv_dte + th.ddv_dtm;
            const Constants dc_te =
                -scale * (impulse_map_rate(te, p.omega) * th.dv + impulse_map(te, p.omega) * d_te);
            const Constants dc_tau = -scale * (impulse_map(te, p.omega) * th.ddv_dtm);
            EXPECT_EQ(e.c1bar, cbar[0]);
            EXPECT_EQ(e.d_c1bar[0], dc_te[0]);
            EXPECT_EQ(e.d_c1bar[1], dc_tau[0]);
            EXPECT_EQ(e.speed2, th.dv.squaredNorm());
            EXPECT_EQ(e.d_speed2[0], 2.0 * th.dv.dot(d_te));
            EXPECT_EQ(e.d_speed2[1], 2.0 * th.dv.dot(th.ddv_dtm));
            if (o == Objective::closest) {
                const Shape s0 = shape(thrower_constants(p) - catcher_constants(p));
                const double a = std::hypot(cbar[1], cbar[2]), b = std::hypot(cbar[4], cbar[5]);
                EXPECT_EQ(e.value, (a - s0.A) * (a - s0.A) + (b - s0.B) * (b - s0.B));
                // (its gradient: gradients_match_finite_differences)
            } else {
                EXPECT_TRUE(e.d_value == (o == Objective::min_dv ? e.d_speed2 : Eigen::Vector2d(0.0, 1.0)));
                EXPECT_EQ(e.value, o == Objective::min_dv ? th.dv.squaredNorm() : tau);
            }
            ++checked;
        }
    }
    EXPECT_GT(checked, 300);
}

// The paper's section 3 against the independent reference tests/reference/paper_reference.py
// (numpy/scipy: integrated STM, dense scan, SLSQP polish; see docs/errata.md).
TEST(optimize, paper_section3_against_independent_reference) {
    const ExchangeProblem p = paper3();
    const SearchWindow w = default_window(p);
    const OptimizeResult c = optimize(p, Objective::closest, w);
    ASSERT_EQ(c.status, OptimizeStatus::ok);
    EXPECT_NEAR(c.optima[0].exchange.t_e, 3396.7319, 2e-3);
    EXPECT_NEAR(c.optima[0].exchange.t_m, 4297.2264, 2e-3);
    EXPECT_NEAR(c.optima[0].value, 0.838088, 1e-6);
    ASSERT_GE(c.optima.size(), 2u); // the paper's own point is the second local minimum
    EXPECT_NEAR(c.optima[1].exchange.t_e, 4380.0314, 2e-3);
    EXPECT_NEAR(c.optima[1].exchange.t_m, 5286.5177, 2e-3);
    EXPECT_NEAR(c.optima[1].value, 21.709936, 1e-5);

    const OptimizeResult d = optimize(p, Objective::min_dv, w);
    ASSERT_EQ(d.status, OptimizeStatus::ok);
    EXPECT_NEAR(d.optima[0].exchange.thrown.dv.norm(), 1.2458812, 1e-7);
    EXPECT_NEAR(d.optima[0].exchange.t_e, 1817.0733, 0.05); // the objective is flat here
    EXPECT_NEAR(d.optima[0].exchange.thrown.dv[0], 0.8156098, 1e-7); // = ω C1 / (k (k + 2))

    const OptimizeResult t = optimize(p, Objective::min_time, w);
    EXPECT_EQ(t.status, OptimizeStatus::no_minimum);
    EXPECT_NE(t.reason.find("768.27"), std::string::npos) << t.reason;
    EXPECT_TRUE(t.optima.empty());

    SearchWindow w100 = w;
    w100.flight_lo = 100.0;
    const OptimizeResult b = optimize(p, Objective::min_time, w100);
    ASSERT_EQ(b.status, OptimizeStatus::ok);
    EXPECT_EQ(b.optima[0].value, 100.0);
    EXPECT_NEAR(b.optima[0].exchange.t_e, 925.9297, 2e-3);
    EXPECT_NEAR(b.optima[0].exchange.thrown.dv.norm(), 2.8591116, 1e-6);
    ASSERT_EQ(b.optima[0].active_bounds.size(), 1u);
    EXPECT_EQ(b.optima[0].active_bounds[0], "flight_time.lo");
}

TEST(optimize, speed_limit_is_an_active_bound) {
    const ExchangeProblem p = paper3();
    SearchWindow w = default_window(p);
    w.max_throw_speed = 2.0;
    const OptimizeResult r = optimize(p, Objective::min_time, w);
    ASSERT_EQ(r.status, OptimizeStatus::ok);
    EXPECT_NEAR(r.optima[0].exchange.thrown.dv.norm(), 2.0, 1e-6);
    EXPECT_NE(std::find(r.optima[0].active_bounds.begin(), r.optima[0].active_bounds.end(),
                        "max_throw_speed"),
              r.optima[0].active_bounds.end());
    // and nothing faster within the limit: brute force
    const double brute = brute_force(p, Objective::min_time, w, 400, 400);
    EXPECT_LE(r.optima[0].value, brute + 1e-6);
}

TEST(optimize, no_feasible_throw_says_so) {
    const ExchangeProblem p = paper3();
    const SearchWindow w = test::window(0.0, 10.0, 10.0, 20.0);
    const OptimizeResult r = optimize(p, Objective::min_dv, w);
    EXPECT_EQ(r.status, OptimizeStatus::infeasible);
    EXPECT_NE(r.reason.find("no throw in the window"), std::string::npos);
    SearchWindow slow = default_window(p);
    slow.max_throw_speed = 0.5; // below δẋ* = 0.8156 m/s: impossible
    EXPECT_EQ(optimize(p, Objective::min_dv, slow).status, OptimizeStatus::infeasible);
    EXPECT_THROW((void)optimize(p, Objective::min_dv, test::window(5, 5, 0, 10)),
                 std::invalid_argument);
    // a fuzz finding: a flight window at 3.7e19 s, where T/48 is below the ulp of the time, hung
    // the slice scan; times beyond max_time are refused at once
    EXPECT_THROW((void)optimize(p, Objective::closest, test::window(0, 1e-300, 3.7e19, 3.7e19 + 5712)),
                 std::invalid_argument);
    EXPECT_THROW((void)optimize(p, Objective::closest, test::window(2e12, 2e12 + 100, 0, 100)),
                 std::invalid_argument);
}

TEST(optimize, never_worse_than_brute_force_and_always_feasible) {
    std::mt19937 rng(test::seed + 7);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    int compared = 0;
    std::size_t solves = 0, slsqp = 0, corrected = 0;
    for (int i = 0; i < 360; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double T = period(p.omega);
        const Objective o = static_cast<Objective>(i % 3);
        SearchWindow w = test::random_window(rng, p.epoch, T, o == Objective::min_time ? 0.02 * T : 0.0);
        if (i % 7 == 0) w.max_throw_speed = p.omega * 600.0 * (0.5 + uni(rng));
        const OptimizeResult r = optimize(p, o, w);
        solves += r.local_solves;
        slsqp += r.slsqp_solves;
        corrected += r.corrected;
        const double brute = brute_force(p, o, w, 60, 120);
        const double scale = 1.0 + thrower_constants(p).cwiseAbs().maxCoeff() +
                             catcher_constants(p).cwiseAbs().maxCoeff();
        if (r.status == OptimizeStatus::infeasible) {
            EXPECT_FALSE(std::isfinite(brute)) << "brute force found " << brute << " " << test::describe(p);
            continue;
        }
        ASSERT_EQ(r.status, OptimizeStatus::ok) << r.reason << " " << test::describe(p);
        ASSERT_FALSE(r.optima.empty());
        for (const Optimum& opt : r.optima) {
            const ExchangeResult& e = opt.exchange;
            ASSERT_TRUE(e.ok());
            EXPECT_LE(std::abs(e.relative[0]), 1e-9 * scale) << test::describe(p);
            EXPECT_GE(e.t_e, w.te_lo);
            EXPECT_LE(e.t_e, w.te_hi);
            EXPECT_GE(e.t_m - e.t_e, w.flight_lo * (1 - 1e-12));
            EXPECT_LE(e.t_m - e.t_e, w.flight_hi * (1 + 1e-12));
            if (w.max_throw_speed) {
                EXPECT_LE(e.thrown.dv.norm(), *w.max_throw_speed * (1 + 1e-9));
            }
            EXPECT_NEAR(opt.value, objective_of(p, o, e), 1e-9 * (1 + std::abs(opt.value)));
        }
        for (std::size_t k = 1; k < r.optima.size(); ++k)
            EXPECT_LE(r.optima[k - 1].value, r.optima[k].value);
        if (std::isfinite(brute)) {
            ++compared;
            EXPECT_LE(r.optima[0].value, brute + 1e-7 * std::abs(brute) + 1e-12)
                << to_string(o) << " " << test::describe(p) << " window te [" << w.te_lo << ", "
                << w.te_hi << "] tau [" << w.flight_lo << ", " << w.flight_hi << "]";
        }
    }
    EXPECT_GE(compared, 200);
    std::printf("local solves %zu, by SLSQP %zu, corrected by the walk %zu\n", solves, slsqp, corrected);
    // the refinement along the branch is the rule, SLSQP the exception (44 of 1,056 when this was
    // written, mostly where a speed limit cuts the branch), and the walk's check rarely improves
    // a result (7 of 1,056)
    EXPECT_LE(slsqp, solves / 10);
    EXPECT_LE(corrected, solves / 50);
}

TEST(optimize, the_paper_problems_are_refined_along_their_branches) {
    // The three problems of the benchmark: every start refined by the one-dimensional solve
    // along its branch (no SLSQP), each result already a minimum to the check's resolution
    // (no correction by the walk). A wrong derivative along the branch, or a refinement that
    // stops short, shows here as SLSQP solves or corrections, though the answers stay right.
    const ExchangeProblem p = paper3();
    const auto cases = benchmark_cases(p);
    for (const auto& [o, w] : cases) {
        const OptimizeResult r = optimize(p, o, w);
        ASSERT_EQ(r.status, OptimizeStatus::ok);
        EXPECT_GE(r.local_solves, 3u) << to_string(o);
        EXPECT_EQ(r.slsqp_solves, 0u) << to_string(o);
        EXPECT_EQ(r.corrected, 0u) << to_string(o);
    }
}

TEST(optimize, min_separation_never_worse_than_brute_force_and_always_kept) {
    // search.min_separation (issue 13): the bound set just above or below the separation of the
    // unbounded optimum, so that it is active in most cases; the result is compared with the
    // brute force filtered by dense_separation, which shares no code with safety.cpp.
    std::mt19937 rng(test::seed + 13);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    int compared = 0, active = 0, infeasible = 0;
    for (int i = 0; i < 200; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double T = period(p.omega);
        const Objective o = static_cast<Objective>(i % 3);
        SearchWindow w = test::random_window(rng, p.epoch, T, 0.02 * T);
        w.separation_revs = 2.0;
        const OptimizeResult free = optimize(p, o, w);
        if (free.status != OptimizeStatus::ok) continue;
        const double s0 = dense_separation(p, free.optima[0].exchange, w.separation_revs);
        w.min_separation = s0 * (i % 4 == 3 ? 0.8 : 1.0 + 0.3 * uni(rng));
        const OptimizeResult r = optimize(p, o, w);
        const double brute = brute_force(p, o, w, 60, 120);
        const std::string what = std::string(to_string(o)) + " " + test::describe(p) + " window te [" +
                                 std::to_string(w.te_lo) + ", " + std::to_string(w.te_hi) + "] tau [" +
                                 std::to_string(w.flight_lo) + ", " + std::to_string(w.flight_hi) +
                                 "] min_separation " + std::to_string(*w.min_separation);
        if (r.status == OptimizeStatus::infeasible) {
            ++infeasible;
            EXPECT_FALSE(std::isfinite(brute)) << "brute force found " << brute << " " << what;
            continue;
        }
        ASSERT_EQ(r.status, OptimizeStatus::ok) << r.reason << " " << what;
        for (const Optimum& opt : r.optima) {
            const double s = dense_separation(p, opt.exchange, w.separation_revs);
            EXPECT_GE(s, *w.min_separation * (1 - 1e-8)) << what;
            const bool on_bound = std::find(opt.active_bounds.begin(), opt.active_bounds.end(),
                                            "min_separation") != opt.active_bounds.end();
            EXPECT_EQ(on_bound, std::abs(s - *w.min_separation) <= 1e-7 * *w.min_separation)
                << "separation " << s << " " << what;
        }
        const auto& best = r.optima[0].active_bounds;
        if (std::find(best.begin(), best.end(), "min_separation") != best.end()) ++active;
        if (std::isfinite(brute)) {
            ++compared;
            EXPECT_LE(r.optima[0].value, brute + 1e-7 * std::abs(brute) + 1e-12) << what;
        }
    }
    EXPECT_GE(compared, 100);
    EXPECT_GE(active, 50);
    std::printf("min_separation: %d compared with brute force, %d with the bound active, %d infeasible\n",
                compared, active, infeasible);
}

TEST(optimize, a_shift_of_the_time_origin_changes_nothing) {
    // The same physics with the epoch and the window moved by E: the same throw, E later.
    const ExchangeProblem p = paper3();
    const SearchWindow w = default_window(p);
    for (Objective o : {Objective::closest, Objective::min_dv}) {
        const OptimizeResult r0 = optimize(p, o, w);
        for (double shift : {1e6, 1e9, 1e11}) {
            ExchangeProblem q = p;
            q.epoch += shift;
            SearchWindow ws = w;
            ws.te_lo += shift;
            ws.te_hi += shift;
            const OptimizeResult r = optimize(q, o, ws);
            ASSERT_EQ(r.status, OptimizeStatus::ok) << shift;
            // times are exact to the precision of doubles at that size
            const double tol = 2e-3 + 1e-15 * shift * 64;
            EXPECT_NEAR(r.optima[0].exchange.t_e - shift, r0.optima[0].exchange.t_e, tol) << to_string(o) << " " << shift;
            EXPECT_NEAR(r.optima[0].value, r0.optima[0].value, 1e-6 * std::abs(r0.optima[0].value)) << shift;
        }
    }
}

TEST(optimize, min_time_sees_a_pass_at_the_window_start) {
    // the thrower starts at the catcher's along-track position: flights down to 0 stop the drift
    ExchangeProblem p = paper3();
    p.thrower.state[0] = 0.0;
    const OptimizeResult r = optimize(p, Objective::min_time, default_window(p));
    EXPECT_EQ(r.status, OptimizeStatus::no_minimum) << r.reason;
}

TEST(optimize, coincident_in_plane_is_degenerate_not_a_search) {
    // thrower and catcher differ only cross-track: every throw has C̄1 = 0
    ExchangeProblem p = paper3();
    p.thrower.state << 0, 5, 0, 0, 0.01, 0;
    const OptimizeResult r = optimize(p, Objective::min_dv, default_window(p));
    EXPECT_EQ(r.status, OptimizeStatus::degenerate);
    EXPECT_NE(r.reason.find("coincide in the orbit plane"), std::string::npos);
    EXPECT_EQ(solve_drift_stop(p, 0.0, 3).status, DriftStopStatus::degenerate);
    // and the check is: every throw indeed stops the drift
    for (double tm : {300.0, 1500.0, 4000.0}) {
        const ExchangeResult e = exchange(p, 0.0, tm);
        ASSERT_TRUE(e.ok());
        EXPECT_NEAR(e.relative[0], 0.0, 1e-12);
    }
}

TEST(optimize, every_listed_optimum_is_a_local_minimum_along_its_branch) {
    // Independent check: step along C̄1 = 0 from each optimum (t_e ± δ, the flight time found by
    // bisection on C̄1 of the full exchange) and compare the objective there (objective_of).
    const ExchangeProblem p = paper3();
    const auto cases = benchmark_cases(p);
    int checked = 0;
    for (const auto& [o, w] : cases) {
        const OptimizeResult r = optimize(p, o, w);
        ASSERT_EQ(r.status, OptimizeStatus::ok);
        for (const Optimum& opt : r.optima) {
            const double te0 = opt.exchange.t_e, tau0 = opt.exchange.t_m - te0;
            auto c1 = [&](double te, double tau) { return exchange(p, te, te + tau).relative[0]; };
            for (const double dt : {-5.0, -0.5, 0.5, 5.0}) {
                const double te = te0 + dt;
                if (te < w.te_lo || te > w.te_hi) continue;
                // the nearest sign change of C̄1 in τ, outward from τ0 in steps of 0.25 s
                double lo = 0, hi = 0;
                bool found = false;
                for (double d = 0.25; d <= 40.0 && !found; d += 0.25)
                    for (const double sgn : {-1.0, 1.0}) {
                        const double a = tau0 + sgn * (d - 0.25), b = tau0 + sgn * d;
                        if ((c1(te, a) < 0) != (c1(te, b) < 0)) {
                            lo = std::min(a, b);
                            hi = std::max(a, b);
                            found = true;
                            break;
                        }
                    }
                if (!found) continue;
                const bool neg_lo = c1(te, lo) < 0;
                for (int k = 0; k < 60; ++k) {
                    const double m = 0.5 * (lo + hi);
                    ((c1(te, m) < 0) == neg_lo ? lo : hi) = m;
                }
                const double tau = 0.5 * (lo + hi);
                if (tau < w.flight_lo || tau > w.flight_hi) continue;
                const double v = objective_of(p, o, exchange(p, te, te + tau));
                EXPECT_GE(v, opt.value - 1e-9 * (1 + std::abs(opt.value)))
                    << to_string(o) << ": the optimum at t_e = " << te0 << " s, value " << opt.value
                    << " is not a local minimum: t_e = " << te << " s gives " << v;
                ++checked;
            }
        }
    }
    EXPECT_GT(checked, 12);
}
