// Campaigns against checks that share no code with them: every reported sequence replayed by an
// Odeint integration of the CW equations with the impulses applied at the events and the
// momentum bookkeeping written here; reshape's optimum against a brute-force search written
// here (a fine grid over the four event times, the best points polished).

#include "massx/campaign.hpp"

#include "massx/nlp.hpp"
#include "odeint_util.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <random>
#include <vector>

using namespace massx;

namespace {

/// The paper's §3 formation: A = 100.7 m, B = 120.4 m, C1 = 76 m (configs/paper-3.json).
ExchangeProblem paper3() { return test::paper3(); }

CampaignLimits paper_limits(const ExchangeProblem& p) {
    CampaignLimits lim;
    lim.flight_lo = 0.0;
    lim.flight_hi = period(p.omega);
    lim.horizon = 2 * period(p.omega);
    return lim;
}

/// Replays a flight with Odeint: both satellites and the payload integrated between the events,
/// the reported δv applied at each throw and the catch made here (inelastic, momentum). Checks
/// that the payload reaches the catcher, the orbit after every exchange, the momentum at every
/// event, who throws and the masses. Returns the largest relative error of the orbits.
double replay(const ExchangeProblem& p, const CampaignFlight& f) {
    const double w = p.omega, m = p.payload_mass;
    const double bare[2] = {p.thrower.mass, p.catcher.mass};
    State s[2] = {p.thrower.state, p.catcher.state};
    double now = p.epoch, worst = 0.0;
    int holder = 0;
    for (std::size_t i = 0; i < f.steps.size(); ++i) {
        const CampaignStep& st = f.steps[i];
        const ExchangeResult& r = st.result;
        // who throws and what it weighs: the holder of the payload, bare masses
        EXPECT_EQ(st.from, holder) << "exchange " << i + 1;
        EXPECT_EQ(st.to, 1 - holder);
        EXPECT_EQ(st.problem.thrower.mass, bare[holder]);
        EXPECT_EQ(st.problem.catcher.mass, bare[1 - holder]);
        EXPECT_EQ(st.problem.payload_mass, m);
        const int a = holder, b = 1 - holder;
        // to the throw
        s[a] = test::fly(s[a], now, r.t_e, w);
        s[b] = test::fly(s[b], now, r.t_e, w);
        const Vec3 dv = r.thrown.dv;
        State payload = s[a];
        payload.tail<3>() += dv;
        // momentum at the throw: (M_a + m) v = M_a v_a' + m v_s
        State thrower_after = s[a];
        thrower_after.tail<3>() -= (m / bare[a]) * dv;
        const Vec3 p_before = (bare[a] + m) * s[a].tail<3>().eval();
        const Vec3 p_after = bare[a] * thrower_after.tail<3>() + m * payload.tail<3>();
        EXPECT_LE((p_before - p_after).norm(), 1e-12 * p_before.norm() + 1e-15);
        // the reported states at the throw agree with the integration
        EXPECT_LE(test::rel(r.thrower_after, thrower_after), 1e-9);
        s[a] = test::fly(thrower_after, r.t_e, r.t_m, w);
        payload = test::fly(payload, r.t_e, r.t_m, w);
        s[b] = test::fly(s[b], r.t_e, r.t_m, w);
        // the payload reaches the catcher
        EXPECT_LE((payload.head<3>() - s[b].head<3>()).norm(),
                  1e-9 * std::max(1.0, s[b].head<3>().norm()))
            << "exchange " << i + 1 << ": the payload misses the catcher";
        // momentum at the catch: M_b v_b + m v_s = (M_b + m) v_b'
        State caught = s[b];
        caught.tail<3>() = (bare[b] * s[b].tail<3>() + m * payload.tail<3>()) / (bare[b] + m);
        const Vec3 q_before = bare[b] * s[b].tail<3>() + m * payload.tail<3>();
        const Vec3 q_after = (bare[b] + m) * r.catcher_after.tail<3>();
        EXPECT_LE((q_before - q_after).norm(), 1e-9 * std::max(1.0, q_before.norm()));
        s[b] = caught;
        now = r.t_m;
        holder = b;
        // the orbit after the exchange, satellite 0 − satellite 1
        const Constants mine = constants_from_state(s[0], now, w) - constants_from_state(s[1], now, w);
        const double e = test::rel(st.after, mine);
        EXPECT_LE(e, 1e-9) << "exchange " << i + 1 << ": " << st.after.transpose() << " vs "
                           << mine.transpose();
        worst = std::max(worst, e);
        // each satellite's velocity change as reported
        EXPECT_LE((st.dv_from + (m / bare[a]) * dv).norm(), 1e-12 * std::max(1.0, dv.norm()));
        EXPECT_LE((st.dv_to - (q_before / (bare[b] + m) - r.catcher_before.tail<3>())).norm(),
                  1e-9 * std::max(1.0, dv.norm()));
    }
    EXPECT_EQ(f.holder, holder);
    return worst;
}

/// Checks the limits and the target of a sequence here, from its times and the orbit after it.
void expect_meets(const ExchangeProblem& p, const ReshapeCandidate& c, const ReshapeTarget& t,
                  const CampaignLimits& lim, double tol) {
    const Constants& C = c.flight.final;
    EXPECT_LE(std::abs(C[0]), tol);
    if (!t.phi) {
        EXPECT_LE(std::abs(std::hypot(C[1], C[2]) - t.A), tol);
    }
    if (!t.psi) {
        EXPECT_LE(std::abs(std::hypot(C[4], C[5]) - t.B), tol);
    }
    if (t.phi) {
        EXPECT_LE(std::abs(C[1] - t.A * std::cos(*t.phi)), tol);
        EXPECT_LE(std::abs(C[2] - t.A * std::sin(*t.phi)), tol);
    }
    double prev = p.epoch;
    for (std::size_t i = 0; i < c.times.size(); ++i) {
        const ExchangeTimes& e = c.times[i];
        EXPECT_GE(e.t_e, p.epoch - 1e-6);
        EXPECT_LE(e.t_m, p.epoch + lim.horizon + 1e-6);
        if (i > 0) {
            EXPECT_GE(e.t_e - prev, lim.min_gap - 1e-6) << "gap before exchange " << i + 1;
        }
        EXPECT_GE(e.t_m - e.t_e, lim.flight_lo - 1e-6);
        EXPECT_LE(e.t_m - e.t_e, lim.flight_hi + 1e-6);
        EXPECT_LE(c.flight.steps[i].result.thrown.dv.norm(), lim.max_throw_speed * (1 + 1e-9));
        prev = e.t_m;
    }
}

TEST(Campaign, NoExchangeLeavesTheOrbit) {
    const ExchangeProblem p = paper3();
    const CampaignFlight f = fly_campaign(p, {});
    ASSERT_TRUE(f.ok);
    EXPECT_TRUE(f.steps.empty());
    EXPECT_EQ(f.final, f.initial);
    EXPECT_EQ(f.holder, 0);
    // the paper's §3 formation: A = 100.7 m, B = 120.4 m, C1 = 76 m (printed to 3 digits)
    const Shape s = shape(f.initial);
    EXPECT_NEAR(s.A, 100.7, 0.05);
    EXPECT_NEAR(s.B, 120.4, 0.05);
    EXPECT_NEAR(f.initial[0], 76.0, 0.5);
}

TEST(Campaign, BackAndForthReplaysInOdeint) {
    // four exchanges, the payload going back and forth, on random problems
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> u(0.2, 1.0);
    int flown = 0;
    for (int n = 0; n < 200 && flown < 100; ++n) {
        const ExchangeProblem p = test::random_problem(rng);
        const double T = period(p.omega);
        std::vector<ExchangeTimes> ts;
        double t = p.epoch;
        for (int i = 0; i < 4; ++i) {
            const double te = t + 0.3 * T * u(rng), tm = te + 0.4 * T * u(rng);
            ts.push_back({te, tm});
            t = tm;
        }
        const CampaignFlight f = fly_campaign(p, ts);
        if (!f.ok) continue;
        ++flown;
        ASSERT_EQ(f.steps.size(), 4u);
        EXPECT_LE(replay(p, f), 1e-9) << test::describe(p);
        EXPECT_EQ(f.holder, 0); // four throws: back with the thrower
        double sum = 0.0;
        for (const auto& s : f.steps) sum += s.result.thrown.dv.norm();
        EXPECT_DOUBLE_EQ(f.total_dv, sum);
    }
    EXPECT_GE(flown, 100);
}

TEST(Campaign, RefusesTimesOutOfOrder) {
    const ExchangeProblem p = paper3();
    const std::vector<ExchangeTimes> back{{100, 50}};
    EXPECT_THROW((void)fly_campaign(p, back), std::invalid_argument);
    const std::vector<ExchangeTimes> overlap{{100, 500}, {400, 900}};
    EXPECT_THROW((void)fly_campaign(p, overlap), std::invalid_argument);
    const std::vector<ExchangeTimes> nan{{NAN, 500}};
    EXPECT_THROW((void)fly_campaign(p, nan), std::invalid_argument);
}

/// k random exchanges from the epoch: gaps up to 0.3 periods, flights up to 0.4 periods.
std::vector<ExchangeTimes> random_times(const ExchangeProblem& p, std::mt19937& rng, int k) {
    std::uniform_real_distribution<double> u(0.2, 1.0);
    const double T = period(p.omega);
    std::vector<ExchangeTimes> ts;
    double t = p.epoch;
    for (int i = 0; i < k; ++i) {
        const double te = t + 0.3 * T * u(rng), tm = te + 0.4 * T * u(rng);
        ts.push_back({te, tm});
        t = tm;
    }
    return ts;
}

TEST(Campaign, SensitivityEndsWhereTheFlightEnds) {
    // campaign_sensitivity's own flight against fly_campaign's, through exchange()
    std::mt19937 rng(test::seed);
    int flown = 0;
    for (int n = 0; n < 400 && flown < 200; ++n) {
        const ExchangeProblem p = test::random_problem(rng);
        const auto ts = random_times(p, rng, 1 + n % 4);
        const CampaignFlight f = fly_campaign(p, ts);
        const CampaignSensitivity s = campaign_sensitivity(p, ts, false);
        ASSERT_EQ(s.ok, f.ok) << test::describe(p) << " " << f.reason;
        if (!f.ok) continue;
        ++flown;
        EXPECT_FALSE(s.has_gradient);
        EXPECT_LE(test::rel(s.final, f.final), 1e-12) << test::describe(p);
        ASSERT_EQ(static_cast<std::size_t>(s.speeds.size()), ts.size());
        for (std::size_t i = 0; i < ts.size(); ++i)
            EXPECT_NEAR(s.speeds[static_cast<Eigen::Index>(i)], f.steps[i].result.thrown.dv.norm(),
                        1e-12 * f.steps[i].result.thrown.dv.norm())
                << test::describe(p) << " exchange " << i + 1;
    }
    EXPECT_GE(flown, 200);
}

TEST(Campaign, SensitivityAgainstCentralDifferences) {
    // every derivative in the event times against central differences of fly_campaign (the full
    // path through exchange()), step 2e-5 rad of the reference orbit: their truncation error is
    // about 5e-8 relative at worst here (1.2e-6 with a step of 1e-4 rad: as h²)
    std::mt19937 rng(test::seed + 1);
    int compared = 0;
    double worst = 0.0;
    for (int n = 0; n < 400 && compared < 200; ++n) {
        const ExchangeProblem p = test::random_problem(rng);
        const auto ts = random_times(p, rng, 1 + n % 4);
        const CampaignSensitivity s = campaign_sensitivity(p, ts);
        if (!s.ok) continue;
        ASSERT_TRUE(s.has_gradient);
        const auto k = static_cast<Eigen::Index>(ts.size());
        ASSERT_EQ(s.dfinal_dt.cols(), 2 * k);
        ASSERT_EQ(s.dspeeds_dt.rows(), k);
        ASSERT_EQ(s.dspeeds_dt.cols(), 2 * k);
        const double h = 2e-5 / p.omega;
        bool all_flown = true;
        Eigen::MatrixXd dc(6, 2 * k), dv(k, 2 * k);
        for (Eigen::Index j = 0; j < 2 * k; ++j) {
            std::vector<ExchangeTimes> up = ts, down = ts;
            const auto e = static_cast<std::size_t>(j / 2); // event j: t_e or t_m of exchange e
            double& tu = j % 2 == 0 ? up[e].t_e : up[e].t_m;
            double& td = j % 2 == 0 ? down[e].t_e : down[e].t_m;
            tu += h;
            td -= h;
            const CampaignFlight a = fly_campaign(p, up), b = fly_campaign(p, down);
            if (!a.ok || !b.ok) {
                all_flown = false;
                break;
            }
            dc.col(j) = (a.final - b.final) / (2 * h);
            for (Eigen::Index i = 0; i < k; ++i) {
                const auto& sa = a.steps[static_cast<std::size_t>(i)].result.thrown;
                const auto& sb = b.steps[static_cast<std::size_t>(i)].result.thrown;
                dv(i, j) = (sa.dv.norm() - sb.dv.norm()) / (2 * h);
            }
        }
        if (!all_flown) continue;
        ++compared;
        // relative to the largest derivative of the same quantity: a column of small values
        // next to large ones is only known to the large ones' rounding
        for (Eigen::Index j = 0; j < 2 * k; ++j) {
            const double e = (s.dfinal_dt.col(j) - dc.col(j)).norm() / std::max(dc.norm(), 1e-12);
            worst = std::max(worst, e);
            EXPECT_LE(e, 2e-7) << test::describe(p) << " event " << j << ": "
                               << s.dfinal_dt.col(j).transpose() << " vs " << dc.col(j).transpose();
        }
        for (Eigen::Index i = 0; i < k; ++i) {
            const double e =
                (s.dspeeds_dt.row(i) - dv.row(i)).norm() / std::max(dv.row(i).norm(), 1e-12);
            worst = std::max(worst, e);
            EXPECT_LE(e, 2e-7) << test::describe(p) << " speed " << i + 1 << ": "
                               << s.dspeeds_dt.row(i) << " vs " << dv.row(i);
        }
    }
    std::printf("%d campaigns against central differences: worst relative error %.3g\n", compared,
                worst);
    EXPECT_GE(compared, 200);
}

TEST(Campaign, SensitivityOfAFlightOfHalfAPeriod) {
    // in plane, a flight of half a period: sin u = 0, the throw keeps δẏ = 0 (throw.hpp), so
    // there is no derivative in closed form and none is given; the values still are
    ExchangeProblem p = paper3();
    p.thrower.state[1] = p.thrower.state[4] = 0.0;
    p.catcher.state[1] = p.catcher.state[4] = 0.0;
    const double T = period(p.omega);
    const std::vector<ExchangeTimes> ts{{p.epoch + 0.1 * T, p.epoch + 0.6 * T}};
    const CampaignFlight f = fly_campaign(p, ts);
    ASSERT_TRUE(f.ok) << f.reason;
    const CampaignSensitivity s = campaign_sensitivity(p, ts);
    ASSERT_TRUE(s.ok);
    EXPECT_FALSE(s.has_gradient);
    EXPECT_LE(test::rel(s.final, f.final), 1e-12);
}

TEST(Campaign, SensitivityRefusesWhatTheFlightRefuses) {
    // times backwards, overlapping, not finite: refused by both
    const ExchangeProblem p = paper3();
    const std::vector<std::vector<ExchangeTimes>> bad{
        {{100, 50}}, {{100, 500}, {400, 900}}, {{NAN, 500}}, {{100, 500}, {600, INFINITY}}};
    for (const auto& ts : bad) {
        EXPECT_THROW((void)fly_campaign(p, ts), std::invalid_argument);
        EXPECT_THROW((void)campaign_sensitivity(p, ts), std::invalid_argument);
    }
    // more exchanges than a reshape plans
    std::vector<ExchangeTimes> five;
    for (int i = 0; i < 5; ++i) five.push_back({100.0 + 1000 * i, 600.0 + 1000 * i});
    EXPECT_THROW((void)campaign_sensitivity(p, five), std::invalid_argument);
    // the problem is validated as exchange() does
    ExchangeProblem q = p;
    q.payload_mass = -1;
    EXPECT_THROW((void)campaign_sensitivity(q, bad[0]), ProblemError);
}

TEST(Campaign, TargetResiduals) {
    Constants c;
    c << 1, 3, 4, 0, 6, 8;
    const ReshapeTarget t{5, 10, {}, {}};
    const auto r = target_residuals(t, c);
    ASSERT_EQ(r.size(), 3u);
    EXPECT_DOUBLE_EQ(r[0], 1);
    EXPECT_NEAR(r[1], 0, 1e-15);
    EXPECT_NEAR(r[2], 0, 1e-15);
    const ReshapeTarget tp{5, 0, std::atan2(4.0, 3.0), {}};
    const auto rp = target_residuals(tp, c);
    ASSERT_EQ(rp.size(), 5u); // C1, C2, C3, C5, C6
    EXPECT_NEAR(rp[1], 0, 1e-14);
    EXPECT_NEAR(rp[2], 0, 1e-14);
    EXPECT_DOUBLE_EQ(rp[3], 6);
    EXPECT_DOUBLE_EQ(rp[4], 8);
}

TEST(Reshape, PaperThreeToOneHundredMetres) {
    // issue 14: A = 100.7, B = 120.4, C1 = 76 m taken to A = B = 100 m, no drift, in two
    // exchanges, "with about 1.5 m/s of total throw speed"
    const ExchangeProblem p = paper3();
    const CampaignLimits lim = paper_limits(p);
    const ReshapeTarget t{100, 100, {}, {}};
    const ReshapeResult r = reshape(p, t, lim);
    ASSERT_TRUE(r.found) << r.reason;
    ASSERT_EQ(r.best.times.size(), 2u);
    expect_meets(p, r.best, t, lim, 1e-6);
    EXPECT_LE(replay(p, r.best.flight), 1e-9);
    for (const auto& c : r.runner_ups) {
        expect_meets(p, c, t, lim, 1e-6);
        EXPECT_LE(replay(p, c.flight), 1e-9);
        EXPECT_GE(c.flight.total_dv, r.best.flight.total_dv);
    }
    std::printf("paper-3 reshape: total %.6f m/s; t_e1 %.3f t_m1 %.3f |dv1| %.6f; t_e2 %.3f t_m2 "
                "%.3f |dv2| %.6f; %zu starts, %zu evaluations, %zu runner-ups\n",
                r.best.flight.total_dv, r.best.times[0].t_e, r.best.times[0].t_m,
                r.best.flight.steps[0].result.thrown.dv.norm(), r.best.times[1].t_e,
                r.best.times[1].t_m, r.best.flight.steps[1].result.thrown.dv.norm(), r.starts,
                r.evaluations, r.runner_ups.size());
}

/// The phased target on paper-3: A = B = 100 m, φ = 30°, ψ = −45°.
const ReshapeTarget phased{100, 100, 30 * pi / 180, -45 * pi / 180};

/// paper_limits with min_gap 60 s (configs/campaign-reshape.json) over `periods` periods.
CampaignLimits phased_limits(const ExchangeProblem& p, double periods) {
    CampaignLimits lim = paper_limits(p);
    lim.min_gap = 60;
    lim.horizon = periods * period(p.omega);
    return lim;
}

ReshapeOptions exchanges(int k) {
    ReshapeOptions o;
    o.max_exchanges = k;
    return o;
}

TEST(Reshape, WithPhasesInThreeExchanges) {
    // A, B, both phases and no drift: five conditions, so two exchanges (four times) are not
    // tried and three are needed
    const ExchangeProblem p = paper3();
    const CampaignLimits lim = phased_limits(p, 2);
    const ReshapeResult r = reshape(p, phased, lim, exchanges(3));
    ASSERT_TRUE(r.found) << r.reason;
    ASSERT_EQ(r.best.times.size(), 3u);
    ASSERT_EQ(r.notes.size(), 2u);
    expect_meets(p, r.best, phased, lim, 1e-6);
    const Constants& C = r.best.flight.final;
    EXPECT_NEAR(C[4], 100 * std::sin(-45 * pi / 180), 1e-6);
    EXPECT_NEAR(C[5], 100 * std::cos(-45 * pi / 180), 1e-6);
    EXPECT_LE(replay(p, r.best.flight), 1e-9);
    EXPECT_EQ(r.best.flight.holder, 1); // three throws: the catcher holds the payload
    for (const auto& c : r.runner_ups) expect_meets(p, c, phased, lim, 1e-6);
}

TEST(Reshape, FlightWindowShorterThanTheHorizon) {
    // 20 periods of horizon, flights of at most one period, up to four exchanges: the grid's
    // starts must lie inside the flight window, not on its edge (a flight of exactly one
    // period is singular: every start there once stopped at once, and nothing was found)
    const ExchangeProblem p = paper3();
    const CampaignLimits lim = phased_limits(p, 20);
    const ReshapeResult r = reshape(p, phased, lim, exchanges(4));
    ASSERT_TRUE(r.found) << r.reason;
    expect_meets(p, r.best, phased, lim, 1e-6);
    EXPECT_LE(replay(p, r.best.flight), 1e-9);
    EXPECT_GT(r.evaluations, 20 * r.local_solves); // the solves ran
}

TEST(Reshape, AlreadyThereNeedsNoExchange) {
    // the paper's thrower with its drift removed by hand: with the catcher at rest at the
    // origin, C1 = 0 is ẋ + 2ωz = 0 (eq. 1: ẋ + 2ωz is constant, and the mean of ẋ is −3 times it)
    ExchangeProblem q = test::paper3();
    q.thrower.state[3] = -2 * q.omega * q.thrower.state[2];
    const Shape s = shape(thrower_constants(q) - catcher_constants(q));
    ASSERT_NEAR((thrower_constants(q) - catcher_constants(q))[0], 0.0, 1e-12);
    const ReshapeResult r = reshape(q, ReshapeTarget{s.A, s.B, {}, {}}, paper_limits(q));
    ASSERT_TRUE(r.found);
    EXPECT_TRUE(r.best.times.empty());
    EXPECT_EQ(r.best.flight.total_dv, 0.0);
}

// ---- brute force, written here: its own physics (solve_throw, CW propagation and the momentum
// bookkeeping of this file) and its own search (absolute times on a grid, the best polished)

struct Eval {
    bool ok = false;
    double total = 0.0;
    Constants rel = Constants::Zero();
    std::vector<double> speeds;
};

Eval evaluate(const ExchangeProblem& p, const std::vector<double>& t) {
    const double w = p.omega, m = p.payload_mass;
    const double bare[2] = {p.thrower.mass, p.catcher.mass};
    State s[2] = {p.thrower.state, p.catcher.state};
    double now = p.epoch;
    int a = 0;
    Eval e;
    for (std::size_t i = 0; i + 1 < t.size(); i += 2) {
        const int b = 1 - a;
        s[a] = propagate(s[a], t[i] - now, w);
        s[b] = propagate(s[b], t[i] - now, w);
        const ThrowSolution th = solve_throw(s[a], s[b], t[i + 1] - t[i], w);
        if (th.status != ThrowStatus::ok) return e;
        State pay = s[a];
        pay.tail<3>() = th.payload_velocity;
        s[a].tail<3>() -= (m / bare[a]) * th.dv;
        s[a] = propagate(s[a], t[i + 1] - t[i], w);
        s[b] = propagate(s[b], t[i + 1] - t[i], w);
        pay = propagate(pay, t[i + 1] - t[i], w);
        s[b].tail<3>() = (bare[b] * s[b].tail<3>() + m * pay.tail<3>()) / (bare[b] + m);
        now = t[i + 1];
        e.total += th.dv.norm();
        e.speeds.push_back(th.dv.norm());
        a = b;
    }
    e.ok = true;
    e.rel = constants_from_state(s[0], now, w) - constants_from_state(s[1], now, w);
    return e;
}

std::vector<double> conditions(const Constants& c, const ReshapeTarget& t) {
    return {c[0], std::hypot(c[1], c[2]) - t.A, std::hypot(c[4], c[5]) - t.B};
}

/// min Σ|δv| over y = ω (t − epoch) (four absolute times), the target as equalities, the order,
/// gaps, flights and horizon as linear inequalities; central differences.
class Brute final : public NlpProblem {
  public:
    Brute(const ExchangeProblem& p, const ReshapeTarget& t, const CampaignLimits& l) : p_(p), t_(t), l_(l) {}
    std::size_t dim() const override { return 4; }
    NlpBounds bounds() const override {
        const double h = p_.omega * l_.horizon;
        return {{0, 0, 0, 0}, {h, h, h, h}};
    }
    std::size_t n_eq() const override { return 3; }
    std::size_t n_ineq() const override { return 5; }
    std::vector<double> tolerances() const override {
        return {1e-8, 1e-8, 1e-8, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9};
    }
    std::vector<double> times(const double* y) const {
        std::vector<double> t(4);
        for (int i = 0; i < 4; ++i) t[i] = p_.epoch + y[i] / p_.omega;
        return t;
    }
    void values(const double* y, double& f, std::vector<double>& eq, std::vector<double>& in) const {
        const double w = p_.omega;
        const Eval e = evaluate(p_, times(y));
        f = e.ok ? e.total : 1e3;
        eq = e.ok ? conditions(e.rel, t_) : std::vector<double>(3, 1e3);
        const double lo = std::max(w * l_.flight_lo, 1e-6), hi = w * l_.flight_hi;
        in = {lo - (y[1] - y[0]), (y[1] - y[0]) - hi, lo - (y[3] - y[2]), (y[3] - y[2]) - hi,
              w * l_.min_gap - (y[2] - y[1])};
    }
    Fitness fitness(const double* y, bool grad) const override {
        Fitness fit;
        values(y, fit.f, fit.eq, fit.ineq);
        if (!grad) return fit;
        fit.grad_f.assign(4, 0.0);
        fit.grad_eq.assign(12, 0.0);
        fit.grad_ineq.assign(20, 0.0);
        const double h = 1e-6;
        for (int j = 0; j < 4; ++j) {
            std::vector<double> a(y, y + 4), b(y, y + 4);
            a[j] += h;
            b[j] -= h;
            double fa, fb;
            std::vector<double> ea, eb, ia, ib;
            values(a.data(), fa, ea, ia);
            values(b.data(), fb, eb, ib);
            fit.grad_f[j] = (fa - fb) / (2 * h);
            for (int i = 0; i < 3; ++i) fit.grad_eq[i * 4 + j] = (ea[i] - eb[i]) / (2 * h);
            for (int i = 0; i < 5; ++i) fit.grad_ineq[i * 4 + j] = (ia[i] - ib[i]) / (2 * h);
        }
        return fit;
    }

