// massx campaign: a sequence of exchanges driven by the scenario's campaign block (campaign.hpp,
// docs/campaign.md). Goal "reshape": the cheapest sequence taking the relative orbit to a target.
#include "internal.hpp"

#include <fmt/format.h>

#include <cmath>

namespace massx {

namespace commands {

void setup_campaign(CLI::App& app, CampaignOptions& o) {
    auto* c = app.add_subcommand(
        "campaign", "A sequence of exchanges, the payload going back and forth: the campaign block's goal");
    add_common(*c, o.common, "Scenario file (JSON) with a campaign block");
    add_trajectory(*c, o.common,
                   "Write both satellites, the payload in flight and the relative motion from the "
                   "epoch to one period after the last catch (CSV, as for exchange)");
}

} // namespace commands

namespace {

using json = nlohmann::ordered_json;

const char* satellite(int i) { return i == 0 ? "thrower" : "catcher"; }

json vec(const Vec3& v) { return json::array({v[0], v[1], v[2]}); }

json orbit_json(const Constants& c) {
    const Shape s = shape(c);
    json cj = json::array();
    for (int i = 0; i < 6; ++i) cj.push_back(c[i]);
    return {{"C", cj}, {"A", s.A}, {"B", s.B}, {"drift_per_rev", s.drift_per_rev}};
}

json sequence_json(const Scenario& sc, const CampaignFlight& f) {
    json seq = json::array();
    for (const CampaignStep& st : f.steps) {
        const ExchangeResult& r = st.result;
        seq.push_back({{"from", satellite(st.from)}, {"to", satellite(st.to)}, {"t_e", r.t_e},
                       {"t_m", r.t_m}, {"flight_time", r.t_m - r.t_e},
                       {"dv", vec(from_paper(r.thrown.dv, sc.frame))}, {"dv_norm", r.thrown.dv.norm()},
                       {"dv_from", vec(from_paper(st.dv_from, sc.frame))},
                       {"dv_to", vec(from_paper(st.dv_to, sc.frame))}, {"after", orbit_json(st.after)}});
    }
    return seq;
}

/// Σ|Δv| of each satellite's own velocity changes over the campaign, m/s.
std::pair<double, double> satellite_dv(const CampaignFlight& f) {
    double dv[2] = {0.0, 0.0};
    for (const CampaignStep& st : f.steps) {
        dv[st.from] += st.dv_from.norm();
        dv[st.to] += st.dv_to.norm();
    }
    return {dv[0], dv[1]};
}

/// The limits and the target a candidate breaks, with by how much.
json violations_json(const CampaignCheck& c, double tolerance) {
    json v = json::array();
    auto add = [&](const char* what, double amount, const char* unit, bool broken) {
        if (broken) v.push_back({{"constraint", what}, {"amount", amount}, {"unit", unit}});
    };
    add("target", c.residual, "m", c.residual > tolerance);
    add("min_gap", c.gap_short, "s", c.gap_short > campaign_time_slack);
    add("flight_time", c.flight_out, "s", c.flight_out > campaign_time_slack);
    add("horizon", c.horizon_out, "s", c.horizon_out > campaign_time_slack);
    add("max_throw_speed", c.speed_excess, "m/s", c.speed_excess > 0.0);
    if (!c.flown) v.push_back({{"constraint", "throw"}, {"amount", 0.0}, {"unit", ""}});
    return v;
}

std::string orbit_text(const Constants& c) {
    const Shape s = shape(c);
    return fmt::format("A = {:.6f} m, B = {:.6f} m, drift = {:.3e} m/rev", s.A, s.B, s.drift_per_rev);
}

} // namespace

Outcome run_campaign(const CampaignOptions& o, const Scenario& sc) {
    if (!sc.campaign)
        throw InputError(sc.source + ": /campaign: required by campaign (the goal, its target and "
                                     "limits; docs/campaign.md)");
    if (!o.common.trajectory.empty()) check_writable(o.common.trajectory);
    const CampaignSpec& cs = *sc.campaign;
    const ReshapeResult r = reshape(sc.problem, cs.target, cs.limits, cs.options);
    const CampaignFlight& f = r.best.flight;
    const double tol = cs.options.tolerance;
    const CampaignLimits& l = cs.limits;
    if (!o.common.trajectory.empty() && f.ok) {
        // 400 samples per period, coarser for long spans: at most about 2e5 per body
        const double per = period(sc.problem.omega);
        const double end = (f.steps.empty() ? sc.problem.epoch : f.steps.back().result.t_m) + per;
        const double step = std::max(per / 400.0, (end - sc.problem.epoch) / 2e5);
        std::string csv = fmt::format(
            "# massx campaign trajectory of scenario {}; frame {}; units: t [s], position [m], "
            "velocity [m/s]\n# events:", sc.name, frame_name(sc.frame));
        for (const CampaignStep& st : f.steps)
            csv += fmt::format(" {} throws at {:.17g} s, {} catches at {:.17g} s;", satellite(st.from),
                               st.result.t_e, satellite(st.to), st.result.t_m);
        csv += " body relative = thrower - catcher\nt,body,x,y,z,vx,vy,vz\n";
        for (const BodySample& b : campaign_trajectory(sc.problem, f, step)) {
            const State x = from_paper(b.state, sc.frame);
            csv += fmt::format("{:.17g},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", b.t,
                               b.body, x[0], x[1], x[2], x[3], x[4], x[5]);
        }
        write_file_atomically(o.common.trajectory, csv);
    }
    Outcome out;
    out.warnings = sc.warnings;
    const auto [dv0, dv1] = satellite_dv(f);
    const double m0 = sc.problem.thrower.mass + sc.problem.payload_mass, m1 = sc.problem.catcher.mass;
    const double prop0 = propellant_mass(m0, dv0, cs.isp), prop1 = propellant_mass(m1, dv1, cs.isp);

    json j{{"scenario", sc.name}, {"frame", std::string(frame_name(sc.frame))},
           {"warnings", json::array()}};
    for (const Warning& w : out.warnings)
        j["warnings"].push_back({{"quantity", w.quantity}, {"value", w.value}, {"threshold", w.threshold},
                                 {"message", w.message}});
    j["goal"] = cs.goal;
    j["model"] = cs.model;
    json target{{"A", cs.target.A}, {"B", cs.target.B}, {"drift_per_rev", 0.0}, {"tolerance", tol}};
    if (cs.target.phi) target["phi_deg"] = *cs.target.phi * 180.0 / pi;
    if (cs.target.psi) target["psi_deg"] = *cs.target.psi * 180.0 / pi;
    j["target"] = target;
    json limits{{"max_exchanges", cs.options.max_exchanges}, {"min_gap", l.min_gap},
                {"flight_time", json::array({l.flight_lo, l.flight_hi})}, {"horizon", l.horizon}};
    if (std::isfinite(l.max_throw_speed)) limits["max_throw_speed"] = l.max_throw_speed;
    j["limits"] = limits;
    j["initial"] = orbit_json(f.initial);
    j["met"] = r.found;
    if (!r.found) j["reason"] = r.reason;
    j["sequence"] = sequence_json(sc, f);
    j["total_dv"] = f.total_dv;
    j["final"] = orbit_json(f.final);
    j["violations"] = violations_json(r.best.check, tol);
    j["propellant_equivalent"] = {{"isp", cs.isp},
                                  {"thrower", {{"dv", dv0}, {"mass", m0}, {"propellant", prop0}}},
                                  {"catcher", {{"dv", dv1}, {"mass", m1}, {"propellant", prop1}}},
                                  {"total", prop0 + prop1}};
    json runners = json::array();
    for (const ReshapeCandidate& c : r.runner_ups)
        runners.push_back({{"total_dv", c.flight.total_dv}, {"sequence", sequence_json(sc, c.flight)}});
    j["runner_ups"] = runners;
    json notes = json::array();
    for (const std::string& n : r.notes) notes.push_back(n);
    j["search"] = {{"starts", r.starts}, {"local_solves", r.local_solves},
                   {"evaluations", r.evaluations}, {"notes", notes}};

    std::string text = fmt::format(
        "{}: campaign {} ({}), target A = {} m, B = {} m{}{}, no drift (tolerance {:g} m)\n"
        "  before: {}\n",
        sc.name, cs.goal, cs.model, cs.target.A, cs.target.B,
        cs.target.phi ? fmt::format(", phi = {:.6g} deg", *cs.target.phi * 180.0 / pi) : "",
        cs.target.psi ? fmt::format(", psi = {:.6g} deg", *cs.target.psi * 180.0 / pi) : "", tol,
        orbit_text(f.initial));
    if (f.steps.empty()) text += "  no exchange\n";
    else
        text += fmt::format("  {:>2} {:<18} {:>12} {:>12} {:>10} {:>10} {:>16} {:>16}  {}\n", "#",
                            "throws", "t_e [s]", "t_m [s]", "flight [s]", "|dv| [m/s]",
                            "thrower dv [m/s]", "catcher dv [m/s]", "orbit after");
    for (std::size_t i = 0; i < f.steps.size(); ++i) {
        const CampaignStep& st = f.steps[i];
        const ExchangeResult& x = st.result;
        const double d0 = (st.from == 0 ? st.dv_from : st.dv_to).norm();
        const double d1 = (st.from == 1 ? st.dv_from : st.dv_to).norm();
        text += fmt::format("  {:>2} {:<18} {:>12.3f} {:>12.3f} {:>10.3f} {:>10.6f} {:>16.6f} {:>16.6f}  {}\n",
                            i + 1, fmt::format("{} -> {}", satellite(st.from), satellite(st.to)), x.t_e,
                            x.t_m, x.t_m - x.t_e, x.thrown.dv.norm(), d0, d1, orbit_text(st.after));
    }
    text += fmt::format("  total throw speed {:.6f} m/s; goal {}\n", f.total_dv,
                        r.found ? fmt::format("met (largest residual {:.2e} m)", r.best.check.residual)
                                : "NOT met: " + r.reason);
    text += fmt::format("  propellant equivalent (Isp {} s): thrower {:.6f} kg for {:.6f} m/s, catcher "
                        "{:.6f} kg for {:.6f} m/s, total {:.6f} kg\n",
                        cs.isp, prop0, dv0, prop1, dv1, prop0 + prop1);
    for (const ReshapeCandidate& c : r.runner_ups) {
        std::string times;
        for (const ExchangeTimes& t : c.times) times += fmt::format(" [{:.1f}, {:.1f}]", t.t_e, t.t_m);
        text += fmt::format("  runner-up: {:.6f} m/s, {} exchange{}:{}\n", c.flight.total_dv,
                            c.times.size(), c.times.size() == 1 ? "" : "s", times);
    }
    for (const std::string& n : r.notes) text += "  note: " + n + "\n";
    text += fmt::format("  search: {} grid starts, {} local solves, {} evaluations\n", r.starts,
                        r.local_solves, r.evaluations);
    if (!r.found) {
        out.answered = false;
        out.reason = r.reason;
    }
    if (o.common.format() == Format::json) out.json = std::move(j);
    else out.text = std::move(text);
    return out;
}

} // namespace massx
