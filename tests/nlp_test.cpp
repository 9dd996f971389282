#include "massx/nlp.hpp"
#include "massx/optimize.hpp"

#include "test_util.hpp"
#include "window_util.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

using namespace massx;

namespace {

/// Hock–Schittkowski problem 71: min x1 x4 (x1 + x2 + x3) + x3 subject to x1 x2 x3 x4 ≥ 25,
/// Σ xi² = 40, 1 ≤ xi ≤ 5 (W. Hock, K. Schittkowski, Test Examples for Nonlinear Programming
/// Codes, Lecture Notes in Economics and Mathematical Systems 187, Springer 1981; the
/// problem pagmo2 ships as problems/hock_schittkowski_71.hpp).
class Hs71 : public NlpProblem {
  public:
    /// always_gradient: fill the gradients even when not asked (they are cheap here).
    explicit Hs71(bool always_gradient = true) : always_gradient_(always_gradient) {}

    [[nodiscard]] std::size_t dim() const override { return 4; }
    [[nodiscard]] NlpBounds bounds() const override { return {{1, 1, 1, 1}, {5, 5, 5, 5}}; }
    [[nodiscard]] std::size_t n_eq() const override { return 1; }
    [[nodiscard]] std::size_t n_ineq() const override { return 1; }
    /// SLSQP ends within ~1e-12 of both constraints (x ~ 1..5, products ~ 25), not always
    /// within 1e-12: 1e-10 is the tolerance the published 8 digits need, with room to spare.
    [[nodiscard]] std::vector<double> tolerances() const override { return {1e-10, 1e-10}; }
    [[nodiscard]] Fitness fitness(const double* x, bool with_gradient) const override {
        const double x1 = x[0], x2 = x[1], x3 = x[2], x4 = x[3];
        Fitness fit;
        fit.f = x1 * x4 * (x1 + x2 + x3) + x3;
        fit.eq = {x1 * x1 + x2 * x2 + x3 * x3 + x4 * x4 - 40.0};
        fit.ineq = {25.0 - x1 * x2 * x3 * x4};
        if (with_gradient || always_gradient_) {
            fit.grad_f = {x4 * (2 * x1 + x2 + x3), x1 * x4, x1 * x4 + 1.0, x1 * (x1 + x2 + x3)};
            fit.grad_eq = {2 * x1, 2 * x2, 2 * x3, 2 * x4};
            fit.grad_ineq = {-x2 * x3 * x4, -x1 * x3 * x4, -x1 * x2 * x4, -x1 * x2 * x3};
        }
        return fit;
    }

  private:
    bool always_gradient_;
};

/// Every call of the wrapped problem's fitness, with its x and whether a gradient was asked.
struct Call {
    std::vector<double> x;
    bool with_gradient;
};

class Logged : public NlpProblem {
  public:
    Logged(const NlpProblem& inner, std::vector<Call>& log) : inner_(inner), log_(log) {}
    [[nodiscard]] std::size_t dim() const override { return inner_.dim(); }
    [[nodiscard]] NlpBounds bounds() const override { return inner_.bounds(); }
    [[nodiscard]] std::size_t n_eq() const override { return inner_.n_eq(); }
    [[nodiscard]] std::size_t n_ineq() const override { return inner_.n_ineq(); }
    [[nodiscard]] std::vector<double> tolerances() const override { return inner_.tolerances(); }
    [[nodiscard]] Fitness fitness(const double* x, bool with_gradient) const override {
        log_.push_back({std::vector<double>(x, x + dim()), with_gradient});
        return inner_.fitness(x, with_gradient);
    }

