#pragma once
// Shared by the subcommand files: each declares its options on the app and answers them.

#include "massx/commands.hpp"

namespace massx::commands {

void setup_propagate(CLI::App& app, PropagateOptions& o);
void setup_exchange(CLI::App& app, ExchangeOptions& o);
void setup_drift_stop(CLI::App& app, DriftStopCommandOptions& o);
void setup_optimize(CLI::App& app, OptimizeOptions& o);
void setup_error_budget(CLI::App& app, ErrorBudgetOptions& o, unsigned threads_default);
void setup_truth(CLI::App& app, TruthOptions& o);
void setup_campaign(CLI::App& app, CampaignOptions& o);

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

/// Writes the trajectory file of r when one was asked for (atomically).
void write_trajectory(const CommonOptions& c, const Scenario& sc, const ExchangeResult& r);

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
    else out.text = render(f, nullptr);
}

} // namespace massx::commands
