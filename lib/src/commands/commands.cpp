#include "internal.hpp"

#include <fmt/format.h>

#include <cmath>

namespace massx {

const CLI::Validator& finite_number() {
    static const CLI::Validator v(
        [](std::string& s) -> std::string {
            double x = 0.0;
            if (!CLI::detail::lexical_cast(s, x)) return "not a number: " + s;
            if (!std::isfinite(x)) return "must be a finite number, got " + s;
            return {};
        },
        "FINITE");
    return v;
}

const CLI::Validator& positive_number() {
    static const CLI::Validator v(
        [](std::string& s) -> std::string {
            double x = 0.0;
            if (!CLI::detail::lexical_cast(s, x) || !std::isfinite(x) || !(x > 0.0))
                return "must be a positive finite number, got " + s;
            return {};
        },
        "POSITIVE");
    return v;
}

const CommonOptions& CommandOptions::common() const {
    if (name == "propagate") return propagate.common;
    if (name == "exchange") return exchange.common;
    if (name == "solve-drift-stop") return drift_stop.common;
    if (name == "optimize") return optimize.common;
    if (name == "truth") return truth.common;
    if (name == "campaign") return campaign.common;
    return error_budget.common;
}

const std::vector<std::string>& command_names() {
    static const std::vector<std::string> names{"propagate", "exchange", "solve-drift-stop",
                                                "optimize", "error-budget", "truth",
                                                "campaign"};
    return names;
}

void setup_commands(CLI::App& app, CommandOptions& o, unsigned threads_default) {
    commands::setup_propagate(app, o.propagate);
    commands::setup_exchange(app, o.exchange);
    commands::setup_drift_stop(app, o.drift_stop);
    commands::setup_optimize(app, o.optimize);
    commands::setup_error_budget(app, o.error_budget, threads_default);
    commands::setup_truth(app, o.truth);
    commands::setup_campaign(app, o.campaign);
    for (const auto& n : command_names())
        app.get_subcommand(n)->final_callback([&o, n] { o.name = n; });
}

CommandOptions parse_command_words(const std::vector<std::string>& words,
                                   unsigned threads_default, const std::string& placeholder) {
    CommandOptions o;
    CLI::App app{"massx", "massx"};
    app.require_subcommand(1);
    setup_commands(app, o, threads_default);
    // CLI11 parses a vector given in reverse order
    std::vector<std::string> args(words.rbegin(), words.rend());
    args.insert(args.begin(), placeholder);
    app.parse(args);
    return o;
}

Outcome run_command(const CommandOptions& o, const Scenario& sc) {
    if (o.common().revs && !sc.show_revs) {
        Scenario shown = sc;
        shown.show_revs = true;
        return run_command(o, shown);
    }
    if (o.name == "propagate") return run_propagate(o.propagate, sc);
    if (o.name == "exchange") return run_exchange(o.exchange, sc);
    if (o.name == "solve-drift-stop") return run_drift_stop(o.drift_stop, sc);
    if (o.name == "optimize") return run_optimize(o.optimize, sc);
    if (o.name == "error-budget") return run_error_budget(o.error_budget, sc);
    if (o.name == "truth") return run_truth(o.truth, sc);
    if (o.name == "campaign") return run_campaign(o.campaign, sc);
    throw std::logic_error("run_command: no subcommand \"" + o.name + "\"");
}

namespace commands {

CLI::Option* add_time(CLI::App& app, const std::string& name, std::optional<double>& into,
                      const std::string& help) {
    return app.add_option_function<double>(name, [&into](const double& v) { into = v; }, help)
        ->check(finite_number());
}

void add_safety(CLI::App& app, CommonOptions& c) {
    app.add_option("--safety-revs", c.safety_revs,
                   fmt::format("Safety block: closest approach searched up to K revolutions after "
                               "the catch (default {}, at most {})",
                               default_safety_revs, max_safety_revs))
        ->type_name("K")
        ->check(positive_number())
        ->check(CLI::Range(0.0, max_safety_revs));
    add_revs(app, c);
}

void add_revs(CLI::App& app, CommonOptions& c) {
    app.add_flag("--show-revs", c.revs,
                 "Text: show every time also in revolutions after the epoch and every angle also in degrees");
}

void add_csv(CLI::App& app, CommonOptions& c) {
    auto* csv = app.add_flag("--csv", c.csv, "Print CSV: one row per solution (scenario's frame)");
    if (auto* js = app.get_option_no_throw("--json")) csv->excludes(js);
}

void add_common(CLI::App& app, CommonOptions& c, const std::string& scenario_help) {
    app.add_option("scenario", c.scenario, scenario_help)->required();
    app.add_flag("--json", c.json, "Print JSON");
}

void add_trajectory(CLI::App& app, CommonOptions& c, const std::string& help) {
    app.add_option("--trajectory", c.trajectory, help);
}

PlannedTimes plan_times(const Scenario& sc, const std::string& plan, std::optional<double> te,
                        std::optional<double> tm) {
    PlannedTimes out;
    auto with_exchange = [&] {
        out.exchange = exchange(sc.problem, out.times.t_e, out.times.t_m);
        if (!out.exchange.ok()) {
            out.answered = false;
            out.reason = fmt::format("no throw reaches the catcher at t_m = {} s: {}", out.times.t_m,
                                     explain(out.exchange.thrown.status));
        }
        return out;
    };
    if (plan.empty()) {
        if (te || tm) out.source = "options";
        out.times = resolve_throw_times(sc, te, tm);
        return with_exchange();
    }
    out.source = plan;
    if (plan != "drift-stop" && te)
        throw InputError("--te: applies to --plan drift-stop only; the optimising plans take the "
                         "scenario's search window");
    const PlannedThrow p = plan_throw(sc.problem, plan, resolve_throw_time(sc, te),
                                      drift_stop_request(sc, 1, std::nullopt).options,
                                      scenario_window(sc));
    if (!p.ok) {
        out.answered = false;
        out.reason = "--plan " + plan + ": " + p.reason;
        return out;
    }
    out.times = {p.t_e, p.t_m};
    return with_exchange();
}

CLI::Option* add_dv(CLI::App& app, std::vector<double>& into, const std::string& help) {
    return app.add_option("--dv", into, help)->expected(3)->type_name("VX VY VZ");
}

Vec3 dv_option(const Scenario& sc, const std::vector<double>& dv) {
    if (dv.size() != 3) throw InputError(fmt::format("--dv: needs three components VX VY VZ, got {}", dv.size()));
    for (std::size_t i = 0; i < 3; ++i)
        if (!std::isfinite(dv[i]) || std::abs(dv[i]) > max_velocity)
            throw InputError(fmt::format("--dv: component {} = {} m/s must be finite and within {} m/s", i, dv[i],
                                         max_velocity));
    return to_paper(Vec3(dv[0], dv[1], dv[2]), sc.frame);
}

Outcome unanswered(const Scenario& sc, std::string reason) {
    Outcome out;
    out.answered = false;
    out.reason = std::move(reason);
    out.warnings = sc.warnings;
    return out;
}

void write_trajectory(const CommonOptions& c, const Scenario& sc, const ExchangeResult& r) {
    if (c.trajectory.empty()) return;
    // 400 samples per period, coarser for long spans: at most about 2e5 per body
    const double per = period(sc.problem.omega);
    const double span = r.t_m + per - std::min(sc.problem.epoch, r.t_e);
    const double step = std::max(per / 400.0, span / 2e5);
    write_file_atomically(c.trajectory,
                          render_trajectory(sc, r, exchange_trajectory(sc.problem, r, step)));
}

} // namespace commands

} // namespace massx
