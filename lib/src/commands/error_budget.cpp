// massx error-budget: how precise the throw must be (paper §4).
#include "internal.hpp"

#include <fmt/format.h>

#include <limits>

namespace massx {

namespace commands {

void setup_error_budget(CLI::App& app, ErrorBudgetOptions& o, unsigned threads_default) {
    auto* c = app.add_subcommand("error-budget", "How precise the throw must be (paper 4)");
    add_common(*c, o.common,
               "Scenario file (JSON); its errors block sets R and the Monte Carlo");
    add_time(*c, "--te", o.te, "Planned throw time, absolute [s]");
    auto* tm = add_time(*c, "--tm", o.tm, "Planned catch time, absolute [s]");
    c->add_option("--plan", o.plan,
                  "Plan the throw first: drift-stop (first root at t_e), closest, min-dv or "
                  "min-time (optimize over the search window)")
        ->check(CLI::IsMember({"drift-stop", "closest", "min-dv", "min-time"}))
        ->excludes(tm);
    c->add_option_function<std::uint64_t>(
         "--samples", [&o](const std::uint64_t& v) { o.samples = v; },
         "Monte Carlo samples (default: errors.samples)")
        ->check(CLI::Range(std::uint64_t{1}, monte_carlo_max_samples));
    c->add_option_function<std::uint64_t>("--seed", [&o](const std::uint64_t& v) { o.seed = v; },
                                          "Monte Carlo seed (default: errors.seed)");
    o.threads = threads_default;
    c->add_option("--threads", o.threads,
                  "Monte Carlo threads (default: all cores); results do not depend on it")
        ->check(CLI::Range(1u, 64u));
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
        b.monte_carlo = monte_carlo(sc.problem, t.t_e, t.t_m, sc.errors, o.threads);
        if (!has_error_source(sc.errors)) out.warnings.push_back(no_error_source_warning(sc.errors.samples));
    }
    const ErrorBudgetReport rep = error_budget_report(sc, std::move(b), source, out.warnings);
    commands::render_into(out, o.common.format(), [&](Format f, nlohmann::ordered_json* j) {
        return render_error_budget(sc, rep, f, j);
    });
    return out;
}

} // namespace massx
