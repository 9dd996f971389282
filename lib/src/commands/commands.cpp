#include "internal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace massx {

namespace commands {

std::string finite_message(double x, const std::string& shown) {
    return std::isfinite(x) ? std::string() : "must be a finite number, got " + shown;
}

std::string positive_message(double x, const std::string& shown) {
    return std::isfinite(x) && x > 0.0 ? std::string() : "must be a positive finite number, got " + shown;
}

const CLI::Validator& finite_number() {
    static const CLI::Validator v(
        [](std::string& s) -> std::string {
            double x = 0.0;
            if (!CLI::detail::lexical_cast(s, x)) return "not a number: " + s;
            return finite_message(x, s);
        },
        "FINITE");
    return v;
}

const CLI::Validator& integral_number() {
    static const CLI::Validator v(
        [](std::string& s) -> std::string {
            if (s.find_first_of(".eE") == std::string::npos) return {}; // an integer already
            double x = 0.0;
            if (!CLI::detail::lexical_cast(s, x) || !std::isfinite(x)) return {};
            if (x != std::floor(x)) return "must be an integer, got " + s;
            if (std::abs(x) > 9007199254740992.0) return "must be an integer within 2^53, got " + s;
            s = fmt::format("{:.0f}", x);
            return {};
        },
        "");
    return v;
}

const CLI::Validator& positive_number() {
    static const CLI::Validator v(
        [](std::string& s) -> std::string {
            double x = 0.0;
            if (!CLI::detail::lexical_cast(s, x)) return positive_message(std::nan(""), s);
            return positive_message(x, s);
        },
        "POSITIVE");
    return v;
}

std::string ChoiceRule::message(const std::string& x) const {
    for (const auto& n : names)
        if (n == x) return {};
    std::string set = "{";
    for (std::size_t i = 0; i < names.size(); ++i) set += (i > 0 ? "," : "") + names[i];
    return x + " not in " + set + "}";
}

void refuse(std::string_view option, const std::string& message) {
    if (!message.empty()) throw InputError(std::string(option) + ": " + message);
}

const ChoiceRule& plan_rule() {
    static const ChoiceRule r{{"drift-stop", "closest", "min-dv", "min-time"}};
    return r;
}

const RangeRule<double>& safety_revs_rule() {
    static const RangeRule<double> r{0.0, max_safety_revs};
    return r;
}

const RangeRule<std::size_t>& roots_rule() {
    static const RangeRule<std::size_t> r{1, 1000};
    return r;
}

const RangeRule<std::uint64_t>& samples_rule() {
    static const RangeRule<std::uint64_t> r{1, monte_carlo_max_samples};
    return r;
}

const RangeRule<unsigned>& threads_rule() {
    static const RangeRule<unsigned> r{1U, 64U};
    return r;
}

const RangeRule<int>& revs_rule() {
    static const RangeRule<int> r{1, max_truth_revs};
    return r;
}

void check_common(const CommonOptions& c) {
    refuse("--safety-revs", positive_message(c.safety_revs, shown(c.safety_revs)));
    refuse("--safety-revs", safety_revs_rule().message(c.safety_revs, shown(c.safety_revs)));
}

void check_time(std::string_view option, const std::optional<double>& t) {
    if (t) refuse(option, finite_message(*t, shown(*t)));
}

CLI::App* add_command(CLI::App& app, std::string_view name, const std::string& summary) {
    return app.add_subcommand(std::string(name), summary);
}

} // namespace commands

std::string integer_option_message(std::string_view option, long double value, const std::string& shown) {
    auto within = [&](const auto& rule) {
        return value >= static_cast<long double>(rule.lo) && value <= static_cast<long double>(rule.hi)
                   ? std::string()
                   : "Value " + shown + " not in range " + std::to_string(rule.lo) + " to " + std::to_string(rule.hi);
    };
    if (option == "--roots") return within(commands::roots_rule());
    if (option == "--samples") return within(commands::samples_rule());
    if (option == "--threads") return within(commands::threads_rule());
    if (option == "--revs") return within(commands::revs_rule());
    throw std::logic_error("integer_option_message: no rule for " + std::string(option));
}

std::span<const Command* const> command_table() {
    static const Command* const table[] = {&propagate_command, &exchange_command,
                                           &drift_stop_command, &optimize_command,
                                           &error_budget_command, &truth_command,
                                           &campaign_command, &sweep_command};
    return table;
}

const Command* find_command(std::string_view name) {
    for (const Command* c : command_table())
        if (c->name == name) return c;
    return nullptr;
}

const std::vector<std::string>& command_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const Command* c : command_table())
            if (c->reads_scenario) n.emplace_back(c->name);
        return n;
    }();
    return names;
}

