// massx command-line front end: parses arguments, reads a scenario, calls the library, prints.
// Exit codes: 0 success, 1 a valid question with no answer, 2 bad input or usage, 3 internal.

#include "massx/drift_stop.hpp"
#include "massx/report.hpp"
#include "massx/scenario.hpp"
#include "massx/sweep.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include <unistd.h>

namespace {

enum Exit : int { ok = 0, no_answer = 1, bad_input = 2, internal = 3 };

struct Common {
    std::string scenario;
    bool json = false;
};

massx::Format format_of(bool json, bool csv = false) {
    return json ? massx::Format::json : csv ? massx::Format::csv : massx::Format::text;
}

std::optional<double> opt(CLI::Option* o, double v) {
    return o->count() ? std::optional<double>(v) : std::nullopt;
}

/// The report on standard output, flushed before anything goes to standard error.
void print(const std::string& s) {
    std::fwrite(s.data(), 1, s.size(), stdout);
    std::fflush(stdout);
}

std::string num(double v) {
    std::ostringstream o;
    o.precision(17);
    o << v;
    return o.str();
}

/// Writes the trajectory file when a path was given (atomically).
void write_trajectory(const std::string& path, const massx::Scenario& sc,
                      const massx::ExchangeResult& r) {
    if (path.empty()) return;
    // 400 samples per period, coarser for long spans: at most about 2e5 per body
    const double span = r.t_m + massx::period(sc.problem.omega) - std::min(sc.problem.epoch, r.t_e);
    const double step = std::max(massx::period(sc.problem.omega) / 400.0, span / 2e5);
    massx::write_file_atomically(
        path, massx::render_trajectory(sc, r, massx::exchange_trajectory(sc.problem, r, step)));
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

    // propagate
    auto* prop = app.add_subcommand("propagate", "Propagate one satellite's CW orbit (paper 1.1)");
    Common prop_c;
    std::string body = "thrower";
    double to = 0.0, step = 0.0;
    bool csv = false;
    prop->add_option("scenario", prop_c.scenario, "Scenario file (JSON)")->required();
    prop->add_option("--body", body, "Which satellite: thrower or catcher")
        ->check(CLI::IsMember({"thrower", "catcher"}));
    auto* to_opt = prop->add_option("--to", to, "End time, absolute [s] (default: epoch + 1 period)");
    auto* step_opt =
        prop->add_option("--step", step, "Sampling step [s] (default: 1/24 period)");
    auto* pj = prop->add_flag("--json", prop_c.json, "Print JSON");
    prop->add_flag("--csv", csv, "Print CSV")->excludes(pj);

    // exchange
    auto* exch = app.add_subcommand("exchange", "One throw and catch: dv and the orbits after (1.2-1.3)");
    Common ex_c;
    double ex_te = 0.0, ex_tm = 0.0;
    exch->add_option("scenario", ex_c.scenario, "Scenario file (JSON)")->required();
    auto* ex_te_o = exch->add_option("--te", ex_te, "Throw time, absolute [s] (default: throw.t_e)");
    auto* ex_tm_o = exch->add_option("--tm", ex_tm, "Catch time, absolute [s] (default: throw.t_m)");
    exch->add_flag("--json", ex_c.json, "Print JSON");
    std::string ex_traj, ds_traj, op_traj;
    exch->add_option("--trajectory", ex_traj,
                     "Write the bodies' motion through the exchange and one period after it (CSV)");

    // solve-drift-stop
    auto* ds = app.add_subcommand("solve-drift-stop",
                                  "Catch times that stop the relative drift (2.1) or close both orbits (2.2)");
    Common ds_c;
    int roots = 3;
    double window = 0.0, ds_te = 0.0;
    bool both = false;
    ds->add_option("scenario", ds_c.scenario, "Scenario file (JSON)")->required();
    ds->add_option("--roots", roots, "How many roots, in increasing t_m (default 3)")
        ->check(CLI::Range(1, 1000));
    auto* win_o = ds->add_option("--window", window,
                                 "Longest flight time t_m - t_e searched [s] (default: "
                                 "search.flight_time's upper bound, else until --roots are found)");
    auto* ds_te_o = ds->add_option("--te", ds_te, "Throw time, absolute [s] (default: throw.t_e, else epoch)");
    ds->add_flag("--both-closed", both, "Close both orbits in the frame (paper 2.2)");
    ds->add_flag("--json", ds_c.json, "Print JSON");
    ds->add_option("--trajectory", ds_traj, "Write the first root's trajectory (CSV, as for exchange)");

    // optimize
    auto* opt_cmd = app.add_subcommand("optimize", "Best drift-stopping throw in the scenario's search window (paper 3)");
    Common op_c;
    std::string objective;
    opt_cmd->add_option("objective", objective,
                        "closest: (Abar - A)^2 + (Bbar - B)^2 [m^2]; min-dv: |dv|^2 [(m/s)^2]; "
                        "min-time: t_m - t_e [s]")
        ->required()
        ->check(CLI::IsMember({"closest", "min-dv", "min-time"}));
    opt_cmd->add_option("scenario", op_c.scenario, "Scenario file (JSON); its search block is the window")
        ->required();
    opt_cmd->add_flag("--json", op_c.json, "Print JSON");
    opt_cmd->add_option("--trajectory", op_traj, "Write the best throw's trajectory (CSV, as for exchange)");

    // error-budget
    auto* eb = app.add_subcommand("error-budget", "How precise the throw must be (paper 4)");
    Common eb_c;
    double eb_te = 0.0, eb_tm = 0.0;
    std::string plan;
    std::uint64_t samples = 0, seed = 0;
    unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    eb->add_option("scenario", eb_c.scenario, "Scenario file (JSON); its errors block sets R and the Monte Carlo")
        ->required();
    auto* eb_te_o = eb->add_option("--te", eb_te, "Planned throw time, absolute [s]");
    auto* eb_tm_o = eb->add_option("--tm", eb_tm, "Planned catch time, absolute [s]");
    auto* plan_o = eb->add_option("--plan", plan,
                                  "Plan the throw first: drift-stop (first root at t_e), closest, "
                                  "min-dv or min-time (optimize over the search window)")
                       ->check(CLI::IsMember({"drift-stop", "closest", "min-dv", "min-time"}));
    plan_o->excludes(eb_tm_o);
    auto* samples_o = eb->add_option("--samples", samples, "Monte Carlo samples (default: errors.samples)")
                          ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{20000000}));
    auto* seed_o = eb->add_option("--seed", seed, "Monte Carlo seed (default: errors.seed)");
    eb->add_option("--threads", threads, "Monte Carlo threads (default: all cores); results do not depend on it")
        ->check(CLI::Range(1u, 64u));
    eb->add_flag("--json", eb_c.json, "Print JSON");

    // sweep
    auto* sw = app.add_subcommand("sweep", "Run a grid of scenarios through one subcommand, one row per point");
    std::string grid_path, sw_out, shard;
    unsigned jobs = std::max(1u, std::thread::hardware_concurrency());
    bool resume = false;
    sw->add_option("grid", grid_path, "Grid file (JSON): base scenario, command, axes (see README)")->required();
    sw->add_option("--jobs", jobs, "Threads (default: all cores); the rows do not depend on it")
        ->check(CLI::Range(1u, 256u));
    sw->add_option("--shard", shard, "I/N: run the I-th of N contiguous blocks of points (0-based)");
    sw->add_flag("--resume", resume, "Skip the points already in --out (after an interruption)");
    sw->add_option("--out", sw_out, "Output file (default: standard output)");

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        (void)app.exit(e);
        return Exit::bad_input;
    }

    try {
        using namespace massx;
        if (*prop) {
            const Scenario sc = load_scenario(prop_c.scenario);
            const ExchangeProblem& p = sc.problem;
            const Body& b = body == "catcher" ? p.catcher : p.thrower;
            const double per = period(p.omega);
            const double t_end = to_opt->count() ? to : p.epoch + per;
            const double dt = step_opt->count() ? step : per / 24.0;
            if (!std::isfinite(t_end) || !(t_end >= p.epoch) || t_end - p.epoch > max_window_periods * per)
                throw InputError("--to: must be a finite time from the epoch " + num(p.epoch) +
                                 " s to at most " + num(max_window_periods) + " periods after it, got " +
                                 num(t_end));
            if (!std::isfinite(dt) || !(dt > 0.0))
                throw InputError("--step: must be a positive number of seconds, got " + num(dt));
            if ((t_end - p.epoch) / dt + 1.0 > static_cast<double>(max_samples))
                throw InputError("--step: " + num(dt) + " s is too small for this span, at most " +
                                 std::to_string(max_samples) + " samples");
            const auto states = sample_trajectory(b.state, p.epoch, p.epoch, t_end, dt, p.omega);
            print(render_propagate(sc, body, constants_from_state(b.state, p.epoch, p.omega), states,
                                   format_of(prop_c.json, csv)));
            return Exit::ok;
        }
        if (*exch) {
            if (!ex_traj.empty()) check_writable(ex_traj);
            const Scenario sc = load_scenario(ex_c.scenario);
            const ThrowTimes t = resolve_throw_times(sc, opt(ex_te_o, ex_te), opt(ex_tm_o, ex_tm));
            const ExchangeResult r = exchange(sc.problem, t.t_e, t.t_m);
            if (r.ok()) write_trajectory(ex_traj, sc, r);
            const auto warnings = exchange_warnings(sc, r);
            print(render_exchange(sc, r, warnings, format_of(ex_c.json)));
            std::cerr << warning_lines(warnings);
            if (!r.ok()) {
                std::cerr << "massx exchange: no throw reaches the catcher at t_m = " << t.t_m
                          << " s: " << explain(r.thrown.status) << "\n";
                return Exit::no_answer;
            }
            return Exit::ok;
        }
        if (*ds) {
            if (!ds_traj.empty()) check_writable(ds_traj);
            const Scenario sc = load_scenario(ds_c.scenario);
            const double t_e = resolve_throw_time(sc, opt(ds_te_o, ds_te));
            const DriftStopRequest q = drift_stop_request(
                sc, static_cast<std::size_t>(roots), opt(win_o, window));
            const DriftStopResult r = both ? solve_both_closed(sc.problem, t_e, q.options)
                                           : solve_drift_stop(sc.problem, t_e, q.options);
            std::vector<Warning> warnings = sc.warnings;
            for (std::size_t i = 0; i < r.solutions.size(); ++i)
                for (Warning& wn : cw_validity(sc.problem, r.solutions[i], sc.orbit_radius,
                                               "root " + std::to_string(i + 1) + ": "))
                    warnings.push_back(std::move(wn));
            if (!r.solutions.empty()) write_trajectory(ds_traj, sc, r.solutions.front());
            print(render_drift_stop(sc, r, q, both, warnings, format_of(ds_c.json)));
            std::cerr << warning_lines(warnings);
            if (r.status != DriftStopStatus::ok) {
                std::cerr << "massx solve-drift-stop: " << r.reason << "\n";
                return Exit::no_answer;
            }
            return Exit::ok;
        }
        if (*opt_cmd) {
            if (!op_traj.empty()) check_writable(op_traj);
            const Scenario sc = load_scenario(op_c.scenario);
            const bool from_file = sc.search.t_e || sc.search.flight_time || sc.search.max_throw_speed;
            const OptimizeResult r =
                optimize(sc.problem, *parse_objective(objective), scenario_window(sc));
            if (!r.optima.empty()) write_trajectory(op_traj, sc, r.optima.front().exchange);
            const auto warnings = r.optima.empty() ? sc.warnings
                                                   : exchange_warnings(sc, r.optima.front().exchange);
            print(render_optimize(sc, r, from_file ? "scenario" : "default", warnings,
                                  format_of(op_c.json)));
            std::cerr << warning_lines(warnings);
            if (r.status != OptimizeStatus::ok) {
                std::cerr << "massx optimize: " << r.reason << "\n";
                return Exit::no_answer;
            }
            return Exit::ok;
        }
        if (*eb) {
            Scenario sc = load_scenario(eb_c.scenario);
            if (samples_o->count()) sc.errors.samples = samples;
            if (seed_o->count()) sc.errors.seed = seed;
            ThrowTimes t{};
            std::string source = "scenario";
            if (plan_o->count()) {
                source = plan;
                if (plan != "drift-stop" && eb_te_o->count())
                    throw InputError("--te: applies to --plan drift-stop only; the optimising plans "
                                     "take the scenario's search window");
                const PlannedThrow pt = plan_throw(
                    sc.problem, plan, resolve_throw_time(sc, opt(eb_te_o, eb_te)),
                    drift_stop_request(sc, 1, std::nullopt).options, scenario_window(sc));
                if (!pt.ok) {
                    std::cerr << "massx error-budget: --plan " << plan << ": " << pt.reason << "\n";
                    return Exit::no_answer;
                }
                t = {pt.t_e, pt.t_m};
            } else {
                if (eb_te_o->count() || eb_tm_o->count()) source = "options";
                t = resolve_throw_times(sc, opt(eb_te_o, eb_te), opt(eb_tm_o, eb_tm));
            }
            const ExchangeResult ex = exchange(sc.problem, t.t_e, t.t_m);
            if (!ex.ok()) {
                std::cerr << "massx error-budget: no throw reaches the catcher at t_m = " << t.t_m
                          << " s: " << explain(ex.thrown.status) << "\n";
                return Exit::no_answer;
            }
            ErrorBudget b = error_budget(sc.problem, t.t_e, t.t_m, sc.errors.capture_radius);
            std::vector<Warning> warnings = exchange_warnings(sc, ex);
            if (sc.has_errors || samples_o->count()) {
                b.monte_carlo = monte_carlo(sc.problem, t.t_e, t.t_m, sc.errors, threads);
                if (!has_error_source(sc.errors))
                    warnings.push_back(no_error_source_warning(sc.errors.samples));
            }
            print(render_error_budget(sc, b, source, warnings, format_of(eb_c.json)));
            std::cerr << warning_lines(warnings);
            return Exit::ok;
        }
        if (*sw) {
            const SweepGrid g = load_grid(grid_path);
            SweepOptions so;
            so.jobs = jobs;
            so.resume = resume;
            so.out_path = sw_out;
            so.progress = ::isatty(STDERR_FILENO) != 0;
            if (!shard.empty()) {
                const auto slash = shard.find('/');
                try {
                    if (slash == std::string::npos) throw std::invalid_argument("no /");
                    std::size_t used = 0;
                    so.shard = std::stoul(shard.substr(0, slash), &used);
                    if (used != slash) throw std::invalid_argument("junk");
                    so.shards = std::stoul(shard.substr(slash + 1), &used);
                    if (used != shard.size() - slash - 1) throw std::invalid_argument("junk");
                } catch (const std::exception&) {
                    throw InputError("--shard: expected I/N with integers, got \"" + shard + "\"");
                }
            }
            const SweepSummary s = run_sweep(g, so);
            std::cerr << "massx sweep: " << s.points << " points in this shard, " << s.skipped
                      << " already done, " << s.ok << " ok, " << s.no_solution << " no solution, "
                      << s.error << " errors, " << s.seconds << " s\n";
            return Exit::ok;
        }
    } catch (const std::invalid_argument& e) {
        std::cerr << "massx: error: " << e.what() << "\n";
        return Exit::bad_input;
    } catch (const std::exception& e) {
        std::cerr << "massx: internal error: " << e.what() << "\n";
        return Exit::internal;
    }
    return Exit::internal;
} catch (const std::exception& e) { // building the command line itself failed
    std::cerr << "massx: internal error: " << e.what() << "\n";
    return Exit::internal;
} catch (...) {
    std::cerr << "massx: internal error\n";
    return Exit::internal;
}
