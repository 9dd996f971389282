// massx campaign: a sequence of exchanges driven by the scenario's campaign block (campaign.hpp,
// docs/campaign.md). Goal "reshape": the cheapest sequence taking the relative orbit to a target.
#include "internal.hpp"

#include "massx/oem.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

namespace massx {

namespace commands {

void setup_campaign(CLI::App& app, CampaignOptions& o) {
    auto* c = app.add_subcommand(
        "campaign", "A sequence of exchanges, the payload going back and forth: the campaign block's goal");
    add_common(*c, o.common, "Scenario file (JSON) with a campaign block");
    add_trajectory(*c, o.common,
                   "Write both satellites, the payload in flight and the relative motion from the "
                   "epoch to one period after the last catch (CSV, as for exchange)");
    c->add_option("--oem", o.oem,
                  "Write the satellites' and the payload's inertial motion in the truth model (a keep, or "
                  "\"model\": \"truth\") as a CCSDS OEM 2.0 file (KVN, EME2000, UTC from epoch_utc, km and km/s)");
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

json propellant_json(double isp, double dv0, double m0, double dv1, double m1) {
    const double p0 = propellant_mass(m0, dv0, isp), p1 = propellant_mass(m1, dv1, isp);
    return {{"isp", isp},
            {"thrower", {{"dv", dv0}, {"mass", m0}, {"propellant", p0}}},
            {"catcher", {{"dv", dv1}, {"mass", m1}, {"propellant", p1}}},
            {"total", p0 + p1}};
}

std::string propellant_text(const json& pj) {
    return fmt::format("  propellant equivalent (Isp {} s): thrower {:.6f} kg for {:.6f} m/s, catcher "
                       "{:.6f} kg for {:.6f} m/s, total {:.6f} kg\n",
                       pj["isp"].get<double>(), pj["thrower"]["propellant"].get<double>(),
                       pj["thrower"]["dv"].get<double>(), pj["catcher"]["propellant"].get<double>(),
                       pj["catcher"]["dv"].get<double>(), pj["total"].get<double>());
}

json warnings_json(const std::vector<Warning>& ws) {
    json a = json::array();
    for (const Warning& w : ws)
        a.push_back({{"quantity", w.quantity}, {"value", w.value}, {"threshold", w.threshold}, {"message", w.message}});
    return a;
}

/// --oem: the campaign flown again in truth with its samples every 1/40 revolution. When a
/// reported catch misses in that flight (beyond errors.capture_radius: the re-flight differs
/// from the planning flights by millimetres), no file is written and the reason is returned,
/// rather than a file showing another campaign.
std::string write_oem(const CampaignOptions& o, const Scenario& sc, const TruthModel& m,
                      const std::vector<TruthEvent>& ev, double t_end) {
    const double step = period(m.reference.omega()) / 40.0;
    std::vector<EventRecord> flown;
    const auto rows = campaign_states(m, sc.problem, ev, t_end, step, sc.errors.capture_radius, &flown);
    for (std::size_t i = 1; i < flown.size(); i += 2)
        if (!flown[i].happened)
            return fmt::format("--oem: flown again from the epoch, catch {} (t_m = {:.3f} s) misses by {:.3e} m, "
                               "beyond errors.capture_radius = {} m; no OEM written", i / 2 + 1, flown[i].event.t,
                               flown[i].miss_norm, sc.errors.capture_radius);
    write_file_atomically(o.oem, render_oem(sc.name, rows, sc.problem.epoch, sc.epoch_utc.value_or(0.0)));
    return {};
}

/// The goal keep: the formation held in its box in the truth model (keep.hpp).
Outcome run_keep(const CampaignOptions& o, const Scenario& sc, const CampaignSpec& cs) {
    KeepOptions k = *cs.keep;
    k.capture_radius = sc.errors.capture_radius; // a catch merges within it (flight.hpp)
    const TruthModel m = truth_model(sc);
    const Vec3 rho_start = initial_relative_position(m, sc.problem); // keep()'s precondition, a user's box
    const char* box_axis = nullptr;
    if (k.box.excess(rho_start, &box_axis) > 0.0)
        throw InputError(fmt::format("{}: /campaign/box/{}: the initial relative position ({:.3f}, {:.3f}, {:.3f}) m "
                                     "(along-track, cross-track, radial) is outside the box",
                                     sc.source, box_axis, rho_start[0], rho_start[1], rho_start[2]));
    KeepProgress progress;
    if (o.progress)
        progress = [&, last = std::chrono::steady_clock::now()](double done, std::size_t n) mutable {
            const auto now = std::chrono::steady_clock::now();
            if (now - last < std::chrono::milliseconds(200) && done < k.duration) return;
            last = now;
            fmt::print(stderr, "\rmassx campaign: keep, day {:.1f} of {:.1f}, {} exchange{}   ", done / 86400.0,
                       k.duration / 86400.0, n, n == 1 ? "" : "s");
            if (done >= k.duration) fmt::print(stderr, "\n");
        };
    KeepResult r;
    try {
        r = keep(m, sc.problem, k, progress);
    } catch (const InputError& e) {
        throw InputError(sc.source + ": " + e.what());
    }
    const double T = period(m.reference.omega());
    if (!o.common.trajectory.empty()) {
        std::string csv = fmt::format(
            "# massx campaign keep trajectory of scenario {}: the thrower's position about the catcher in the "
            "catcher's own frame (truth, {} gravity{}), m; box along_track [{}, {}], cross_track [{}, {}], "
            "radial [{}, {}]\n# events:",
            sc.name, m.j2 ? "two-body + J2" : "two-body", m.drag ? " + drag" : "", k.box.along_track.lo,
            k.box.along_track.hi, k.box.cross_track.lo, k.box.cross_track.hi, k.box.radial.lo, k.box.radial.hi);
        for (const KeepExchange& x : r.exchanges)
            csv += fmt::format(" {} throws at {:.17g} s, {} catches at {:.17g} s;", satellite(x.from), x.t_e,
                               satellite(x.to), x.t_m);
        csv += "\nt,along_track,cross_track,radial\n";
        for (const KeepSample& s : r.samples)
            csv += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g}\n", s.t, s.rho[0], s.rho[1], s.rho[2]);
        write_file_atomically(o.common.trajectory, csv);
    }
    std::string oem_error;
    if (!o.oem.empty()) {
        std::vector<TruthEvent> ev;
        for (const KeepExchange& x : r.exchanges) ev.push_back({x.from, x.t_e, x.t_m, x.dv_inertial});
        oem_error = write_oem(o, sc, m, ev, r.end);
    }
    Outcome out;
    out.warnings = sc.warnings;
    const double m0 = sc.problem.thrower.mass + sc.problem.payload_mass, m1 = sc.problem.catcher.mass;
    const json pj = propellant_json(cs.isp, r.satellite_dv[0], m0, r.satellite_dv[1], m1);
    auto axis = [](const BoxAxis& a) { return json::array({a.lo, a.hi}); };
    json j{{"scenario", sc.name}, {"frame", "catcher's local frame (along_track, cross_track, radial)"},
           {"warnings", warnings_json(out.warnings)}};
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
        json cj = json::array();
        for (int i = 0; i < 6; ++i) cj.push_back(x.after[i]);
        seq.push_back({{"from", satellite(x.from)}, {"to", satellite(x.to)}, {"planned_at", x.planned_at},
                       {"exit_at", x.exit_at}, {"t_e", x.t_e}, {"t_m", x.t_m}, {"flight_time", x.t_m - x.t_e},
                       {"dv", vec(x.dv)}, {"dv_norm", x.dv.norm()}, {"dv_inertial", vec(x.dv_inertial)},
                       {"dv_cw", vec(x.dv_cw)}, {"dv_from", vec(x.dv_from)}, {"dv_to", vec(x.dv_to)},
                       {"miss_norm", x.miss_norm}, {"candidate", x.candidate}, {"box_excess", x.excess},
                       {"after", {{"C", cj}, {"A", sh.A}, {"B", sh.B}, {"drift_per_rev", x.drift_per_rev}}}});
    }
    j["sequence"] = seq;
    j["total_dv"] = r.total_dv;
    {
        const State rel = relative_state(r.final0, r.final1);
        const Constants c = constants_from_state(rel, 0.0, m.reference.omega());
        const Shape sh = shape(c);
        json cj = json::array();
        for (int i = 0; i < 6; ++i) cj.push_back(c[i]);
        // C, A, B: CW constants of the osculating relative state; the drift: truth's, flown on
        j["final"] = {{"t", r.end}, {"position", vec(rel.head<3>())}, {"C", cj},
                      {"A", sh.A}, {"B", sh.B}, {"drift_per_rev", r.final_drift_per_rev},
                      {"holder", satellite(r.holder)}};
    }
    json viol = json::array();
    for (const KeepViolation& v : r.violations)
        viol.push_back({{"t_start", v.t_start}, {"t_end", v.t_end}, {"worst", v.worst}, {"axis", v.axis}});
    j["violations"] = viol;
    j["propellant_equivalent"] = pj;
    j["search"] = {{"plans", r.plans}, {"retargets", r.retargets}, {"samples", r.samples.size()},
                   {"samples_per_rev", keep_samples_per_rev}};

