// massx error-budget: how precise the throw must be (paper §4).
#include "internal.hpp"

#include <fmt/format.h>

#include <chrono>
#include <limits>

namespace massx {

namespace commands {

void declare_error_budget(CLI::App& app, ErrorBudgetOptions& o, unsigned threads_default) {
    auto* c = add_command(app, "error-budget", "How precise the throw must be (paper 4)");
    add_common(*c, o.common,
               "Scenario file (JSON); its errors block sets R and the Monte Carlo");
    add_time(*c, "--te", o.te, "Planned throw time, absolute [s]");
    auto* tm = add_time(*c, "--tm", o.tm, "Planned catch time, absolute [s]");
    c->add_option("--plan", o.plan,
                  "Plan the throw first: drift-stop (first root at t_e), closest, min-dv or "
                  "min-time (optimize over the search window)")
        ->check(plan_rule().validator())
        ->excludes(tm);
    c->add_option_function<std::uint64_t>(
         "--samples", [&o](const std::uint64_t& v) { o.samples = v; },
         "Monte Carlo samples (default: errors.samples)")
        ->transform(integral_number())
        ->check(samples_rule().validator());
    c->add_option_function<std::uint64_t>("--seed", [&o](const std::uint64_t& v) { o.seed = v; },
                                          "Monte Carlo seed (default: errors.seed)")
        ->transform(integral_number());
    o.threads = threads_default;
    c->add_option("--threads", o.threads,
                  "Monte Carlo threads (default: all cores); results do not depend on it")
        ->transform(integral_number())
        ->check(threads_rule().validator());
}

} // namespace commands

Outcome run_error_budget(const ErrorBudgetOptions& o, const Scenario& sc_in) {
    Scenario sc = sc_in;
    if (o.samples) sc.errors.samples = *o.samples;
    if (o.seed) sc.errors.seed = *o.seed;
    if (sc.throw_spec.dv && o.plan.empty())
        throw InputError(sc.source + ": /throw/dv: error-budget budgets the throw aimed at the catcher between "
                                     "t_e and t_m, not a given one; remove throw.dv, or fly it with truth or "
                                     "exchange");
    const commands::PlannedTimes pt = commands::plan_times(sc, o.plan, o.te, o.tm);
    if (!pt.answered) return commands::unanswered(sc, pt.reason);
    const ThrowTimes t = pt.times;
    const std::string& source = pt.source;
    const ExchangeResult& ex = pt.exchange;
    Outcome out;
    ErrorBudget b = error_budget(sc.problem, t.t_e, t.t_m, sc.errors.capture_radius);
    out.warnings = exchange_warnings(sc, ex);
    if (sc.has_errors || o.samples) {
        MonteCarloProgress progress;
        if (o.common.progress) // at a terminal, once a run has taken half a second
            progress = [start = std::chrono::steady_clock::now(),
                        last = std::chrono::steady_clock::time_point{}](std::uint64_t done, std::uint64_t total) mutable {
                const auto now = std::chrono::steady_clock::now();
                if (now - start < std::chrono::milliseconds(500) || (done < total && now - last < std::chrono::milliseconds(200)))
                    return;
                last = now;
                fmt::print(stderr, "\rmassx error-budget: Monte Carlo, {} of {} samples   ", done, total);
                if (done == total) fmt::print(stderr, "\n");
            };
        b.monte_carlo = monte_carlo(sc.problem, t.t_e, t.t_m, sc.errors, o.threads, progress);
        if (!has_error_source(sc.errors)) out.warnings.push_back(no_error_source_warning(sc.errors.samples));
    }
    const ErrorBudgetReport rep = error_budget_report(sc, std::move(b), source, out.warnings);
    commands::render_into(out, o.common.format(), [&](Format f, nlohmann::ordered_json* j) {
        return render_error_budget(sc, rep, f, j);
    });
    return out;
}


void check(const ErrorBudgetOptions& o) {
    commands::check_common(o.common);
    commands::check_time("--te", o.te);
    commands::check_time("--tm", o.tm);
    if (!o.plan.empty()) commands::refuse("--plan", commands::plan_rule().message(o.plan));
    if (!o.plan.empty() && o.tm) throw InputError("--plan excludes --tm");
    if (o.samples)
        commands::refuse("--samples", commands::samples_rule().message(*o.samples, commands::shown(*o.samples)));
    commands::refuse("--threads", commands::threads_rule().message(o.threads, commands::shown(o.threads)));
}

namespace {
constexpr SweepColumn error_budget_columns[] = {
    {"t_e", "/plan/t_e"}, {"t_m", "/plan/t_m"},
    {"timing_max_error_linear", "/timing/max_error_linear"},
    {"velocity_worst_direction_bound", "/velocity/worst_direction_bound"},
    {"offcenter_max_drift_per_rev", "/offcenter/max_drift_per_rev"},
    {"capture_probability", "/monte_carlo/capture_probability"}};
} // namespace

const Command error_budget_command{
    "error-budget", true, commands::setup_of<ErrorBudgetOptions, commands::declare_error_budget>,
    commands::run_of<ErrorBudgetOptions, run_error_budget>, error_budget_columns};

} // namespace massx
