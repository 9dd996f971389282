#pragma once
// Shared by the subcommand files: each declares its options on the app and answers them.

#include "massx/commands.hpp"

namespace massx::commands {

void setup_propagate(CLI::App& app, PropagateOptions& o);
void setup_exchange(CLI::App& app, ExchangeOptions& o);
void setup_drift_stop(CLI::App& app, DriftStopCommandOptions& o);
void setup_optimize(CLI::App& app, OptimizeOptions& o);
void setup_error_budget(CLI::App& app, ErrorBudgetOptions& o, unsigned threads_default);

/// --name VALUE stored into an optional, checked finite.
CLI::Option* add_time(CLI::App& app, const std::string& name, std::optional<double>& into,
                      const std::string& help);

/// The scenario positional and --json.
void add_common(CLI::App& app, CommonOptions& c, const std::string& scenario_help);

/// --trajectory FILE.csv.
void add_trajectory(CLI::App& app, CommonOptions& c, const std::string& help);

/// Writes the trajectory file of r when one was asked for (atomically).
void write_trajectory(const CommonOptions& c, const Scenario& sc, const ExchangeResult& r);

/// Fills out.json (Format::json) or out.text from a render_* call taking (Format, json*).
template <class Render> void render_into(Outcome& out, Format f, Render&& render) {
    if (f == Format::json) (void)render(Format::json, &out.json);
    else out.text = render(f, nullptr);
}

} // namespace massx::commands
