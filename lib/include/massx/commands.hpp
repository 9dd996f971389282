#pragma once
/// The subcommands as values: one table, iterated by the command line (app/main.cpp), the
/// sweep and the Python module.
///
/// Each subcommand is one `Command` (lib/src/commands/NAME.cpp): its name, what it does, a setup
/// that declares its options on the command line (their defaults and validators), a run that
/// answers it for one scenario, and the columns a sweep row takes from its JSON report. Its
/// options are a typed struct deriving from CommandArgs, which Python fills from keyword
/// arguments and checks with the same rules (check()). CLI11 stays inside the library: no public
/// header includes it.

#include "massx/report.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace CLI {
class App;
} // namespace CLI

namespace massx {

/// What a subcommand answers.
struct Outcome { // NOLINT(bugprone-exception-escape): ordered_json's implicit move is not noexcept-clean
    bool answered = true;          ///< false: a valid question with no answer (exit 1)
    std::string reason;            ///< why not, one line
    nlohmann::ordered_json json;   ///< the JSON report (always built)
    std::string text;              ///< the text or CSV report (empty when json was asked for)
    std::vector<Warning> warnings; ///< also in json["warnings"]
    std::string log; ///< lines for standard error after the warnings (the sweep's summary)
    std::optional<TrajectoryTable> trajectory; ///< with CommonOptions::trajectory_arrays
};

/// What every subcommand reading a scenario has.
struct CommonOptions {
    std::string scenario; ///< file name
    bool json = false;
    bool csv = false;          ///< propagate only
    std::string trajectory;    ///< --trajectory FILE.csv, where offered
    bool trajectory_arrays = false; ///< Python: the trajectory into Outcome::trajectory (no file)
    std::string oem; ///< --oem FILE, where offered: the bodies' inertial motion, CCSDS OEM (KVN)
    std::string oem_version = "2.0"; ///< --oem-version: "2.0" one file, "1.0" one file per body (oem.hpp)
    bool progress = false; ///< a long run's progress on standard error (the command line, at a terminal)
    double safety_revs = default_safety_revs; ///< --safety-revs, where offered (safety.hpp)
    bool revs = false; ///< --show-revs: text times also in revolutions, angles also in degrees
    [[nodiscard]] Format format() const {
        return json ? Format::json : csv ? Format::csv : Format::text;
    }
};

/// The options of one subcommand: each subcommand's options struct derives from it.
struct CommandArgs {
    CommonOptions common;
    CommandArgs() = default;
    CommandArgs(const CommandArgs&) = default;
    CommandArgs(CommandArgs&&) = default;
    CommandArgs& operator=(const CommandArgs&) = default;
    CommandArgs& operator=(CommandArgs&&) = default;
    virtual ~CommandArgs() = default;
};

struct PropagateOptions : CommandArgs {
    std::string body = "thrower";
    std::optional<double> to, step; ///< s
};

struct ExchangeOptions : CommandArgs {
    std::optional<double> te, tm; ///< s, absolute
    std::vector<double> dv; ///< --dv VX VY VZ: the throw as given (scenario frame, m/s); empty: aimed
};

struct DriftStopCommandOptions : CommandArgs {
    std::size_t roots = 3;
    std::optional<double> window, te; ///< s
    bool both_closed = false;
};

struct OptimizeOptions : CommandArgs {
    std::string objective; ///< closest | min-dv | min-time
};

struct ErrorBudgetOptions : CommandArgs {
    std::optional<double> te, tm;
    std::string plan; ///< empty: the scenario's or the options' times
    std::optional<std::uint64_t> samples, seed;
    unsigned threads = 1; ///< Monte Carlo threads: the numbers do not depend on it
};

struct TruthOptions : CommandArgs {
    std::optional<double> te, tm;
    std::string plan;    ///< empty: the scenario's or the options' times
    std::string gravity; ///< empty: the scenario's truth.gravity
    bool retarget = false;
    std::optional<int> revs;
    std::vector<double> dv; ///< --dv VX VY VZ: the throw flown as given (scenario frame, m/s); empty: aimed
};

struct CampaignOptions : CommandArgs {};

/// `massx sweep GRID`: a grid of scenarios through one subcommand (sweep.hpp).
struct SweepCommandOptions : CommandArgs {
    std::string grid, out;
    unsigned jobs = 1; ///< the command line: all cores
    std::size_t shard = 0, shards = 1;
    bool resume = false;
};

/// A sweep row's result column: its name and the JSON pointer into the command's own report.
struct SweepColumn {
    std::string_view name, pointer;
};

/// One subcommand.
struct Command {
    std::string_view name;
    /// false: the subcommand reads no scenario (sweep); run gets none.
    bool reads_scenario = true;
    /// Declares the subcommand on `app` with fresh options, returned; they are bound to `app`,
    /// which must not outlive them. `threads_default` is the default of --threads where offered
    /// (the command line: the cores; the sweep: 1).
    std::unique_ptr<CommandArgs> (*setup)(CLI::App& app, unsigned threads_default) = nullptr;
    /// Answers the options `setup` returned (or Python filled and checked) on a scenario.
    Outcome (*run)(const CommandArgs& o, const Scenario* sc) = nullptr;
    /// The results columns of a sweep row (docs/cli.md "sweep"); empty: not offered by the sweep.
    std::span<const SweepColumn> columns;
};

/// The subcommands, in the order of --help.
[[nodiscard]] std::span<const Command* const> command_table();

/// The subcommand named `name`, or nullptr (no name is matched anywhere else).
[[nodiscard]] const Command* find_command(std::string_view name);

/// The names of the subcommands that take a scenario, in order.
[[nodiscard]] const std::vector<std::string>& command_names();

// The table's entries (lib/src/commands/NAME.cpp).
extern const Command propagate_command;
extern const Command exchange_command;
extern const Command drift_stop_command;
extern const Command optimize_command;
extern const Command error_budget_command;
extern const Command truth_command;
extern const Command campaign_command;
extern const Command sweep_command;

/// One invocation: a command and its options.
struct Invocation {
    const Command* command = nullptr;
    std::shared_ptr<CommandArgs> args;
};

/// A usage error, in CLI11's words (an unknown option, a value its validator refuses).
class UsageError : public InputError {
public:
    using InputError::InputError;
};

/// What a command line asks for: an invocation to run, or (exit >= 0) text to print and an
/// exit code (--help, --version: 0 on standard output; a usage error: 2 on standard error).
struct CommandLine {
    int exit = -1;
    std::string out, err;
    Invocation invocation;
};

/// Parses argv with the table's declarations. An unknown subcommand gets the nearest name.
[[nodiscard]] CommandLine parse_command_line(int argc, const char* const* argv,
                                             unsigned threads_default);

/// Parses one subcommand's words as the command line does, without the scenario (e.g.
/// {"error-budget", "--plan", "min-dv"}: the scenario positional gets `placeholder`, last), with
/// the same declarations, defaults and validators. Throws UsageError in CLI11's words. For the
/// sweep (a grid's "command").
[[nodiscard]] Invocation parse_command_words(const std::vector<std::string>& words,
                                             unsigned threads_default,
                                             const std::string& placeholder = "(the scenario)");

/// Runs the command on its options and a scenario (nullptr for a command that reads none).
[[nodiscard]] Outcome run_command(const Command& c, const CommandArgs& o, const Scenario* sc);
[[nodiscard]] Outcome run_command(const Invocation& i, const Scenario& sc);

// Each subcommand's options checked with the rules its command line declares (the same values
// refused with the same words): for Python, which fills the structs from keyword arguments.
// Throws InputError naming the option.
void check(const PropagateOptions& o);
void check(const ExchangeOptions& o);
void check(const DriftStopCommandOptions& o);
void check(const OptimizeOptions& o);
void check(const ErrorBudgetOptions& o);
void check(const TruthOptions& o);

/// The words the command line refuses an integer option's value with (--roots, --samples,
/// --threads, --revs: "Value -1 not in range 1 to 1000"), or "" when `value` is within its
/// range: for Python, whose integers may be negative or beyond the option's type.
[[nodiscard]] std::string integer_option_message(std::string_view option, long double value,
                                                 const std::string& shown);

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

[[nodiscard]] Outcome run_sweep_command(const SweepCommandOptions& o);

} // namespace massx