  private:
    const NlpProblem& inner_;
    std::vector<Call>& log_;
};

/// How many times each x (bitwise) was evaluated.
std::map<std::vector<std::uint64_t>, int> calls_per_point(const std::vector<Call>& log) {
    std::map<std::vector<std::uint64_t>, int> n;
    for (const Call& c : log) {
        std::vector<std::uint64_t> key;
        for (const double xi : c.x) key.push_back(std::bit_cast<std::uint64_t>(xi));
        ++n[key];
    }
    return n;
}

/// HS71 that throws `E` from its k-th fitness call.
template <class E> class ThrowsOnCall : public Hs71 {
  public:
    ThrowsOnCall(int k, E e) : k_(k), e_(std::move(e)) {}
    [[nodiscard]] Fitness fitness(const double* x, bool with_gradient) const override {
        if (++calls_ == k_) throw e_;
        return Hs71::fitness(x, with_gradient);
    }
    mutable int calls_ = 0;

  private:
    int k_;
    E e_;
};

struct custom_error : std::runtime_error {
    using std::runtime_error::runtime_error;
    int code = 7;
};
struct not_an_exception {
    int value;
};

/// The drift-stop program through the public API (drift_stop_fitness), in the solver's
/// variables x = ω (t_e − t_e.lo, τ).
class DriftStop : public NlpProblem {
  public:
    DriftStop(const ExchangeProblem& p, Objective o, const SearchWindow& w) : p_(p), o_(o), w_(w) {}
    [[nodiscard]] std::size_t dim() const override { return 2; }
    [[nodiscard]] NlpBounds bounds() const override {
        return {{0.0, p_.omega * w_.flight_lo},
                {p_.omega * (w_.te_hi - w_.te_lo), p_.omega * w_.flight_hi}};
    }
    [[nodiscard]] std::size_t n_eq() const override { return 1; }
    [[nodiscard]] std::size_t n_ineq() const override { return w_.max_throw_speed ? 1 : 0; }
    [[nodiscard]] std::vector<double> tolerances() const override {
        return std::vector<double>(n_eq() + n_ineq(), 1e-12);
    }
    [[nodiscard]] Fitness fitness(const double* x, bool) const override {
        return drift_stop_fitness(p_, o_, w_, w_.te_lo + x[0] / p_.omega, x[1] / p_.omega);
    }

  private:
    ExchangeProblem p_;
    Objective o_;
    SearchWindow w_;
};

} // namespace

// Tier 3: the published optimum of HS71 (Hock & Schittkowski 1981: f* = 17.0140173,
// x* = (1, 4.7429994, 3.8211503, 1.3794082), printed to 8 significant digits).
TEST(nlp, hock_schittkowski_71_reaches_the_published_optimum) {
    for (const bool always_gradient : {true, false}) {
        const Hs71 hs(always_gradient);
        const NlpResult r = solve_local(hs, {1, 5, 5, 1});
        ASSERT_TRUE(r.feasible) << "nlopt code " << r.nlopt_code;
        EXPECT_GT(r.nlopt_code, 0);
        EXPECT_NEAR(r.value, 17.0140173, 1e-6);
        const double xs[4] = {1.0, 4.7429994, 3.8211503, 1.3794082};
        for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.x[i], xs[i], 1e-6) << "x" << i + 1;
        EXPECT_LE(r.max_violation, 1e-10);
        // the result is what the problem says at r.x
        const Fitness f = hs.fitness(r.x.data(), false);
        EXPECT_EQ(f.f, r.value);
    }
}

TEST(nlp, an_exception_in_fitness_reaches_the_caller_with_its_type_and_message) {
    for (const int k : {1, 2, 4, 6}) { // HS71 from (1, 5, 5, 1) takes 7 evaluations
        const std::string what = "fitness: bad point " + std::to_string(k);
        const ThrowsOnCall<custom_error> bad(k, custom_error(what));
        try {
            (void)solve_local(bad, {1, 5, 5, 1});
            ADD_FAILURE() << "no exception at call " << k;
        } catch (const custom_error& e) {
            EXPECT_EQ(std::string(e.what()), what);
            EXPECT_EQ(e.code, 7);
        }
        // NLopt is stopped at once: no call after the one that threw
        EXPECT_EQ(bad.calls_, k);
    }
    const ThrowsOnCall<not_an_exception> odd(3, not_an_exception{42});
    try {
        (void)solve_local(odd, {1, 5, 5, 1});
        ADD_FAILURE() << "no exception";
    } catch (const not_an_exception& e) {
        EXPECT_EQ(e.value, 42);
    }
}

