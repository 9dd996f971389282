// One CW exchange (issue 24): the optimiser's ThrowEvaluator (through evaluate()) and the
// campaign's sensitivity (campaign_sensitivity) compute the exchange of exchange() again, each
// in its own order of operations, for speed. Here they are compared with exchange() bit for bit
// where they do the same operations, on the paper's problems and seeded random ones at seeded
// random times: the throw δv (and so |δv|², |δv| and their time derivatives) and the orbit
// after (the relative constants by linearity, relative_constants, which is what the optimiser
// evaluates; the campaign's constants from the states after the catch).

#include "massx/campaign.hpp"
#include "massx/exchange.hpp"
#include "massx/optimize.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <random>
#include <vector>

using namespace massx;

namespace {

struct Case {
    ExchangeProblem p;
    double t_e, t_m;
};

/// The paper's problems and random ones, each at random throw and flight times within two
/// periods; t_m − t_e is the flight time exactly (as the search forms it from t_e and τ, the
/// catch is t_e + τ and exchange() sees τ again as t_m − t_e, which can differ in the last bit).
std::vector<Case> cases() {
    std::mt19937 rng(test::seed);
    std::vector<ExchangeProblem> ps{test::paper21(), test::paper3()};
    for (int i = 0; i < 12; ++i) ps.push_back(test::random_problem(rng, i % 3 == 0));
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::vector<Case> out;
    for (const ExchangeProblem& p : ps) {
        const double T = period(p.omega);
        for (int k = 0; k < 25; ++k) {
            const double t_e = p.epoch + 2.0 * T * uni(rng);
            const double t_m = t_e + T * (0.02 + 1.5 * uni(rng));
            out.push_back({p, t_e, t_m});
        }
    }
    return out;
}

TEST(ExchangeEquality, TheOptimizersThrowIsTheExchangeBitForBit) {
    int compared = 0;
    for (const Case& c : cases()) {
        const ExchangeProblem& p = c.p;
        const ExchangeResult e = exchange(p, c.t_e, c.t_m);
        const double tau = c.t_m - c.t_e;
        for (const Objective o : {Objective::closest, Objective::min_dv, Objective::min_time}) {
            const ThrowEvaluation ev = evaluate(p, o, c.t_e, tau);
            ASSERT_EQ(ev.ok, e.ok()) << test::describe(p) << " t_e=" << c.t_e;
            if (!e.ok()) continue;
            ++compared;
            const Vec3& dv = e.thrown.dv;
            EXPECT_EQ(ev.speed2, dv.squaredNorm()) << test::describe(p) << " t_e=" << c.t_e;
            EXPECT_EQ(ev.d_speed2[0], 2.0 * dv.dot(e.thrown.ddv_dte + e.thrown.ddv_dtm));
            EXPECT_EQ(ev.d_speed2[1], 2.0 * dv.dot(e.thrown.ddv_dtm));
            // the orbit after, by linearity in δv (exchange.hpp, relative_constants)
            const Constants after = relative_constants(p, c.t_e, dv);
            EXPECT_EQ(ev.c1bar, after[0]) << test::describe(p) << " t_e=" << c.t_e;
            // ... which is the exchange's own orbit after (from its states after) to roundoff
            EXPECT_NEAR(ev.c1bar, e.relative[0], 1e-12 * length_scale(p));
            switch (o) {
            case Objective::closest: {
                const Shape s0 = shape(thrower_constants(p) - catcher_constants(p));
                const double a = std::hypot(after[1], after[2]), b = std::hypot(after[4], after[5]);
                EXPECT_EQ(ev.value, (a - s0.A) * (a - s0.A) + (b - s0.B) * (b - s0.B));
                break;
            }
            case Objective::min_dv: EXPECT_EQ(ev.value, dv.squaredNorm()); break;
            case Objective::min_time: EXPECT_EQ(ev.value, tau); break;
            }
        }
    }
    EXPECT_GT(compared, 600);
}

// The campaign's exchange: the throw bit for bit. Its orbit after differs from exchange()'s
// in the last bits in about half the cases (3e-13 L at most here), and only because it carries
// the catcher to the catch in two legs, epoch → t_e → t_m (it needs the states at each event
// for its chain rule), where exchange() goes epoch → t_m in one: with the catcher carried the
// same way, the orbit after is exchange()'s, bit for bit. (Carrying it in one leg in the
// campaign would change reshape's answers in the last bits, and so its printed outputs.)
TEST(ExchangeEquality, TheCampaignsExchangeIsTheExchangeBitForBit) {
    int compared = 0, same_one_leg = 0;
    for (const Case& c : cases()) {
        const ExchangeProblem& p = c.p;
        const ExchangeResult e = exchange(p, c.t_e, c.t_m);
        const std::array<ExchangeTimes, 1> times{{{c.t_e, c.t_m}}};
        for (const bool gradient : {false, true}) {
            const CampaignSensitivity s = campaign_sensitivity(p, times, gradient);
            ASSERT_EQ(s.ok, e.ok()) << test::describe(p) << " t_e=" << c.t_e;
            if (!e.ok()) continue;
            ++compared;
            EXPECT_EQ(s.speeds[0], e.thrown.dv.norm()) << test::describe(p) << " t_e=" << c.t_e;
            const double tau = c.t_m - c.t_e, w = p.omega;
            const State thrower_at_catch = propagate(e.thrower_after, tau, w);
            // exchange()'s orbit after (its states after, the thrower's carried to the catch)
            const Constants one_leg =
                constants_from_state(State(thrower_at_catch - e.catcher_after), c.t_m, w);
            EXPECT_LE((s.final - one_leg).cwiseAbs().maxCoeff(), 1e-12 * length_scale(p));
            same_one_leg += s.final == one_leg ? 1 : 0;
            // ... with the catcher carried epoch → t_e → t_m: bit for bit
            State catcher_after = propagate(catcher_state(p, c.t_e), tau, w);
            const double mc = p.catcher.mass, m = p.payload_mass;
            catcher_after.tail<3>() =
                (mc * catcher_after.tail<3>() + m * e.payload_arrival.tail<3>()) / (mc + m);
            const Constants two_legs =
                constants_from_state(State(thrower_at_catch - catcher_after), c.t_m, w);
            for (int i = 0; i < 6; ++i)
                EXPECT_EQ(s.final[i], two_legs[i]) << i << " " << test::describe(p) << " t_e=" << c.t_e;
        }
    }
    EXPECT_GT(compared, 400);
    std::printf("the campaign's orbit after is exchange()'s bit for bit in %d of %d cases\n",
                same_one_leg, compared);
}

} // namespace
