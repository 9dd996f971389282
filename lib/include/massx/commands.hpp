#pragma once
/// The subcommands as values, shared by the command line (app/main.cpp) and the sweep.
///
/// Each subcommand has an options struct, a setup_* that declares it on a CLI11 app (options,
/// defaults, validators) and a run_* that answers it for one scenario. The command line parses
/// argv with these declarations; the sweep parses its grid's "command" words with the very same
/// declarations and calls the same run_* on each point's scenario, so a point gives the answer
/// the command line gives for that scenario (after CLI11's examples/subcom_in_files).

#include "massx/report.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace massx {

/// What a subcommand answers.
struct Outcome { // NOLINT(bugprone-exception-escape): ordered_json's implicit move is not noexcept-clean
    bool answered = true;          ///< false: a valid question with no answer (exit 1)
    std::string reason;            ///< why not, one line
    nlohmann::ordered_json json;   ///< the JSON report (always built)
    std::string text;              ///< the text or CSV report (empty when json was asked for)
    std::vector<Warning> warnings; ///< also in json["warnings"]
};

/// What every subcommand reading a scenario has.
struct CommonOptions {
    std::string scenario; ///< file name
    bool json = false;
    bool csv = false;          ///< propagate only
    std::string trajectory;    ///< --trajectory FILE.csv, where offered
    double safety_revs = default_safety_revs; ///< --safety-revs, where offered (safety.hpp)
    bool revs = false; ///< --show-revs: text times also in revolutions, angles also in degrees
    [[nodiscard]] Format format() const {
        return json ? Format::json : csv ? Format::csv : Format::text;
    }
};

struct PropagateOptions {
    CommonOptions common;
    std::string body = "thrower";
    std::optional<double> to, step; ///< s
};

struct ExchangeOptions {
    CommonOptions common;
    std::optional<double> te, tm; ///< s, absolute
    std::vector<double> dv; ///< --dv VX VY VZ: the throw as given (scenario frame, m/s); empty: aimed
};

struct DriftStopCommandOptions {
    CommonOptions common;
    std::size_t roots = 3;
    std::optional<double> window, te; ///< s
    bool both_closed = false;
};

struct OptimizeOptions {
    CommonOptions common;
    std::string objective; ///< closest | min-dv | min-time
};

struct ErrorBudgetOptions {
    CommonOptions common;
    std::optional<double> te, tm;
    std::string plan; ///< empty: the scenario's or the options' times
    std::optional<std::uint64_t> samples, seed;
    unsigned threads = 1; ///< Monte Carlo threads: the numbers do not depend on it
};

struct TruthOptions {
    CommonOptions common;
    std::optional<double> te, tm;
    std::string plan;    ///< empty: the scenario's or the options' times
    std::string gravity; ///< empty: the scenario's truth.gravity
    bool retarget = false;
    std::optional<int> revs;
    std::string oem; ///< --oem FILE: the bodies' inertial motion, CCSDS OEM 2.0 (KVN)
    std::vector<double> dv; ///< --dv VX VY VZ: the throw flown as given (scenario frame, m/s); empty: aimed
};

struct CampaignOptions {
    CommonOptions common;
    std::string oem; ///< --oem FILE: the bodies' inertial motion in truth, CCSDS OEM 2.0 (KVN)
    bool progress = false; ///< a keep's progress on standard error (the command line, at a terminal)
};

/// All the options of one invocation; `name` is the subcommand that was given.
struct CommandOptions {
    std::string name;
    PropagateOptions propagate;
    ExchangeOptions exchange;
    DriftStopCommandOptions drift_stop;
    OptimizeOptions optimize;
    ErrorBudgetOptions error_budget;
    TruthOptions truth;
    CampaignOptions campaign;
    [[nodiscard]] const CommonOptions& common() const;
};

/// Declares the scenario subcommands (command_names()) on `app`, bound to `o` (which must outlive it).
/// `threads_default` is --threads' default (the command line: the cores; the sweep: 1).
void setup_commands(CLI::App& app, CommandOptions& o, unsigned threads_default);

/// Parses one subcommand's words as the command line does, without the scenario (e.g.
/// {"error-budget", "--plan", "min-dv"}: the scenario positional gets `placeholder`, last), with
/// setup_commands' declarations, defaults and validators. Throws CLI::ParseError as CLI11 words
/// it. Shared by the sweep (a grid's "command") and the Python module (keyword arguments).
[[nodiscard]] CommandOptions parse_command_words(const std::vector<std::string>& words,
                                                 unsigned threads_default,
                                                 const std::string& placeholder = "(the scenario)");

/// The subcommands that take a scenario, in order.
[[nodiscard]] const std::vector<std::string>& command_names();

[[nodiscard]] Outcome run_propagate(const PropagateOptions& o, const Scenario& sc);
[[nodiscard]] Outcome run_exchange(const ExchangeOptions& o, const Scenario& sc);
[[nodiscard]] Outcome run_drift_stop(const DriftStopCommandOptions& o, const Scenario& sc);
[[nodiscard]] Outcome run_optimize(const OptimizeOptions& o, const Scenario& sc);
[[nodiscard]] Outcome run_error_budget(const ErrorBudgetOptions& o, const Scenario& sc);

[[nodiscard]] Outcome run_truth(const TruthOptions& o, const Scenario& sc);

/// The scenario's campaign block (scenario.hpp, campaign.hpp); InputError without one.
[[nodiscard]] Outcome run_campaign(const CampaignOptions& o, const Scenario& sc);

/// The truth model of a scenario (its orbit orientation and truth block; gravity overrides
/// truth.gravity when not empty). Throws InputError without orbit.inclination_deg or when the
/// reference orbit lies below the Earth's surface.
[[nodiscard]] TruthModel truth_model(const Scenario& sc, const std::string& gravity = "");

/// Runs the subcommand o.name on sc.
[[nodiscard]] Outcome run_command(const CommandOptions& o, const Scenario& sc);

/// CLI11 validator: a finite number (CLI11 2.1.2's PositiveNumber and Range let NaN through).
[[nodiscard]] const CLI::Validator& finite_number();

/// CLI11 validator: a finite number > 0, with a message that says so (CLI11 2.1.2's
/// PositiveNumber prints the whole range of a double).
[[nodiscard]] const CLI::Validator& positive_number();

} // namespace massx