TEST(nlp, inconsistent_problems_are_refused) {
    const Hs71 hs;
    EXPECT_THROW((void)solve_local(hs, {1, 5, 5}), std::invalid_argument);
    EXPECT_THROW((void)solve_local(hs, {1, 5, NAN, 1}), std::invalid_argument);
    // a fitness of the wrong shape, from inside NLopt's callback
    class Short : public Hs71 {
        [[nodiscard]] Fitness fitness(const double* x, bool g) const override {
            Fitness f = Hs71::fitness(x, g);
            f.ineq.clear();
            return f;
        }
    } const short_fitness;
    EXPECT_THROW((void)solve_local(short_fitness, {1, 5, 5, 1}), std::invalid_argument);
    // NLopt itself refuses two equalities in one dimension; the message names the call
    class TwoEqualities : public NlpProblem {
        [[nodiscard]] std::size_t dim() const override { return 1; }
        [[nodiscard]] NlpBounds bounds() const override { return {{0.0}, {1.0}}; }
        [[nodiscard]] std::size_t n_eq() const override { return 2; }
        [[nodiscard]] std::vector<double> tolerances() const override { return {1e-9, 1e-9}; }
        [[nodiscard]] Fitness fitness(const double* x, bool) const override {
            return {x[0], {x[0], x[0] - 1.0}, {}, {1.0}, {1.0, 1.0}, {}};
        }
    } const two;
    try {
        (void)solve_local(two, {0.5});
        ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("nlopt_add_equality_mconstraint"), std::string::npos)
            << e.what();
    }
}

// Tier 3: the drift-stop program's gradients (objective, C̄1, speed limit) against central
// differences in the solver's variables, at random points of random scenarios; its values
// against the full exchange.
TEST(nlp, drift_stop_gradients_match_finite_differences) {
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> uu(0.2, 6.0), ut(0.0, 1.0), us(0.5, 2.0);
    int checked = 0;
    for (int i = 0; i < 300; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double w = p.omega, T = 2.0 * pi / w;
        const double u = uu(rng);
        if (std::abs(std::sin(u)) < 0.2 || std::abs(throw_determinant(u)) < 0.2 * u) continue;
        const double te = p.epoch + ut(rng) * T, tau = u / w;
        SearchWindow win = test::window(p.epoch, p.epoch + T, 0.0, T);
        const ExchangeResult ex = exchange(p, te, te + tau);
        ASSERT_TRUE(ex.ok());
        const double v = us(rng) * ex.thrown.dv.norm();
        if (i % 2 == 0) win.max_throw_speed = v; // half with, half without the speed limit
        const double L = length_scale(p);
        const Shape s0 = shape(thrower_constants(p) - catcher_constants(p));
        const double h = 1e-5; // in x = ω t: 1e-5 rad
        for (const Objective o : {Objective::closest, Objective::min_dv, Objective::min_time}) {
            const Fitness f = drift_stop_fitness(p, o, win, te, tau);
            ASSERT_EQ(f.eq.size(), 1u);
            ASSERT_EQ(f.ineq.size(), win.max_throw_speed ? 1u : 0u);
            ASSERT_EQ(f.grad_f.size(), 2u);
            const Fitness a = drift_stop_fitness(p, o, win, te + h / w, tau);
            const Fitness b = drift_stop_fitness(p, o, win, te - h / w, tau);
            const Fitness c = drift_stop_fitness(p, o, win, te, tau + h / w);
            const Fitness d = drift_stop_fitness(p, o, win, te, tau - h / w);
            auto check = [&](const char* what, double ga, double gb, double fa, double fb,
                             double fc, double fd, double value) {
                const double d0 = (fa - fb) / (2 * h), d1 = (fc - fd) / (2 * h);
                const double norm = std::hypot(ga, gb);
                EXPECT_LE(std::hypot(d0 - ga, d1 - gb),
                          1e-5 * norm + 1e-9 * (1.0 + std::abs(value)))
                    << what << " " << to_string(o) << " u=" << u << " " << test::describe(p);
            };
            check("objective", f.grad_f[0], f.grad_f[1], a.f, b.f, c.f, d.f, f.f);
            check("C1bar", f.grad_eq[0], f.grad_eq[1], a.eq[0], b.eq[0], c.eq[0], d.eq[0], f.eq[0]);
            if (win.max_throw_speed)
                check("speed", f.grad_ineq[0], f.grad_ineq[1], a.ineq[0], b.ineq[0], c.ineq[0],
                      d.ineq[0], f.ineq[0]);
            // the values, from the explicit exchange and the documented scales
            EXPECT_NEAR(f.eq[0] * L, ex.relative[0], 1e-9 * L) << test::describe(p);
            if (win.max_throw_speed) {
                EXPECT_NEAR(f.ineq[0], ex.thrown.dv.squaredNorm() / (v * v) - 1.0, 1e-9);
            }
            double phi = 0.0, k = 1.0;
            switch (o) {
            case Objective::closest: {
                const Shape s1 = shape(ex.relative);
                phi = (s1.A - s0.A) * (s1.A - s0.A) + (s1.B - s0.B) * (s1.B - s0.B);
                k = 1.0 / (s0.A * s0.A + s0.B * s0.B + 1.0);
                break;
            }
            case Objective::min_dv:
                phi = ex.thrown.dv.squaredNorm();
                k = 1.0 / (w * L * w * L);
                break;
            case Objective::min_time:
                phi = tau;
                k = w;
                break;
            }
            EXPECT_NEAR(f.f, k * phi, 1e-9 * (1.0 + std::abs(k * phi))) << to_string(o);
        }
        ++checked;
    }
    EXPECT_GT(checked, 100);
}

