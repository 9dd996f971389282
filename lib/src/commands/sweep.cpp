// massx sweep: a grid of scenarios through one subcommand, one row per point (sweep.hpp).
#include "internal.hpp"

#include "massx/sweep.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace massx {

namespace commands {

namespace {

/// "I/N" into shard and shards.
void read_shard(const std::string& v, SweepCommandOptions& s) {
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
}

void declare_sweep(CLI::App& app, SweepCommandOptions& s, unsigned threads_default) {
    auto* sw = add_command(app, "sweep", "Run a grid of scenarios through one subcommand, one row per point");
    sw->add_option("grid", s.grid, "Grid file (JSON): base scenario, command, axes (see docs/cli.md)")->required();
    s.jobs = threads_default;
    sw->add_option("--jobs", s.jobs, "Threads (default: all cores); the rows do not depend on it")
        ->transform(integral_number())
        ->check(CLI::Range(1U, 256U));
    sw->add_option_function<std::string>(
          "--shard", [&s](const std::string& v) { read_shard(v, s); },
          "I/N: run the I-th of N contiguous blocks of points (0-based)")
        ->type_name("I/N");
    sw->add_flag("--resume", s.resume, "Skip the points already in --out (after an interruption)");
    sw->add_option("--out", s.out, "Output file (default: standard output)");
}

Outcome run_sweep_of(const CommandArgs& a, const Scenario* /*none*/) {
    const auto* o = dynamic_cast<const SweepCommandOptions*>(&a);
    if (o == nullptr) throw std::logic_error("run_command: the options are not the sweep's");
    return run_sweep_command(*o);
}

} // namespace

} // namespace commands

Outcome run_sweep_command(const SweepCommandOptions& o) {
    const SweepGrid g = load_grid(o.grid);
    SweepOptions so;
    so.jobs = o.jobs;
    so.resume = o.resume;
    so.out_path = o.out;
    so.shard = o.shard;
    so.shards = o.shards;
    so.progress = o.common.progress;
    const SweepSummary s = run_sweep(g, so);
    Outcome out;
    out.log = fmt::format("massx sweep: {} points in this shard, {} already done, {} ok, {} no solution, "
                          "{} errors, {:g} s\n",
                          s.points, s.skipped, s.ok, s.no_solution, s.error, s.seconds);
    // every point of this run failed: nothing was answered (exit 1), see docs/cli.md
    const std::size_t ran = s.ok + s.no_solution + s.error;
    out.answered = !(ran > 0 && s.ok == 0);
    return out;
}

const Command sweep_command{"sweep", false,
                            commands::setup_of<SweepCommandOptions, commands::declare_sweep>,
                            commands::run_sweep_of, {}};

} // namespace massx