    std::string text = fmt::format(
        "{}: campaign keep (truth, {} gravity{}), {:.2f} days ({:.1f} revolutions)\n"
        "  box (thrower about the catcher, catcher's frame): along-track [{}, {}] m, cross-track [{}, {}] m, "
        "radial [{}, {}] m\n",
        sc.name, m.j2 ? "two-body + J2" : "two-body", m.drag ? " + drag" : "", k.duration / 86400.0, k.duration / T,
        k.box.along_track.lo, k.box.along_track.hi, k.box.cross_track.lo, k.box.cross_track.hi, k.box.radial.lo,
        k.box.radial.hi);
    text += r.held ? fmt::format("  HELD: no violation in {} samples; {} exchange{}, total throw speed {:.6f} m/s\n",
                                 r.samples.size(), r.exchanges.size(), r.exchanges.size() == 1 ? "" : "s", r.total_dv)
                   : fmt::format("  NOT HELD: {}; {} violation{}, {} exchange{}, total throw speed {:.6f} m/s\n",
                                 r.reason, r.violations.size(), r.violations.size() == 1 ? "" : "s",
                                 r.exchanges.size(), r.exchanges.size() == 1 ? "" : "s", r.total_dv);
    text += fmt::format("  satellites' own velocity changes: thrower {:.6f} m/s, catcher {:.6f} m/s\n",
                        r.satellite_dv[0], r.satellite_dv[1]);
    text += propellant_text(pj);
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
    if (!r.held) {
        out.answered = false;
        out.reason = r.reason;
    } else if (!oem_error.empty()) {
        out.answered = false;
        out.reason = oem_error;
        j["reason"] = oem_error;
        text += "  " + oem_error + "\n";
    }
    if (o.common.format() == Format::json) out.json = std::move(j);
    else out.text = std::move(text);
    return out;
}

} // namespace