TEST(nlp, separation_bound_gradient_matches_finite_differences) {
    // search.min_separation's inequality 1 − s/d: its Danskin gradient (the distance at the
    // minimising time, held fixed or moving with the throw, the catch or the horizon's end)
    // against central differences of the whole minimum; kinks (two minima that swap) skipped.
    std::mt19937 rng(test::seed + 5);
    std::uniform_real_distribution<double> uu(0.2, 6.0), ut(0.0, 1.0);
    int checked = 0, at_events = 0;
    for (int i = 0; i < 300; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double w = p.omega, T = 2.0 * pi / w;
        const double u = uu(rng);
        if (std::abs(std::sin(u)) < 0.2 || std::abs(throw_determinant(u)) < 0.2 * u) continue;
        const double te = p.epoch + ut(rng) * T, tau = u / w;
        SearchWindow win = test::window(p.epoch, p.epoch + T, 0.0, T);
        win.separation_revs = 1.0 + 3.0 * ut(rng);
        const ExchangeResult ex = exchange(p, te, te + tau);
        ASSERT_TRUE(ex.ok());
        const double s = min_thrower_catcher(p, ex, win.separation_revs).distance;
        win.min_separation = s * (0.5 + ut(rng));
        const double d = *win.min_separation;
        const Fitness f = drift_stop_fitness(p, Objective::min_dv, win, te, tau);
        ASSERT_EQ(f.ineq.size(), 1u);
        EXPECT_NEAR(f.ineq[0], 1.0 - s / d, 1e-12);
        const double h = 1e-5; // rad
        auto g = [&](double dte, double dtau) {
            return drift_stop_fitness(p, Objective::min_dv, win, te + dte / w, tau + dtau / w).ineq[0];
        };
        const double f0 = f.ineq[0];
        const double fwd0 = (g(h, 0) - f0) / h, bwd0 = (f0 - g(-h, 0)) / h;
        const double fwd1 = (g(0, h) - f0) / h, bwd1 = (f0 - g(0, -h)) / h;
        const double scale = std::hypot(f.grad_ineq[0], f.grad_ineq[1]) + 1e-9;
        if (std::abs(fwd0 - bwd0) > 1e-3 * scale || std::abs(fwd1 - bwd1) > 1e-3 * scale) continue;
        EXPECT_LE(std::hypot(0.5 * (fwd0 + bwd0) - f.grad_ineq[0], 0.5 * (fwd1 + bwd1) - f.grad_ineq[1]),
                  1e-5 * scale)
            << "u=" << u << " " << test::describe(p);
        const Approach a = min_thrower_catcher(p, ex, win.separation_revs);
        if (std::abs(a.t - ex.t_e) < 1e-6 * T || std::abs(a.t - ex.t_m) < 1e-6 * T ||
            std::abs(a.t - ex.t_m - win.separation_revs * T) < 1e-6 * T)
            ++at_events;
        ++checked;
    }
    EXPECT_GT(checked, 100);
    EXPECT_GT(at_events, 10); // minima on the throw, the catch or the horizon's end are covered
}

