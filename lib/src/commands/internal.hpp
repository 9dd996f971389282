#pragma once
// Shared by the subcommand files: each declares its options on the app, checks them with the
// same rules (check(), for Python) and answers them. The only place, with the .cpp files beside
// it, that includes CLI11.

#include "massx/commands.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <string>
#include <string_view>
#include <vector>

namespace massx::commands {

// ---------------------------------------------------------------------------------------------
// Rules of the options' values, each declared once: the command line's validator and check()
// test the same condition and say it in the same words ("OPTION: message"); `shown` is the
// value as the user wrote it (the command line) or as Python's float prints it.

/// "must be a finite number, got X" or "" (CLI11 2.1.2's Range lets NaN through).
[[nodiscard]] std::string finite_message(double x, const std::string& shown);
/// "must be a positive finite number, got X" or "".
[[nodiscard]] std::string positive_message(double x, const std::string& shown);

/// CLI11 transform for integer options: an integral number written as a float ("1e5",
/// "100.0") becomes its integer ("100000"); a non-integral one is refused ("must be an
/// integer, got 1.5"); anything else is left to the option's own conversion.
[[nodiscard]] const CLI::Validator& integral_number();

/// CLI11 validators of the two rules above.
[[nodiscard]] const CLI::Validator& finite_number();
[[nodiscard]] const CLI::Validator& positive_number();

/// A value within [lo, hi], as CLI11's Range says it.
template <class T> struct RangeRule {
    T lo, hi;
    [[nodiscard]] CLI::Range validator() const { return CLI::Range(lo, hi); }
    [[nodiscard]] std::string message(T x, const std::string& shown) const {
        if (x >= lo && x <= hi) return {};
        return "Value " + shown + " not in range " + std::to_string(lo) + " to " + std::to_string(hi);
    }
};

/// One of `names`, as CLI11's IsMember says it.
struct ChoiceRule {
    std::vector<std::string> names;
    [[nodiscard]] CLI::IsMember validator() const { return CLI::IsMember(names); }
    [[nodiscard]] std::string message(const std::string& x) const;
};

/// The value shown as Python's float or int prints it (fmt's shortest round trip).
template <class T> [[nodiscard]] std::string shown(T x) { return fmt::format("{}", x); }

/// Throws InputError "OPTION: message" when message is not empty.
void refuse(std::string_view option, const std::string& message);

// The rules shared by several subcommands.
[[nodiscard]] const ChoiceRule& plan_rule();   ///< --plan
[[nodiscard]] const RangeRule<double>& safety_revs_rule(); ///< --safety-revs (and positive)
[[nodiscard]] const RangeRule<std::size_t>& roots_rule();    ///< --roots
[[nodiscard]] const RangeRule<std::uint64_t>& samples_rule(); ///< --samples
[[nodiscard]] const RangeRule<unsigned>& threads_rule();     ///< --threads
[[nodiscard]] const RangeRule<int>& revs_rule();             ///< --revs

/// Checks what CommonOptions' rules govern (--safety-revs).
void check_common(const CommonOptions& c);
/// An optional time (--te, --tm, --to, --window): finite.
void check_time(std::string_view option, const std::optional<double>& t);

// ---------------------------------------------------------------------------------------------
// Declarations shared by the subcommands' setups.

/// The subcommand `name` on `app`, described by `summary`.
[[nodiscard]] CLI::App* add_command(CLI::App& app, std::string_view name, const std::string& summary);

/// --name VALUE stored into an optional, checked finite.
CLI::Option* add_time(CLI::App& app, const std::string& name, std::optional<double>& into,
                      const std::string& help);

/// The scenario positional and --json.
void add_common(CLI::App& app, CommonOptions& c, const std::string& scenario_help);

/// --safety-revs K: the horizon of the safety block, revolutions after the catch.
void add_safety(CLI::App& app, CommonOptions& c); // also adds --show-revs
/// --show-revs (CommonOptions::revs).
void add_revs(CLI::App& app, CommonOptions& c);

/// --csv: one row per solution (not with --json).
void add_csv(CLI::App& app, CommonOptions& c);

/// --dv VX VY VZ into `into` (three numbers).
CLI::Option* add_dv(CLI::App& app, std::vector<double>& into, const std::string& help);

/// The --dv value checked (finite, each component within max_velocity), in the paper frame.
/// Throws InputError naming --dv.
[[nodiscard]] Vec3 dv_option(const Scenario& sc, const std::vector<double>& dv);

/// --trajectory FILE.csv.
void add_trajectory(CLI::App& app, CommonOptions& c, const std::string& help);

/// Whether a trajectory was asked for (a file, or Python's arrays).
[[nodiscard]] inline bool wants_trajectory(const CommonOptions& c) {
    return !c.trajectory.empty() || c.trajectory_arrays;
}

/// The trajectory where it was asked for: the file (atomically, as `csv` renders the table)
/// and/or the outcome (Python).
template <class Csv> void emit_trajectory(Outcome& out, const CommonOptions& c, TrajectoryTable t, Csv&& csv) {
    if (!c.trajectory.empty()) write_file_atomically(c.trajectory, csv(t));
    if (c.trajectory_arrays) out.trajectory = std::move(t);
}

/// The trajectory of the CW exchange r, where one was asked for.
void exchange_trajectory_into(Outcome& out, const CommonOptions& c, const Scenario& sc, const ExchangeResult& r);

/// The throw and catch times of a plan (--plan drift-stop|closest|min-dv|min-time, as
/// error-budget plans them) or of the options and the scenario; `source` names where they came
/// from. Not answered (with the reason) when the plan has no solution.
/// With the CW exchange of those times; not answered either when no throw reaches the catcher.
struct PlannedTimes {
    bool answered = true;
    std::string reason;
    ThrowTimes times{};
    std::string source = "scenario";
    ExchangeResult exchange;
};
[[nodiscard]] PlannedTimes plan_times(const Scenario& sc, const std::string& plan,
                                      std::optional<double> te, std::optional<double> tm);

/// The outcome of a question without an answer: the reason and the scenario's own warnings.
[[nodiscard]] Outcome unanswered(const Scenario& sc, std::string reason);

/// Fills out.json (Format::json) or out.text from a render_* call taking (Format, json*).
template <class Render> void render_into(Outcome& out, Format f, Render&& render) {
    if (f == Format::json) (void)render(Format::json, &out.json);
    else if (f == Format::text) out.text = without_negative_zeros(render(f, nullptr));
    else out.text = render(f, nullptr);
}

/// A Command's setup for options struct O declared by `declare(app, o, threads_default)`.
template <class O, auto declare> std::unique_ptr<CommandArgs> setup_of(CLI::App& app, unsigned threads) {
    auto o = std::make_unique<O>();
    declare(app, *o, threads);
    return o;
}

/// A Command's run for options struct O answered by `answer(o, sc)`.
template <class O, auto answer> Outcome run_of(const CommandArgs& a, const Scenario* sc) {
    const auto* o = dynamic_cast<const O*>(&a);
    if (o == nullptr || sc == nullptr)
        throw std::logic_error("run_command: the options or the scenario are not this command's");
    return answer(*o, *sc);
}

} // namespace massx::commands