Outcome run_campaign(const CampaignOptions& o, const Scenario& sc) {
    if (!sc.campaign)
        throw InputError(sc.source + ": /campaign: required by campaign (the goal, its target and "
                                     "limits; docs/campaign.md)");
    if (!o.common.trajectory.empty()) check_writable(o.common.trajectory);
    const CampaignSpec& cs = *sc.campaign;
    if (!o.oem.empty()) {
        if (cs.model != CampaignModel::truth)
            throw InputError(sc.source + ": --oem: an OEM file holds inertial motion, which a reshape in CW does not "
                                         "have (\"model\": \"truth\" in the campaign block, or the goal keep)");
        check_writable(o.oem);
    }
    if (cs.keep) return run_keep(o, sc, cs);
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
    const json pj = propellant_json(cs.isp, dv0, m0, dv1, m1);

    json j{{"scenario", sc.name}, {"frame", std::string(frame_name(sc.frame))},
           {"warnings", warnings_json(out.warnings)}};
    j["goal"] = std::string(to_string(cs.goal));
    j["model"] = std::string(to_string(cs.model));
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
    // the model truth: the CW sequence flown again in truth, each throw retargeted; the answer is
    // then the truth one, the CW plan under "cw"
    std::optional<TruthCampaign> tc;
    std::string truth_text, oem_error;
    if (cs.model == CampaignModel::truth && r.found) {
        const TruthModel m = truth_model(sc);
        tc = fly_campaign_in_truth(m, sc.problem, f, cs.drift_revs);
        // the retargeting moves every δv and the last catch: the limits hold for what is flown
        for (std::size_t i = 0; i < tc->steps.size() && tc->ok; ++i) {
            const TruthCampaignStep& x = tc->steps[i];
            const double tau = x.t_m - x.t_e;
            std::string broken;
            if (x.dv.norm() > l.max_throw_speed * (1.0 + 1e-9))
                broken = fmt::format("its throw speed {:.6f} m/s exceeds max_throw_speed = {} m/s", x.dv.norm(),
                                     l.max_throw_speed);
            else if (tau < l.flight_lo - campaign_time_slack || tau > l.flight_hi + campaign_time_slack)
                broken = fmt::format("its flight time {:.3f} s leaves [{}, {}] s", tau, l.flight_lo, l.flight_hi);
            else if (x.t_m > sc.problem.epoch + l.horizon + campaign_time_slack)
                broken = fmt::format("its catch at {:.3f} s is beyond the horizon", x.t_m);
            if (!broken.empty()) {
                tc->ok = false;
                tc->reason = fmt::format("exchange {} retargeted in truth breaks a limit: {}", i + 1, broken);
            }
        }
        j["cw"] = {{"sequence", j["sequence"]}, {"total_dv", j["total_dv"]}, {"final", j["final"]}};
        json seq = json::array();
        for (const TruthCampaignStep& x : tc->steps) {
            json cj = json::array();
            for (int i = 0; i < 6; ++i) cj.push_back(x.after[i]);
            seq.push_back({{"from", satellite(x.from)}, {"to", satellite(x.to)}, {"t_e", x.t_e}, {"t_m", x.t_m},
                           {"flight_time", x.t_m - x.t_e}, {"dv", vec(from_paper(x.dv, sc.frame))},
                           {"dv_norm", x.dv.norm()}, {"dv_inertial", vec(x.dv_inertial)},
                           {"miss_norm", x.retarget.miss_norm}, {"retarget_iterations", x.retarget.iterations},
                           {"cw", {{"t_m", x.t_m_cw}, {"dv", vec(from_paper(x.dv_cw, sc.frame))},
                                   {"dv_norm", x.dv_cw.norm()}}},
                           {"after", {{"C", cj}, {"A", x.A}, {"B", x.B}, {"drift_per_rev", x.drift_per_rev}}}});
        }
        j["sequence"] = seq;
        j["total_dv"] = tc->total_dv;
        if (!o.oem.empty() && tc->ok) {
            std::vector<TruthEvent> ev;
            for (const TruthCampaignStep& x : tc->steps) ev.push_back({x.from, x.t_e, x.t_m, x.dv_inertial});
            oem_error = write_oem(o, sc, m, ev, ev.back().t_m + period(m.reference.omega()));
        }
        j["truth_model"] = {{"gravity", m.j2 ? "j2" : "two-body"}, {"drag", m.drag.has_value()}, {"rtol", m.rtol},
                            {"drift_revs", cs.drift_revs}, {"ok", tc->ok}};
        if (!tc->ok) j["truth_model"]["reason"] = tc->reason;
        if (!tc->steps.empty()) {
            const TruthCampaignStep& last = tc->steps.back();
            j["final"] = {{"C", j["sequence"].back()["after"]["C"]}, {"A", last.A}, {"B", last.B},
                          {"drift_per_rev", last.drift_per_rev}};
        }
        truth_text = fmt::format("  in truth ({} gravity{}), each throw retargeted to hit, the last to stop the "
                                 "truth drift over {} revolutions:\n",
                                 m.j2 ? "two-body + J2" : "two-body", m.drag ? " + drag" : "", cs.drift_revs);
        for (std::size_t i = 0; i < tc->steps.size(); ++i) {
            const TruthCampaignStep& x = tc->steps[i];
            truth_text += fmt::format(
                "  {:>2} {:<18} t_e {:.3f} s, t_m {:.3f} s ({:+.3f} s), |dv| {:.6f} m/s ({:+.2e}), miss {:.1e} m, "
                "after: A = {:.3f} m, B = {:.3f} m, drift = {:.3e} m/rev\n",
                i + 1, fmt::format("{} -> {}", satellite(x.from), satellite(x.to)), x.t_e, x.t_m, x.t_m - x.t_m_cw,
                x.dv.norm(), x.dv.norm() - x.dv_cw.norm(), x.retarget.miss_norm, x.A, x.B, x.drift_per_rev);
        }
        truth_text += tc->ok ? fmt::format("  in truth: total throw speed {:.6f} m/s; final A = {:.3f} m, B = {:.3f} "
                                           "m (target {} m, {} m), drift {:.3e} m/rev\n",
                                           tc->total_dv, tc->steps.back().A, tc->steps.back().B, cs.target.A,
                                           cs.target.B, tc->steps.back().drift_per_rev)
                             : "  in truth: FAILED: " + tc->reason + "\n";
    }
    j["violations"] = violations_json(r.best.check, tol);
    j["propellant_equivalent"] = pj;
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
        sc.name, to_string(cs.goal), to_string(cs.model), cs.target.A, cs.target.B,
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
    text += propellant_text(pj);
    for (const ReshapeCandidate& c : r.runner_ups) {
        std::string times;
        for (const ExchangeTimes& t : c.times) times += fmt::format(" [{:.1f}, {:.1f}]", t.t_e, t.t_m);
        text += fmt::format("  runner-up: {:.6f} m/s, {} exchange{}:{}\n", c.flight.total_dv,
                            c.times.size(), c.times.size() == 1 ? "" : "s", times);
    }
    for (const std::string& n : r.notes) text += "  note: " + n + "\n";
    text += fmt::format("  search: {} grid starts, {} local solves, {} evaluations\n", r.starts,
                        r.local_solves, r.evaluations);
    text += truth_text;
    if (!r.found) {
        out.answered = false;
        out.reason = r.reason;
    } else if (tc && !tc->ok) {
        out.answered = false;
        out.reason = tc->reason;
    } else if (!oem_error.empty()) {
        out.answered = false;
        out.reason = oem_error;
        j["reason"] = oem_error;
        text += "  " + oem_error + "\n";
    }
    if (o.common.format() == Format::json) out.json = std::move(j);
    else out.text = std::move(text);
    return out;
}

} // namespace massx
