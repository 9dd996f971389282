// Benchmarks of the library on the paper's scenarios (scripts/bench.sh runs them with
// repetitions and reports medians; docs/performance.md records the figures).

#include "massx/campaign.hpp"
#include "massx/commands.hpp"
#include "massx/keep.hpp"
#include "massx/scenario.hpp"
#include "massx/drift_stop.hpp"
#include "massx/error_budget.hpp"
#include "massx/optimize.hpp"
#include "massx/truth.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <stdexcept>
#include <string>

using namespace massx;

namespace {

ExchangeProblem paper(double z0, double vx0) {
    ExchangeProblem p;
    p.omega = 0.0011;
    p.thrower.mass = 20;
    p.catcher.mass = 20;
    p.payload_mass = 1;
    p.thrower.state << 242, 67, z0, vx0, 0.11, 0.11;
    return p;
}

const ExchangeProblem p3 = paper(140, -0.2244);
const ExchangeProblem p21 = paper(62, -0.1254);

void run_optimize(benchmark::State& state, Objective o, double flight_lo) {
    SearchWindow w = default_window(p3);
    w.flight_lo = flight_lo;
    std::size_t evaluations = 0, throws = 0;
    for (auto _ : state) {
        OptimizeResult r = optimize(p3, o, w);
        evaluations = r.evaluations;
        throws = r.throw_evaluations;
        benchmark::DoNotOptimize(r);
    }
    // residual and exchange evaluations of one search (issue 16 reports them before and after),
    // and of those the full throws
    state.counters["evaluations"] = static_cast<double>(evaluations);
    state.counters["throws"] = static_cast<double>(throws);
}

/// configs/campaign-reshape.json: paper-3 to A = B = 100 m, no drift, two exchanges (issue 14).
void BM_campaign_reshape_two_exchanges(benchmark::State& state) {
    CampaignLimits lim;
    lim.min_gap = 60;
    lim.flight_hi = period(p3.omega);
    lim.horizon = 2 * period(p3.omega);
    std::size_t evaluations = 0;
    for (auto _ : state) {
        ReshapeResult r = reshape(p3, ReshapeTarget{100, 100, {}, {}}, lim);
        if (!r.found) throw std::runtime_error("reshape: not found");
        evaluations = r.evaluations;
        benchmark::DoNotOptimize(r);
    }
    state.counters["evaluations"] = static_cast<double>(evaluations);
}

void BM_optimize_closest(benchmark::State& s) { run_optimize(s, Objective::closest, 0.0); }
void BM_optimize_min_dv(benchmark::State& s) { run_optimize(s, Objective::min_dv, 0.0); }
void BM_optimize_min_time_100s(benchmark::State& s) { run_optimize(s, Objective::min_time, 100.0); }

void BM_solve_drift_stop_3_roots(benchmark::State& state) {
    for (auto _ : state) {
        DriftStopResult r = solve_drift_stop(p21, 0.0, 3);
        benchmark::DoNotOptimize(r);
    }
}

void BM_exchange(benchmark::State& state) {
    for (auto _ : state) {
        ExchangeResult r = exchange(p3, 1806.0, 2424.0);
        benchmark::DoNotOptimize(r);
    }
}

void BM_monte_carlo_1_thread(benchmark::State& state) {
    ErrorModel m;
    m.throw_time_sigma = 0.5;
    m.velocity_covariance = 4e-10 * Mat3::Identity();
    m.release_position_sigma = Vec3(0.05, 0.05, 0.05);
    m.samples = 1000000;
    for (auto _ : state) {
        MonteCarloResult r = monte_carlo(p21, 0.0, 8070.199152320978, m, 1);
        benchmark::DoNotOptimize(r);
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * m.samples));
}