  private:
    const ExchangeProblem& p_;
    const ReshapeTarget& t_;
    const CampaignLimits& l_;
};

/// The cheapest two-exchange sequence the brute force finds meeting the target to 1e-6 m and
/// the limits, or +∞: every ordered 4-tuple of a 16-point grid of [epoch, epoch + horizon] (ends included) that
/// keeps the flights and the gap, ranked by Σ|δv| + ω Σ|condition| (m/s), the best 60 polished.
double brute_force(const ExchangeProblem& p, const ReshapeTarget& t, const CampaignLimits& l) {
    const int n = 16;
    const double w = p.omega, h = w * l.horizon;
    struct Pt {
        double merit;
        std::array<double, 4> y;
    };
    std::vector<Pt> pts;
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j)
            for (int k = j; k < n; ++k)
                for (int q = k + 1; q < n; ++q) {
                    const std::array<double, 4> y{h * i / (n - 1), h * j / (n - 1),
                                                  h * k / (n - 1), h * q / (n - 1)};
                    if (y[2] - y[1] < w * l.min_gap || y[2] >= y[3]) continue;
                    if (y[1] - y[0] > w * l.flight_hi || y[3] - y[2] > w * l.flight_hi) continue;
                    if (y[1] - y[0] < w * l.flight_lo || y[3] - y[2] < w * l.flight_lo) continue;
                    std::vector<double> ts(4);
                    for (int r = 0; r < 4; ++r) ts[r] = p.epoch + y[r] / w;
                    const Eval e = evaluate(p, ts);
                    if (!e.ok) continue;
                    double merit = e.total;
                    for (double c : conditions(e.rel, t)) merit += w * std::abs(c);
                    pts.push_back({merit, y});
                }
    std::sort(pts.begin(), pts.end(), [](const Pt& a, const Pt& b) { return a.merit < b.merit; });
    const Brute prog(p, t, l);
    double best = INFINITY;
    for (std::size_t s = 0; s < pts.size() && s < 60; ++s) {
        const NlpResult r = solve_local(prog, {pts[s].y.begin(), pts[s].y.end()});
        const std::vector<double> ts = prog.times(r.x.data());
        const Eval e = evaluate(p, ts);
        if (!e.ok) continue;
        bool ok = true;
        for (double c : conditions(e.rel, t)) ok = ok && std::abs(c) <= 1e-6;
        const double f1 = ts[1] - ts[0], f2 = ts[3] - ts[2];
        ok = ok && ts[0] >= p.epoch - 1e-6 && ts[3] <= p.epoch + l.horizon + 1e-6 &&
             ts[2] - ts[1] >= l.min_gap - 1e-6 && f1 >= l.flight_lo - 1e-6 &&
             f1 <= l.flight_hi + 1e-6 && f2 >= l.flight_lo - 1e-6 && f2 <= l.flight_hi + 1e-6;
        if (ok) best = std::min(best, e.total);
    }
    return best;
}

