// massx command-line front end: builds the command line from the subcommands' declarations
// (lib/src/commands/), runs the one given, and maps its outcome or exception to an exit code.
// Exit codes: 0 success, 1 a valid question with no answer, 2 bad input or usage, 3 internal.

#include "massx/commands.hpp"
#include "massx/sweep.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <unistd.h>

namespace {

enum Exit : int { ok = 0, no_answer = 1, bad_input = 2, internal = 3 };

/// The report on standard output, flushed before anything goes to standard error.
void print(const std::string& s) {
    std::fwrite(s.data(), 1, s.size(), stdout);
    std::fflush(stdout);
}

struct SweepCli {
    std::string grid, out;
    unsigned jobs = std::max(1u, std::thread::hardware_concurrency());
    std::size_t shard = 0, shards = 1;
    bool resume = false;
};

void setup_sweep(CLI::App& app, SweepCli& s) {
    auto* sw = app.add_subcommand("sweep", "Run a grid of scenarios through one subcommand, one row per point");
    sw->add_option("grid", s.grid, "Grid file (JSON): base scenario, command, axes (see README)")->required();
    sw->add_option("--jobs", s.jobs, "Threads (default: all cores); the rows do not depend on it")
        ->check(CLI::Range(1u, 256u));
    sw->add_option_function<std::string>(
          "--shard",
          [&s](const std::string& v) {
              const auto slash = v.find('/');
              std::size_t used = 0;
              try {
                  if (slash == std::string::npos) throw std::invalid_argument("no /");
                  s.shard = std::stoul(v.substr(0, slash), &used);
                  if (used != slash) throw std::invalid_argument("junk");
                  s.shards = std::stoul(v.substr(slash + 1), &used);
                  if (used != v.size() - slash - 1) throw std::invalid_argument("junk");
              } catch (const std::exception&) {
                  throw CLI::ValidationError("--shard", "expected I/N with integers, got \"" + v + "\"");
              }
          },
          "I/N: run the I-th of N contiguous blocks of points (0-based)")
        ->type_name("I/N");
    sw->add_flag("--resume", s.resume, "Skip the points already in --out (after an interruption)");
    sw->add_option("--out", s.out, "Output file (default: standard output)");
}

int run_sweep_cli(const SweepCli& c) {
    const massx::SweepGrid g = massx::load_grid(c.grid);
    massx::SweepOptions so;
    so.jobs = c.jobs;
    so.resume = c.resume;
    so.out_path = c.out;
    so.shard = c.shard;
    so.shards = c.shards;
    so.progress = ::isatty(STDERR_FILENO) != 0;
    const massx::SweepSummary s = massx::run_sweep(g, so);
    std::cerr << "massx sweep: " << s.points << " points in this shard, " << s.skipped
              << " already done, " << s.ok << " ok, " << s.no_solution << " no solution, "
              << s.error << " errors, " << s.seconds << " s\n";
    // every point of this run failed: nothing was answered (exit 1), see README
    const std::size_t ran = s.ok + s.no_solution + s.error;
    return ran > 0 && s.ok == 0 ? Exit::no_answer : Exit::ok;
}

} // namespace

int main(int argc, char** argv) try {
    CLI::App app{"massx: satellite formation flying control by mass exchange.\n"
                 "One satellite throws a payload that another catches; both get an impulse.\n"
                 "Scenarios are JSON files (see README.md). Units: SI (m, m/s, s, kg, rad).\n"
                 "Exit codes: 0 ok, 1 no answer (e.g. no root in the window), 2 bad input or "
                 "usage, 3 internal error.",
                 "massx"};
    app.set_version_flag("--version", std::string("massx ") + MASSX_VERSION);
    app.require_subcommand(1);
    massx::CommandOptions opts;
    massx::setup_commands(app, opts, std::max(1u, std::thread::hardware_concurrency()));
    SweepCli sweep;
    setup_sweep(app, sweep);

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // every error starts "massx: error:", CLI11's too; a misspelled subcommand gets the
        // nearest one
        std::string msg = e.what();
        if (argc > 1 && argv[1][0] != '-') {
            const std::string word = argv[1];
            std::vector<std::string> names = massx::command_names();
            names.emplace_back("sweep");
            if (std::find(names.begin(), names.end(), word) == names.end()) {
                std::vector<std::string_view> views(names.begin(), names.end());
                msg = "unknown subcommand \"" + word + "\"";
                if (auto near = massx::nearest_name(word, views)) msg += "; did you mean " + *near + "?";
            }
        }
        std::cerr << "massx: error: " << msg << "\nRun with --help for more information.\n";
        return Exit::bad_input;
    }

    try {
        if (*app.get_subcommand("sweep")) return run_sweep_cli(sweep);
        const massx::Scenario sc = massx::load_scenario(opts.common().scenario);
        opts.campaign.progress = ::isatty(STDERR_FILENO) != 0; // a long keep says how far it is
        const massx::Outcome out = massx::run_command(opts, sc);
        if (!out.text.empty()) print(out.text);
        else if (!out.json.is_null()) print(out.json.dump(2) + "\n");
        std::cerr << massx::warning_lines(out.warnings);
        if (!out.answered) {
            // once: the text report already says why; a JSON report has it as "reason"
            if (out.text.find(out.reason) == std::string::npos)
                std::cerr << "massx " << opts.name << ": " << out.reason << "\n";
            return Exit::no_answer;
        }
        return Exit::ok;
    } catch (const massx::InputError& e) {
        std::cerr << "massx: error: " << e.what() << "\n";
        return Exit::bad_input;
    } catch (const std::exception& e) {
        // anything else is a defect of massx, not the user's input (errors.hpp)
        std::cerr << "massx: internal error: " << e.what() << "\n";
        return Exit::internal;
    }
} catch (const std::exception& e) { // building the command line itself failed
    std::cerr << "massx: internal error: " << e.what() << "\n";
    return Exit::internal;
} catch (...) {
    std::cerr << "massx: internal error\n";
    return Exit::internal;
}
