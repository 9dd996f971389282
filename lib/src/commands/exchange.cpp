// massx exchange: one throw at t_e caught at t_m (paper §1.2–1.3).
#include "internal.hpp"

#include <fmt/format.h>

namespace massx {

namespace commands {

void declare_exchange(CLI::App& app, ExchangeOptions& o, unsigned /*threads*/) {
    auto* c = add_command(app, "exchange", "One throw and catch: dv and the orbits after (1.2-1.3)");
    add_common(*c, o.common, "Scenario file (JSON)");
    add_safety(*c, o.common);
    add_csv(*c, o.common);
    add_time(*c, "--te", o.te, "Throw time, absolute [s] (default: throw.t_e)");
    add_time(*c, "--tm", o.tm, "Catch time, absolute [s] (default: throw.t_m)");
    add_trajectory(*c, o.common,
                   "Write the bodies' motion through the exchange and one period after it (CSV)");
    add_dv(*c, o.dv,
           "The throw as given, not aimed: the payload's velocity relative to the thrower at t_e "
           "[m/s], scenario frame (default: throw.dv); --tm is where the miss is measured, and "
           "the payload is caught within errors.capture_radius");
}

} // namespace commands

Outcome run_exchange(const ExchangeOptions& o, const Scenario& sc) {
    if (!o.common.trajectory.empty()) check_writable(o.common.trajectory);
    const ThrowTimes t = resolve_throw_times(sc, o.te, o.tm);
    const std::optional<Vec3> dv = o.dv.empty() ? sc.throw_spec.dv : commands::dv_option(sc, o.dv);
    const ExchangeResult r = dv ? exchange(sc.problem, t.t_e, t.t_m, *dv, sc.errors.capture_radius)
                                : exchange(sc.problem, t.t_e, t.t_m);
    // the safety block scans 40 samples per revolution of the flight: bounded, as the horizon
    const double T = period(sc.problem.omega);
    if (r.ok() && r.t_m - r.t_e > max_safety_revs * T)
        throw InputError(fmt::format("safety: the flight t_m - t_e = {} s is {:.0f} revolutions, more than the "
                                     "{:g} the safety block searches; shorten it (--tm or throw.t_m)",
                                     r.t_m - r.t_e, (r.t_m - r.t_e) / T, max_safety_revs));
    const ExchangeReport rep = exchange_report(sc, r, o.common.safety_revs);
    Outcome out;
    if (r.ok()) commands::exchange_trajectory_into(out, o.common, sc, r);
    out.warnings = rep.warnings;
    commands::render_into(out, o.common.format(), [&](Format f, nlohmann::ordered_json* j) {
        return render_exchange(sc, rep, f, j);
    });
    if (!r.ok()) {
        out.answered = false;
        out.reason = fmt::format("no throw reaches the catcher at t_m = {} s: {}", t.t_m,
                                 explain(r.thrown.status));
    }
    return out;
}


void check(const ExchangeOptions& o) {
    commands::check_common(o.common);
    commands::check_time("--te", o.te);
    commands::check_time("--tm", o.tm);
}

namespace {
constexpr SweepColumn exchange_columns[] = {
    {"dv_norm", "/throw/dv_norm"}, {"relative_C1", "/after/relative/C/0"},
    {"relative_A", "/after/relative/A"}, {"relative_B", "/after/relative/B"},
    {"drift_per_rev", "/after/relative/drift_per_rev"}, {"dv", "/throw/dv"},
    {"thrower_dv_norm", "/throw/thrower_dv_norm"}, {"catcher_dv_norm", "/throw/catcher_dv_norm"},
    {"min_distance", "/safety/min_distance/distance"},
    {"min_radial_cross_track", "/safety/passive/min_radial_cross_track/distance"}};
} // namespace

const Command exchange_command{
    "exchange", true, commands::setup_of<ExchangeOptions, commands::declare_exchange>,
    commands::run_of<ExchangeOptions, run_exchange>, exchange_columns};

} // namespace massx