TEST(Reshape, PaperThreeAgainstTheIssueAndTheBruteForce) {
    // the issue: "reachable with about 1.5 m/s of total throw speed"; and no cheaper sequence
    // than the brute force's
    const ExchangeProblem p = paper3();
    CampaignLimits l = paper_limits(p);
    l.min_gap = 60; // configs/campaign-reshape.json
    const ReshapeTarget t{100, 100, {}, {}};
    const ReshapeResult r = reshape(p, t, l);
    ASSERT_TRUE(r.found) << r.reason;
    EXPECT_NEAR(r.best.flight.total_dv, 1.5, 0.05);
    const double bf = brute_force(p, t, l);
    ASSERT_TRUE(std::isfinite(bf));
    EXPECT_LE(r.best.flight.total_dv, bf * (1 + 1e-6));
    std::printf("paper-3, min_gap 60 s: reshape %.9f m/s, brute force %.9f m/s\n",
                r.best.flight.total_dv, bf);
}

TEST(Reshape, NeverWorseThanBruteForce) {
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int compared = 0, tried = 0;
    double best_gain = -INFINITY, worst_gain = INFINITY;
    for (; tried < 200 && compared < 30; ++tried) {
        ExchangeProblem p;
        p.omega = 0.0011;
        p.thrower.mass = 10 + 30 * u(rng);
        p.catcher.mass = 10 + 30 * u(rng);
        p.payload_mass = 0.5 + 2.5 * u(rng);
        for (int i = 0; i < 3; ++i) {
            p.thrower.state[i] = 300 * (2 * u(rng) - 1);
            p.thrower.state[i + 3] = 0.3 * (2 * u(rng) - 1);
        }
        const Shape s0 = shape(thrower_constants(p) - catcher_constants(p));
        const ReshapeTarget t{s0.A * (0.7 + 0.6 * u(rng)), s0.B * (0.7 + 0.6 * u(rng)), {}, {}};
        CampaignLimits l = paper_limits(p);
        l.min_gap = 600 * u(rng);
        if (u(rng) < 0.3) l.flight_lo = 300 * u(rng);
        const double bf = brute_force(p, t, l);
        if (!std::isfinite(bf)) continue;
        ++compared;
        const ReshapeResult r = reshape(p, t, l);
        ASSERT_TRUE(r.found) << "brute force found " << bf << " m/s; " << r.reason << "\n"
                             << test::describe(p) << " A=" << t.A << " B=" << t.B
                             << " gap=" << l.min_gap << " lo=" << l.flight_lo;
        EXPECT_LE(r.best.flight.total_dv, bf * (1 + 1e-6))
            << test::describe(p) << " A=" << t.A << " B=" << t.B << " gap=" << l.min_gap
            << " lo=" << l.flight_lo;
        expect_meets(p, r.best, t, l, 1e-6);
        EXPECT_LE(replay(p, r.best.flight), 1e-9);
        for (const auto& c : r.runner_ups) expect_meets(p, c, t, l, 1e-6);
        const double gain = (bf - r.best.flight.total_dv) / bf;
        best_gain = std::max(best_gain, gain);
        worst_gain = std::min(worst_gain, gain);
    }
    // how the two compare: equal within 1e-6 where both found the same optimum
    std::printf("%d scenarios compared with the brute force (%d tried); (brute - reshape) / brute "
                "in [%.3g, %.3g]\n", compared, tried, worst_gain, best_gain);
    EXPECT_GE(compared, 30);
}

} // namespace