TEST(nlp, drift_stop_has_a_penalty_where_no_throw_exists) {
    const ExchangeProblem p = test::paper3();
    SearchWindow w = default_window(p);
    w.max_throw_speed = 2.0;
    const Fitness f = drift_stop_fitness(p, Objective::min_dv, w, 100.0, 0.0); // no flight
    EXPECT_GE(f.f, 1e5);
    EXPECT_EQ(f.eq.at(0), f.f);
    EXPECT_EQ(f.ineq.at(0), f.f);
    for (const auto* g : {&f.grad_f, &f.grad_eq, &f.grad_ineq})
        for (const double gi : *g) EXPECT_EQ(gi, 0.0);
}

// One fitness call per distinct x that NLopt asks for, although NLopt makes at least three
// callbacks there (objective, equalities, inequalities).
TEST(nlp, one_fitness_call_per_point) {
    {
        std::vector<Call> log;
        const Hs71 hs(true);
        const NlpResult r = solve_local(Logged(hs, log), {1, 5, 5, 1});
        const auto per_point = calls_per_point(log);
        EXPECT_EQ(per_point.size(), log.size()) << "a point was evaluated twice";
        EXPECT_EQ(static_cast<std::size_t>(r.evaluations), log.size());
        EXPECT_GE(r.callbacks, 3 * (r.evaluations - 1));
        EXPECT_GT(r.evaluations, 5);
    }
    {
        // a problem that computes its gradient only when asked is evaluated at most twice at a
        // point: once without it (SLSQP's line search), once with it
        std::vector<Call> log;
        const Hs71 hs(false);
        (void)solve_local(Logged(hs, log), {1, 5, 5, 1});
        const auto per_point = calls_per_point(log);
        for (const auto& [x, n] : per_point) EXPECT_LE(n, 2);
    }
    // the drift-stop program on random scenarios, with and without a speed limit
    std::mt19937 rng(test::seed + 1);
    std::uniform_real_distribution<double> ut(0.0, 1.0), uu(0.3, 5.5);
    int solved = 0;
    for (int i = 0; i < 40; ++i) {
        const ExchangeProblem p = test::random_problem(rng);
        const double T = 2.0 * pi / p.omega;
        SearchWindow w = test::window(p.epoch, p.epoch + T, 0.0, T);
        const double te = p.epoch + ut(rng) * T, tau = uu(rng) / p.omega;
        const ExchangeResult ex = exchange(p, te, te + tau);
        if (!ex.ok()) continue;
        if (i % 2 == 1) w.max_throw_speed = 1.5 * ex.thrown.dv.norm();
        for (const Objective o : {Objective::closest, Objective::min_dv, Objective::min_time}) {
            std::vector<Call> log;
            const DriftStop ds(p, o, w);
            const NlpResult r =
                solve_local(Logged(ds, log), {p.omega * (te - w.te_lo), p.omega * tau});
            const auto per_point = calls_per_point(log);
            EXPECT_EQ(per_point.size(), log.size()) << to_string(o) << " " << test::describe(p);
            EXPECT_EQ(static_cast<std::size_t>(r.evaluations), log.size());
            EXPECT_GE(r.callbacks, (w.max_throw_speed ? 3 : 2) * (r.evaluations - 1));
            ++solved;
        }
    }
    EXPECT_GT(solved, 60);
}
