// Benchmarks of the library on the paper's scenarios (scripts/bench.sh runs them with
// repetitions and reports medians; docs/performance.md records the figures).

#include "massx/drift_stop.hpp"
#include "massx/error_budget.hpp"
#include "massx/optimize.hpp"

#include <benchmark/benchmark.h>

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
    for (auto _ : state) {
        OptimizeResult r = optimize(p3, o, w);
        benchmark::DoNotOptimize(r);
    }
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

} // namespace

BENCHMARK(BM_optimize_closest)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_optimize_min_dv)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_optimize_min_time_100s)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_solve_drift_stop_3_roots)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_exchange)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_monte_carlo_1_thread)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
