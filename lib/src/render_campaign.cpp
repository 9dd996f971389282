// Rendering the campaign subcommand's reports (reports.hpp's ReshapeReport and KeepReport) and
// their trajectory files: formatting only.
#include "massx/report.hpp"

#include "render_util.hpp"

#include <fmt/format.h>

#include <cmath>

namespace massx {

using render::consts;
using render::json;
using render::satellite;
using render::vec;

namespace {

json sequence_json(const Scenario& sc, const CampaignFlight& f) {
    json seq = json::array();
    for (const CampaignStep& st : f.steps) {
        const ExchangeResult& r = st.result;
        seq.push_back({{"from", satellite(st.from)}, {"to", satellite(st.to)}, {"t_e", r.t_e},
                       {"t_m", r.t_m}, {"flight_time", r.t_m - r.t_e},
                       {"dv", vec(from_paper(r.thrown.dv, sc.frame))}, {"dv_norm", r.thrown.dv.norm()},
                       {"dv_from", vec(from_paper(st.dv_from, sc.frame))},
                       {"dv_to", vec(from_paper(st.dv_to, sc.frame))},
                       {"after", render::orbit_summary_json(st.after)}});
    }
    return seq;
}

json truth_sequence_json(const Scenario& sc, const TruthCampaign& tc) {
    json seq = json::array();
    for (const TruthCampaignStep& x : tc.steps)
        seq.push_back({{"from", satellite(x.from)}, {"to", satellite(x.to)}, {"t_e", x.t_e}, {"t_m", x.t_m},
                       {"flight_time", x.t_m - x.t_e}, {"dv", vec(from_paper(x.dv, sc.frame))},
                       {"dv_norm", x.dv.norm()}, {"dv_inertial", vec(x.dv_inertial)},
                       {"miss_norm", x.retarget.miss_norm}, {"retarget_iterations", x.retarget.iterations},
                       {"cw", {{"t_e", x.t_e_cw}, {"t_m", x.t_m_cw}, {"dv", vec(from_paper(x.dv_cw, sc.frame))},
                               {"dv_norm", x.dv_cw.norm()}}},
                       {"after", {{"C", consts(x.after)}, {"A", x.A}, {"B", x.B}, {"drift_per_rev", x.drift_per_rev}}}});
    return seq;
}

std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
}

json reach_json(const TruthReach& r) {
    json conditions = json::array();
    for (const TruthReachCondition& c : r.conditions)
        conditions.push_back({{"name", c.name}, {"value", c.value}, {"tolerance", c.tolerance}});
    json j{{"reached", r.reached}, {"moved", r.moved}, {"conditions", conditions}, {"steps", r.steps},
           {"flights", r.flights}};
    if (!r.blocked.empty()) j["blocked_by"] = r.blocked;
    if (r.verified)
        j["flown_again"] = {{"A", r.check_A}, {"B", r.check_B}, {"drift_per_rev", r.check_drift_per_rev}};
    return j;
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

json propellant_json(const Propellant& p) {
    return {{"isp", p.isp},
            {"thrower", {{"dv", p.dv[0]}, {"mass", p.mass[0]}, {"propellant", p.propellant[0]}}},
            {"catcher", {{"dv", p.dv[1]}, {"mass", p.mass[1]}, {"propellant", p.propellant[1]}}},
            {"total", p.total}};
}

std::string propellant_text(const Propellant& p) {
    return fmt::format("  propellant equivalent (Isp {} s): thrower {:.6f} kg for {:.6f} m/s, catcher "
                       "{:.6f} kg for {:.6f} m/s, total {:.6f} kg\n",
                       p.isp, p.propellant[0], p.dv[0], p.propellant[1], p.dv[1], p.total);
}

std::string gravity_words(const TruthModel& m) {
    return fmt::format("{} gravity{}", m.j2 ? "two-body + J2" : "two-body", m.drag ? " + drag" : "");
}

json reshape_json(const Scenario& sc, const ReshapeReport& rep) {
    const CampaignSpec& cs = *sc.campaign;
    const ReshapeResult& r = rep.result;
    const CampaignFlight& f = r.best.flight;
    const CampaignLimits& l = cs.limits;
    json j{{"scenario", sc.name}, {"frame", std::string(frame_name(sc.frame))},
           {"warnings", render::warnings_json(rep.warnings)}};
    j["goal"] = std::string(to_string(cs.goal));
    j["model"] = std::string(to_string(cs.model));
    json target{{"A", cs.target.A}, {"B", cs.target.B}, {"drift_per_rev", 0.0}, {"tolerance", cs.options.tolerance}};
    if (cs.target.phi) target["phi_deg"] = *cs.target.phi * 180.0 / pi;
    if (cs.target.psi) target["psi_deg"] = *cs.target.psi * 180.0 / pi;
    j["target"] = target;
    json limits{{"max_exchanges", cs.options.max_exchanges}, {"min_gap", l.min_gap},
                {"flight_time", json::array({l.flight_lo, l.flight_hi})}, {"horizon", l.horizon}};
    if (std::isfinite(l.max_throw_speed)) limits["max_throw_speed"] = l.max_throw_speed;
    j["limits"] = limits;
    j["initial"] = render::orbit_summary_json(f.initial);
    j["met"] = r.found;
    if (!r.found) j["reason"] = r.reason;
    j["sequence"] = sequence_json(sc, f);
    j["total_dv"] = f.total_dv;
    j["final"] = render::orbit_summary_json(f.final);
    // the model truth: the answer is the truth one, the CW plan under "cw"
    if (rep.truth) {
        const TruthCampaign& tc = *rep.truth;
        const TruthModel& m = *rep.model;
        j["cw"] = {{"sequence", j["sequence"]}, {"total_dv", j["total_dv"]}, {"final", j["final"]}};
        j["sequence"] = truth_sequence_json(sc, tc);
        j["total_dv"] = tc.total_dv;
        j["truth_model"] = {{"gravity", m.j2 ? "j2" : "two-body"}, {"drag", m.drag.has_value()}, {"rtol", m.rtol},
                            {"drift_revs", cs.drift_revs}, {"ok", tc.ok}};
        if (!tc.ok) j["truth_model"]["reason"] = tc.reason;
        if (tc.reach.tried) j["truth_model"]["reach"] = reach_json(tc.reach);
        if (!tc.steps.empty()) {
            const TruthCampaignStep& last = tc.steps.back();
            j["final"] = {{"C", consts(last.after)}, {"A", last.A}, {"B", last.B},
                          {"drift_per_rev", last.drift_per_rev}};
        }
    }
    j["violations"] = violations_json(r.best.check, cs.options.tolerance);
    j["propellant_equivalent"] = propellant_json(rep.propellant);
    json runners = json::array();
    for (const ReshapeCandidate& c : r.runner_ups)
        runners.push_back({{"total_dv", c.flight.total_dv}, {"sequence", sequence_json(sc, c.flight)}});
    j["runner_ups"] = runners;
    json notes = json::array();
    for (const std::string& n : r.notes) notes.push_back(n);
    j["search"] = {{"starts", r.starts}, {"local_solves", r.local_solves},
                   {"evaluations", r.evaluations}, {"notes", notes}};
    if (!rep.oem_error.empty()) j["reason"] = rep.oem_error;
    return j;
}

std::string truth_campaign_text(const CampaignSpec& cs, const TruthModel& m, const TruthCampaign& tc) {
    const TruthReach& r = tc.reach;
    std::string text =
        r.tried ? fmt::format("  in truth ({}), each throw retargeted to hit, then {} solved so that the orbit after "
                              "the last catch is the target (A, B to {} m, the drift over {} revolutions to {} m/rev):\n",
                              gravity_words(m), joined(r.moved), truth_reach_size_tol, cs.drift_revs, retarget_drift_tol)
                : fmt::format("  in truth ({}), each throw retargeted to hit, the last to stop the "
                              "truth drift over {} revolutions:\n",
                              gravity_words(m), cs.drift_revs);
    for (std::size_t i = 0; i < tc.steps.size(); ++i) {
        const TruthCampaignStep& x = tc.steps[i];
        text += fmt::format(
            "  {:>2} {:<18} t_e {:.3f} s ({:+.3f} s), t_m {:.3f} s ({:+.3f} s), |dv| {:.6f} m/s ({:+.2e}), miss "
            "{:.1e} m, after: A = {:.3f} m, B = {:.3f} m, drift = {:.3e} m/rev\n",
            i + 1, fmt::format("{} -> {}", satellite(x.from), satellite(x.to)), x.t_e, x.t_e - x.t_e_cw, x.t_m,
            x.t_m - x.t_m_cw, x.dv.norm(), x.dv.norm() - x.dv_cw.norm(), x.retarget.miss_norm, x.A, x.B,
            x.drift_per_rev);
    }
    // the reach first: a limit that check_truth_limits finds broken after it is the last word
    if (r.verified)
        text += fmt::format("  in truth: target reached in {} Gauss-Newton step{} ({} truth flights); flown again "
                            "from the epoch as one flight: A = {:.4f} m, B = {:.4f} m, drift {:.3e} m/rev\n",
                            r.steps, r.steps == 1 ? "" : "s", r.flights, r.check_A, r.check_B, r.check_drift_per_rev);
    if (tc.ok && !tc.steps.empty())
        text += fmt::format("  in truth: total throw speed {:.6f} m/s; final A = {:.4f} m, B = {:.4f} "
                            "m (target {} m, {} m), drift {:.3e} m/rev\n",
                            tc.total_dv, tc.steps.back().A, tc.steps.back().B, cs.target.A, cs.target.B,
                            tc.steps.back().drift_per_rev);
    else if (!tc.ok)
        text += "  in truth: FAILED: " + tc.reason + "\n";
    return text;
}

std::string reshape_text(const Scenario& sc, const ReshapeReport& rep) {
    const CampaignSpec& cs = *sc.campaign;
    const ReshapeResult& r = rep.result;
    const CampaignFlight& f = r.best.flight;
    std::string text = fmt::format(
        "{}: campaign {} ({}), target A = {} m, B = {} m{}{}, no drift (tolerance {:g} m)\n"
        "  before: {}\n",
        sc.name, to_string(cs.goal), to_string(cs.model), cs.target.A, cs.target.B,
        cs.target.phi ? fmt::format(", phi = {:.6g} deg", *cs.target.phi * 180.0 / pi) : "",
        cs.target.psi ? fmt::format(", psi = {:.6g} deg", *cs.target.psi * 180.0 / pi) : "",
        cs.options.tolerance, orbit_text(f.initial));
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
    text += propellant_text(rep.propellant);
    for (const ReshapeCandidate& c : r.runner_ups) {
        std::string times;
        for (const ExchangeTimes& t : c.times) times += fmt::format(" [{:.1f}, {:.1f}]", t.t_e, t.t_m);
        text += fmt::format("  runner-up: {:.6f} m/s, {} exchange{}:{}\n", c.flight.total_dv,
                            c.times.size(), c.times.size() == 1 ? "" : "s", times);
    }
    for (const std::string& n : r.notes) text += "  note: " + n + "\n";
    text += fmt::format("  search: {} grid starts, {} local solves, {} evaluations\n", r.starts,
                        r.local_solves, r.evaluations);
    if (rep.truth) text += truth_campaign_text(cs, *rep.model, *rep.truth);
    if (!rep.oem_error.empty()) text += "  " + rep.oem_error + "\n";
    return text;
}

json keep_json(const Scenario& sc, const KeepReport& rep) {
    const KeepOptions& k = rep.options;
    const KeepResult& r = rep.result;
    const TruthModel& m = rep.model;
    auto axis = [](const BoxAxis& a) { return json::array({a.lo, a.hi}); };
    json j{{"scenario", sc.name}, {"frame", "catcher's local frame (along_track, cross_track, radial)"},
           {"warnings", render::warnings_json(rep.warnings)}};
    j["goal"] = "keep";
    j["model"] = "truth";
    j["truth_model"] = {{"gravity", m.j2 ? "j2" : "two-body"}, {"drag", m.drag.has_value()}, {"rtol", m.rtol}};
    j["box"] = {{"along_track", axis(k.box.along_track)}, {"cross_track", axis(k.box.cross_track)},
                {"radial", axis(k.box.radial)}};
    j["duration"] = k.duration;
    j["limits"] = {{"max_exchanges", k.max_exchanges}, {"min_gap", k.min_gap}, {"flight_time", json::array({k.flight_lo, k.flight_hi})},
                   {"drift_revs", k.drift_revs}, {"objective", std::string(to_string(k.objective))}};
    if (std::isfinite(k.max_throw_speed)) j["limits"]["max_throw_speed"] = k.max_throw_speed;
    j["met"] = r.held;
    if (!r.held) j["reason"] = r.reason;
    json seq = json::array();
    for (const KeepExchange& x : r.exchanges) {
        const Shape sh = shape(x.after);
        seq.push_back({{"from", satellite(x.from)}, {"to", satellite(x.to)}, {"planned_at", x.planned_at},
                       {"exit_at", x.exit_at}, {"t_e", x.t_e}, {"t_m", x.t_m}, {"flight_time", x.t_m - x.t_e},
                       {"dv", vec(x.dv)}, {"dv_norm", x.dv.norm()}, {"dv_inertial", vec(x.dv_inertial)},
                       {"dv_cw", vec(x.dv_cw)}, {"dv_from", vec(x.dv_from)}, {"dv_to", vec(x.dv_to)},
                       {"miss_norm", x.miss_norm}, {"candidate", x.candidate}, {"box_excess", x.excess},
                       {"after", {{"C", consts(x.after)}, {"A", sh.A}, {"B", sh.B}, {"drift_per_rev", x.drift_per_rev}}}});
    }
    j["sequence"] = seq;
    j["total_dv"] = r.total_dv;
    const Shape sh = shape(rep.final_constants);
    // C, A, B: CW constants of the osculating relative state; the drift: truth's, flown on
    j["final"] = {{"t", r.end}, {"position", vec(rep.final_relative.head<3>())}, {"C", consts(rep.final_constants)},
                  {"A", sh.A}, {"B", sh.B}, {"drift_per_rev", r.final_drift_per_rev},
                  {"holder", satellite(r.holder)}};
    json viol = json::array();
    for (const KeepViolation& v : r.violations)
        viol.push_back({{"t_start", v.t_start}, {"t_end", v.t_end}, {"worst", v.worst}, {"axis", v.axis}});
    j["violations"] = viol;
    j["propellant_equivalent"] = propellant_json(rep.propellant);
    j["search"] = {{"plans", r.plans}, {"retargets", r.retargets}, {"samples", r.samples.size()},
                   {"samples_per_rev", keep_samples_per_rev}};
    if (r.held && !rep.oem_error.empty()) j["reason"] = rep.oem_error;
    return j;
}

std::string keep_text(const Scenario& sc, const KeepReport& rep) {
    const KeepOptions& k = rep.options;
    const KeepResult& r = rep.result;
    const double T = period(rep.model.reference.omega());
    std::string text = fmt::format(
        "{}: campaign keep (truth, {}), {:.2f} days ({:.1f} revolutions)\n"
        "  box (thrower about the catcher, catcher's frame): along-track [{}, {}] m, cross-track [{}, {}] m, "
        "radial [{}, {}] m\n",
        sc.name, gravity_words(rep.model), k.duration / 86400.0, k.duration / T, k.box.along_track.lo,
        k.box.along_track.hi, k.box.cross_track.lo, k.box.cross_track.hi, k.box.radial.lo, k.box.radial.hi);
    text += r.held ? fmt::format("  HELD: no violation in {} samples; {} exchange{}, total throw speed {:.6f} m/s\n",
                                 r.samples.size(), r.exchanges.size(), r.exchanges.size() == 1 ? "" : "s", r.total_dv)
                   : fmt::format("  NOT HELD: {}; {} violation{}, {} exchange{}, total throw speed {:.6f} m/s\n",
                                 r.reason, r.violations.size(), r.violations.size() == 1 ? "" : "s",
                                 r.exchanges.size(), r.exchanges.size() == 1 ? "" : "s", r.total_dv);
    text += fmt::format("  satellites' own velocity changes: thrower {:.6f} m/s, catcher {:.6f} m/s\n",
                        r.satellite_dv[0], r.satellite_dv[1]);
    text += propellant_text(rep.propellant);
    if (!r.exchanges.empty())
        text += fmt::format("  {:>3} {:<18} {:>10} {:>10} {:>9} {:>10} {:>10} {:>10} {:>9} {:>9}\n", "#", "throws",
                            "t_e [d]", "t_m [d]", "flight[s]", "|dv| [m/s]", "miss [m]", "drift[m/r]", "A [m]",
                            "B [m]");
    for (std::size_t i = 0; i < r.exchanges.size(); ++i) {
        const KeepExchange& x = r.exchanges[i];
        text += fmt::format("  {:>3} {:<18} {:>10.4f} {:>10.4f} {:>9.1f} {:>10.6f} {:>10.2e} {:>10.2e} {:>9.2f} {:>9.2f}\n",
                            i + 1, fmt::format("{} -> {}", satellite(x.from), satellite(x.to)), x.t_e / 86400.0,
                            x.t_m / 86400.0, x.t_m - x.t_e, x.dv.norm(), x.miss_norm, x.drift_per_rev, x.A, x.B);
    }
    for (const KeepViolation& v : r.violations)
        text += fmt::format("  violation: {:.1f} s to {:.1f} s, {} by up to {:.3f} m\n", v.t_start, v.t_end, v.axis,
                            v.worst);
    text += fmt::format("  search: {} exchanges planned, {} CW optima retargeted in truth; box checked at {} "
                        "samples per revolution\n",
                        r.plans, r.retargets, keep_samples_per_rev);
    if (r.held && !rep.oem_error.empty()) text += "  " + rep.oem_error + "\n";
    return text;
}

} // namespace

std::string render_campaign(const Scenario& sc, const ReshapeReport& r, Format f, json* out) {
    if (f == Format::json) return render::finish(reshape_json(sc, r), out);
    return reshape_text(sc, r);
}

std::string render_keep(const Scenario& sc, const KeepReport& r, Format f, json* out) {
    if (f == Format::json) return render::finish(keep_json(sc, r), out);
    return keep_text(sc, r);
}

std::string render_campaign_trajectory(const Scenario& sc, const CampaignFlight& f,
                                       const TrajectoryTable& rows) {
    std::string csv = fmt::format(
        "# massx campaign trajectory of scenario {}; frame {}; units: t [s], position [m], "
        "velocity [m/s]\n# events:", sc.name, frame_name(sc.frame));
    for (const CampaignStep& st : f.steps)
        csv += fmt::format(" {} throws at {:.17g} s, {} catches at {:.17g} s;", satellite(st.from),
                           st.result.t_e, satellite(st.to), st.result.t_m);
    csv += " body relative = thrower - catcher\nt,body,x,y,z,vx,vy,vz\n";
    for (const TrajectoryTable::Row& b : rows.rows) {
        const State& x = b.values;
        csv += fmt::format("{:.17g},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", b.t,
                           b.body, x[0], x[1], x[2], x[3], x[4], x[5]);
    }
    return csv;
}

std::string render_keep_trajectory(const Scenario& sc, const KeepReport& rep, const TrajectoryTable& rows) {
    const KeepOptions& k = rep.options;
    const TruthModel& m = rep.model;
    std::string csv = fmt::format(
        "# massx campaign keep trajectory of scenario {}: the thrower's position about the catcher in the "
        "catcher's own frame (truth, {}), m; box along_track [{}, {}], cross_track [{}, {}], "
        "radial [{}, {}]\n# events:",
        sc.name, gravity_words(m), k.box.along_track.lo, k.box.along_track.hi, k.box.cross_track.lo,
        k.box.cross_track.hi, k.box.radial.lo, k.box.radial.hi);
    for (const KeepExchange& x : rep.result.exchanges)
        csv += fmt::format(" {} throws at {:.17g} s, {} catches at {:.17g} s;", satellite(x.from), x.t_e,
                           satellite(x.to), x.t_m);
    csv += "\nt,along_track,cross_track,radial\n";
    for (const TrajectoryTable::Row& s : rows.rows)
        csv += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g}\n", s.t, s.values[0], s.values[1], s.values[2]);
    return csv;
}

} // namespace massx
