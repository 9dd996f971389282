// massx optimize: the best drift-stopping throw in the scenario's search window (paper §3).
#include "internal.hpp"

#include <fmt/format.h>

namespace massx {

namespace commands {

const ChoiceRule& objective_rule() {
    static const ChoiceRule r{{"closest", "min-dv", "min-time"}};
    return r;
}

void declare_optimize(CLI::App& app, OptimizeOptions& o, unsigned /*threads*/) {
    auto* c = add_command(app, "optimize",
                          "Best drift-stopping throw in the scenario's search window (paper 3)");
    c->add_option("objective", o.objective,
                  "closest: (Abar - A)^2 + (Bbar - B)^2 [m^2]; min-dv: |dv|^2 [(m/s)^2]; "
                  "min-time: t_m - t_e [s]")
        ->required()
        ->check(objective_rule().validator());
    c->add_option("scenario", o.common.scenario,
                  "Scenario file (JSON); its search block is the window")
        ->required();
    c->add_flag("--json", o.common.json, "Print JSON");
    add_trajectory(*c, o.common, "Write the best throw's trajectory (CSV, as for exchange)");
    add_safety(*c, o.common);
    add_csv(*c, o.common);
}

} // namespace commands

Outcome run_optimize(const OptimizeOptions& o, const Scenario& sc) {
    if (!o.common.trajectory.empty()) check_writable(o.common.trajectory);
    const auto objective = parse_objective(o.objective);
    if (!objective) throw InputError("objective: \"" + o.objective + "\" is not closest, min-dv or min-time");
    const bool from_file = sc.search.t_e || sc.search.flight_time || sc.search.max_throw_speed ||
                           sc.search.min_separation;
    SearchWindow w = scenario_window(sc);
    w.separation_revs = o.common.safety_revs;
    if (w.min_separation && w.separation_revs > max_separation_revs)
        throw InputError(fmt::format("--safety-revs {}: search.min_separation holds over at most {} "
                                     "revolutions after the catch; ask for fewer",
                                     w.separation_revs, max_separation_revs)); // the bound holds over the horizon the safety block shows
    const OptimizeReport rep = optimize_report(sc, optimize(sc.problem, *objective, w),
                                               from_file ? "scenario" : "default", o.common.safety_revs);
    const OptimizeResult& r = rep.result;
    Outcome out;
    if (!r.optima.empty()) commands::exchange_trajectory_into(out, o.common, sc, r.optima.front().exchange);
    out.warnings = rep.warnings;
    commands::render_into(out, o.common.format(), [&](Format f, nlohmann::ordered_json* j) {
        return render_optimize(sc, rep, f, j);
    });
    if (r.status != OptimizeStatus::ok) {
        out.answered = false;
        out.reason = r.reason;
    }
    return out;
}


void check(const OptimizeOptions& o) {
    commands::check_common(o.common);
    commands::refuse("objective", commands::objective_rule().message(o.objective));
}

namespace {
constexpr SweepColumn optimize_columns[] = {
    {"t_e", "/best/t_e"}, {"t_m", "/best/t_m"}, {"flight_time", "/best/flight_time"},
    {"dv_norm", "/best/dv_norm"}, {"value", "/best/value"}, {"active_bounds", "/best/active_bounds"},
    {"dv", "/best/dv"}, {"thrower_dv_norm", "/best/thrower_dv_norm"},
    {"catcher_dv_norm", "/best/catcher_dv_norm"},
    {"min_distance", "/best/safety/min_distance/distance"},
    {"min_radial_cross_track", "/best/safety/passive/min_radial_cross_track/distance"}};
} // namespace

const Command optimize_command{
    "optimize", true, commands::setup_of<OptimizeOptions, commands::declare_optimize>,
    commands::run_of<OptimizeOptions, run_optimize>, optimize_columns};

} // namespace massx
