// massx propagate: one satellite's CW orbit, sampled (paper §1.1).
#include "internal.hpp"

#include <fmt/format.h>

#include <cmath>

namespace massx {

namespace commands {

const ChoiceRule& body_rule() {
    static const ChoiceRule r{{"thrower", "catcher"}};
    return r;
}

void declare_propagate(CLI::App& app, PropagateOptions& o, unsigned /*threads*/) {
    auto* c = add_command(app, "propagate", "Propagate one satellite's CW orbit (paper 1.1)");
    c->add_option("scenario", o.common.scenario, "Scenario file (JSON)")->required();
    c->add_option("--body", o.body, "Which satellite: thrower or catcher")
        ->check(body_rule().validator());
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


void check(const PropagateOptions& o) {
    commands::check_common(o.common);
    commands::refuse("--body", commands::body_rule().message(o.body));
    commands::check_time("--to", o.to);
    if (o.step) commands::refuse("--step", commands::positive_message(*o.step, commands::shown(*o.step)));
}

namespace {
constexpr SweepColumn propagate_columns[] = {
    {"C1", "/C/0"}, {"A", "/A"}, {"B", "/B"}, {"drift_per_rev", "/drift_per_rev"}};
} // namespace

const Command propagate_command{
    "propagate", true, commands::setup_of<PropagateOptions, commands::declare_propagate>,
    commands::run_of<PropagateOptions, run_propagate>, propagate_columns};

} // namespace massx
