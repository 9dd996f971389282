// massx solve-drift-stop: catch times that stop the relative drift (§2.1) or close both orbits (§2.2).
#include "internal.hpp"

#include <cmath>

namespace massx {

namespace commands {

void declare_drift_stop(CLI::App& app, DriftStopCommandOptions& o, unsigned /*threads*/) {
    auto* c = add_command(app, 
        "solve-drift-stop", "Catch times that stop the relative drift (2.1) or close both orbits (2.2)");
    add_common(*c, o.common, "Scenario file (JSON)");
    add_safety(*c, o.common);
    add_csv(*c, o.common);
    c->add_option("--roots", o.roots, "How many roots, in increasing t_m (default 3)")
        ->transform(integral_number())
        ->check(roots_rule().validator());
    add_time(*c, "--window", o.window,
             "Longest flight time t_m - t_e searched [s] (default: search.flight_time's upper "
             "bound, else until --roots are found)");
    add_time(*c, "--te", o.te, "Throw time, absolute [s] (default: throw.t_e, else epoch)");
    c->add_flag("--both-closed", o.both_closed, "Close both orbits in the frame (paper 2.2)");
    add_trajectory(*c, o.common, "Write the first root's trajectory (CSV, as for exchange)");
}

} // namespace commands

Outcome run_drift_stop(const DriftStopCommandOptions& o, const Scenario& sc) {
    if (!o.common.trajectory.empty()) check_writable(o.common.trajectory);
    const double t_e = resolve_throw_time(sc, o.te);
    if (o.window) { // refused here, with the option's name; drift_stop_request's preconditions
        const double lo = sc.search.flight_time ? sc.search.flight_time->lo : 0.0;
        if (!std::isfinite(*o.window) || !(*o.window > 0.0))
            throw InputError(fmt::format("--window: must be a positive number of seconds, got {}", *o.window));
        if (*o.window < lo)
            throw InputError(fmt::format("--window: {} s ends before the scenario's search.flight_time starts ({} s)",
                                         *o.window, lo));
        if (*o.window - lo > max_window_periods * period(sc.problem.omega))
            throw InputError(fmt::format("--window: {} s is longer than {} periods", *o.window, max_window_periods));
    }
    const DriftStopRequest q = drift_stop_request(sc, o.roots, o.window);
    const DriftStopReport rep = drift_stop_report(sc, t_e, q, o.both_closed, o.common.safety_revs);
    const DriftStopResult& r = rep.result;
    Outcome out;
    out.warnings = rep.warnings;
    if (!r.solutions.empty()) commands::exchange_trajectory_into(out, o.common, sc, r.solutions.front());
    commands::render_into(out, o.common.format(), [&](Format f, nlohmann::ordered_json* j) {
        return render_drift_stop(sc, rep, f, j);
    });
    if (r.status != DriftStopStatus::ok) {
        out.answered = false;
        out.reason = r.reason;
    }
    return out;
}


void check(const DriftStopCommandOptions& o) {
    commands::check_common(o.common);
    commands::refuse("--roots", commands::roots_rule().message(o.roots, commands::shown(o.roots)));
    commands::check_time("--window", o.window);
    commands::check_time("--te", o.te);
}

namespace {
constexpr SweepColumn drift_stop_columns[] = {
    {"t_e", "/solutions/0/t_e"}, {"t_m", "/solutions/0/t_m"},
    {"flight_time", "/solutions/0/flight_time"}, {"dv_norm", "/solutions/0/dv_norm"},
    {"relative_A", "/solutions/0/after/relative/A"}, {"relative_B", "/solutions/0/after/relative/B"},
    {"dv", "/solutions/0/dv"}, {"thrower_dv_norm", "/solutions/0/thrower_dv_norm"},
    {"catcher_dv_norm", "/solutions/0/catcher_dv_norm"},
    {"min_distance", "/solutions/0/safety/min_distance/distance"},
    {"min_radial_cross_track", "/solutions/0/safety/passive/min_radial_cross_track/distance"}};
} // namespace

const Command drift_stop_command{
    "solve-drift-stop", true, commands::setup_of<DriftStopCommandOptions, commands::declare_drift_stop>,
    commands::run_of<DriftStopCommandOptions, run_drift_stop>, drift_stop_columns};

} // namespace massx