// Issue 12: the §2.1 first root flown in two-body + J2 gravity (the ISS-like orbit of
// configs/paper-2.1-iss.json), with its 10-revolution drift; and its re-targeting.
TruthModel iss_truth(bool extended = false) {
    TruthModel m;
    m.extended = extended;
    m.reference.radius = std::cbrt(mu_earth / (0.0011 * 0.0011));
    m.reference.inclination = 51.6 * pi / 180.0;
    m.reference.raan = 0.0;
    m.reference.arg_latitude = 0.0;
    m.j2 = true;
    m.rtol = 1e-12;
    return m;
}

const ExchangeResult& root21() {
    static const ExchangeResult r = [] {
        const DriftStopResult d = solve_drift_stop(p21, 0.0, 1);
        if (d.solutions.empty() || !d.solutions.front().ok())
            throw std::runtime_error("bench: paper 2.1 has no first drift-stop root");
        return d.solutions.front();
    }();
    return r;
}

void run_fly_plan(benchmark::State& state, int revs, bool extended = false) {
    const TruthModel m = iss_truth(extended);
    const ExchangeResult& r = root21();
    for (auto _ : state) {
        TruthFlight f = fly_plan(m, p21, 0.0, r.t_m, r.thrown.dv, revs);
        benchmark::DoNotOptimize(f);
    }
}

void BM_truth_fly_plan_10_revs(benchmark::State& s) { run_fly_plan(s, 10); }
void BM_truth_fly_plan_no_drift(benchmark::State& s) { run_fly_plan(s, 0); }
// the same in extended precision (TruthModel::extended: long double states)
void BM_truth_fly_plan_10_revs_extended(benchmark::State& s) { run_fly_plan(s, 10, true); }

/// fly of one body (the thrower at the epoch) over 10 revolutions, double or long double.
void run_fly_one(benchmark::State& state, bool extended) {
    const TruthModel m = iss_truth(extended);
    const Inertial x0 = cw_to_inertial(m.reference, 0.0, p21.thrower.state);
    const double T = period(m.reference.omega());
    for (auto _ : state) {
        std::vector<Inertial> x = fly(m, {x0}, 0.0, 10 * T);
        benchmark::DoNotOptimize(x);
    }
}
void BM_truth_fly_one_body_10_revs(benchmark::State& s) { run_fly_one(s, false); }
void BM_truth_fly_one_body_10_revs_extended(benchmark::State& s) { run_fly_one(s, true); }

void BM_truth_retarget(benchmark::State& state) {
    const TruthModel m = iss_truth();
    const ExchangeResult& r = root21();
    for (auto _ : state) {
        Retarget t = retarget(m, p21, 0.0, r.t_m, r.thrown.dv, 10);
        benchmark::DoNotOptimize(t);
    }
}

/// configs/campaign-keep.json: 30 days at 500 km in two-body + J2 + drag, the box held by
/// exchanges planned in CW and retargeted in truth (issue 14, the goal keep).
void BM_campaign_keep_30_days(benchmark::State& state) {
    const Scenario sc = load_scenario(std::string(MASSX_SOURCE_DIR) + "/configs/campaign-keep.json");
    const TruthModel m = truth_model(sc);
    std::size_t exchanges = 0;
    for (auto _ : state) {
        KeepResult r = keep(m, sc.problem, *sc.campaign->keep);
        if (!r.held) throw std::runtime_error("keep: not held");
        exchanges = r.exchanges.size();
        benchmark::DoNotOptimize(r);
    }
    state.counters["exchanges"] = static_cast<double>(exchanges);
}

} // namespace

BENCHMARK(BM_optimize_closest)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_optimize_min_dv)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_optimize_min_time_100s)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_solve_drift_stop_3_roots)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_exchange)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_monte_carlo_1_thread)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_truth_fly_plan_10_revs)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_truth_fly_plan_no_drift)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_truth_fly_plan_10_revs_extended)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_truth_fly_one_body_10_revs)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_truth_fly_one_body_10_revs_extended)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_truth_retarget)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_campaign_reshape_two_exchanges)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_campaign_keep_30_days)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
