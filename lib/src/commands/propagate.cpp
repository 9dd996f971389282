// massx propagate: one satellite's CW orbit, sampled (paper §1.1).
#include "internal.hpp"

#include <fmt/format.h>

#include <cmath>

namespace massx {

namespace commands {

void setup_propagate(CLI::App& app, PropagateOptions& o) {
    auto* c = app.add_subcommand("propagate", "Propagate one satellite's CW orbit (paper 1.1)");
    c->add_option("scenario", o.common.scenario, "Scenario file (JSON)")->required();
    c->add_option("--body", o.body, "Which satellite: thrower or catcher")
        ->check(CLI::IsMember({"thrower", "catcher"}));
    add_time(*c, "--to", o.to, "End time, absolute [s] (default: epoch + 1 period)");
    c->add_option_function<double>("--step", [&o](const double& v) { o.step = v; },
                                   "Sampling step [s] (default: 1/24 period)")
        ->check(positive_number());
    auto* pj = c->add_flag("--json", o.common.json, "Print JSON");
    c->add_flag("--csv", o.common.csv, "Print CSV")->excludes(pj);
    add_revs(*c, o.common);
}

} // namespace commands

Outcome run_propagate(const PropagateOptions& o, const Scenario& sc) {
    const ExchangeProblem& p = sc.problem;
    const Body& b = o.body == "catcher" ? p.catcher : p.thrower;
    const double per = period(p.omega);
    const double t_end = o.to.value_or(p.epoch + per);
    const double dt = o.step.value_or(per / 24.0);
    if (!std::isfinite(t_end) || !(t_end >= p.epoch) || t_end - p.epoch > max_window_periods * per)
        throw InputError(fmt::format("--to: must be a finite time from the epoch {} s to at most "
                                     "{} periods after it, got {}",
                                     p.epoch, max_window_periods, t_end));
    if (!std::isfinite(dt) || !(dt > 0.0))
        throw InputError(fmt::format("--step: must be a positive number of seconds, got {}", dt));
    if ((t_end - p.epoch) / dt + 1.0 > static_cast<double>(max_samples))
        throw InputError(fmt::format("--step: {} s is too small for this span, at most {} samples",
                                     dt, max_samples));
    const auto states = sample_trajectory(b.state, p.epoch, p.epoch, t_end, dt, p.omega);
    const Constants c = constants_from_state(b.state, p.epoch, p.omega);
    Outcome out;
    out.warnings = sc.warnings;
    commands::render_into(out, o.common.format(), [&](Format f, nlohmann::ordered_json* j) {
        return render_propagate(sc, o.body, c, states, f, j);
    });
    return out;
}

} // namespace massx