namespace {

/// The table's subcommands declared on `app`; `chosen` gets the one parsed, with its options.
/// Commands that read no scenario are declared only when `all`.
void declare(CLI::App& app, unsigned threads_default, bool all, Invocation& chosen,
             std::vector<Invocation>& declared) {
    for (const Command* c : command_table()) {
        if (!all && !c->reads_scenario) continue;
        declared.push_back({c, std::shared_ptr<CommandArgs>(c->setup(app, threads_default))});
        app.get_subcommand(std::string(c->name))
            ->final_callback([&chosen, i = declared.back()] { chosen = i; });
    }
}

const char* const description =
    "massx: satellite formation flying control by mass exchange.\n"
    "One satellite throws a payload that another catches; both get an impulse.\n"
    "Scenarios are JSON files (see docs/cli.md). Units: SI (m, m/s, s, kg, rad); keys ending in\n"
    "_deg are degrees; orbit.altitude is m above R_E = 6378136.3 m.\n"
    "Exit codes: 0 ok, 1 no answer (e.g. no root in the window), 2 bad input or "
    "usage, 3 internal error.";

/// "; did you mean --NAME?" for the first --word of argv that the subcommand given does not
/// have but nearly has (a misspelt option), or "".
std::string option_hint(const CLI::App& app, int argc, const char* const* argv) {
    const auto given = app.get_subcommands();
    if (given.empty()) return {};
    std::vector<std::string> names;
    for (const CLI::Option* opt : given.front()->get_options())
        for (const std::string& n : opt->get_lnames()) names.push_back("--" + n);
    const std::vector<std::string_view> views(names.begin(), names.end());
    for (int i = 2; i < argc; ++i) {
        const std::string_view w = argv[i];
        if (w.size() < 3 || w.substr(0, 2) != "--") continue;
        const std::string_view word = w.substr(0, w.find('='));
        if (std::find(views.begin(), views.end(), word) != views.end()) continue;
        if (auto near = nearest_name(word, views)) return "; did you mean " + *near + "?";
    }
    return {};
}

} // namespace

CommandLine parse_command_line(int argc, const char* const* argv, unsigned threads_default) {
    CLI::App app{description, "massx"};
    app.set_version_flag("--version", std::string("massx ") + MASSX_VERSION);
    app.require_subcommand(1);
    CommandLine out;
    std::vector<Invocation> declared;
    declared.reserve(command_table().size());
    declare(app, threads_default, true, out.invocation, declared);
    try {
        app.parse(argc, argv);
        return out;
    } catch (const CLI::ParseError& e) {
        std::ostringstream o, err;
        const bool asked = dynamic_cast<const CLI::CallForHelp*>(&e) != nullptr ||
                           dynamic_cast<const CLI::CallForAllHelp*>(&e) != nullptr ||
                           dynamic_cast<const CLI::CallForVersion*>(&e) != nullptr;
        if (asked) {
            out.exit = app.exit(e, o, err);
            out.out = o.str();
            out.err = err.str();
            return out;
        }
        // every error starts "massx: error:", CLI11's too; a misspelled subcommand gets the
        // nearest one
        std::string msg = e.what();
        if (argc > 1 && argv[1][0] != '-') {
            const std::string_view word = argv[1];
            if (find_command(word) == nullptr) {
                std::vector<std::string_view> views;
                for (const Command* c : command_table()) views.push_back(c->name);
                msg = "unknown subcommand \"" + std::string(word) + "\"";
                if (auto near = nearest_name(word, views)) msg += "; did you mean " + *near + "?";
            }
        }
        if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) msg += option_hint(app, argc, argv);
        out.exit = 2;
        out.err = "massx: error: " + msg + "\nRun with --help for more information.\n";
        out.invocation = {};
        return out;
    }
}

Invocation parse_command_words(const std::vector<std::string>& words, unsigned threads_default,
                               const std::string& placeholder) {
    Invocation chosen;
    CLI::App app{"massx", "massx"};
    app.require_subcommand(1);
    std::vector<Invocation> declared;
    declared.reserve(command_table().size());
    declare(app, threads_default, false, chosen, declared);
    // CLI11 parses a vector given in reverse order
    std::vector<std::string> args(words.rbegin(), words.rend());
    args.insert(args.begin(), placeholder);
    try {
        app.parse(args);
    } catch (const CLI::ParseError& e) {
        throw UsageError(e.what());
    }
    return chosen;
}

Outcome run_command(const Command& c, const CommandArgs& o, const Scenario* sc) {
    if (sc != nullptr && o.common.revs && !sc->show_revs) {
        Scenario shown = *sc;
        shown.show_revs = true;
        return c.run(o, &shown);
    }
    return c.run(o, sc);
}

Outcome run_command(const Invocation& i, const Scenario& sc) {
    if (i.command == nullptr || !i.args) throw std::logic_error("run_command: no command");
    return run_command(*i.command, *i.args, &sc);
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
                               "the catch (default {}, at most {}; with search.min_separation, optimize "
                               "holds it over at most {})",
                               default_safety_revs, max_safety_revs, max_separation_revs))
        ->type_name("K")
        ->check(positive_number())
        ->check(safety_revs_rule().validator());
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

void exchange_trajectory_into(Outcome& out, const CommonOptions& c, const Scenario& sc, const ExchangeResult& r) {
    if (!wants_trajectory(c)) return;
    // 400 samples per period, coarser for long spans: at most about 2e5 per body
    const double per = period(sc.problem.omega);
    const double span = r.t_m + per - std::min(sc.problem.epoch, r.t_e);
    const double step = std::max(per / 400.0, span / 2e5);
    emit_trajectory(out, c, cw_trajectory_table(sc, exchange_trajectory(sc.problem, r, step)),
                    [&](const TrajectoryTable& t) { return render_trajectory(sc, r, t); });
}

} // namespace commands


} // namespace massx
