// massx truth: the CW plan flown in two-body (+ J2) gravity; its miss and drift, and the plan
// re-targeted so that it really hits and really stops the drift (truth.hpp).
#include "internal.hpp"

#include "massx/keep.hpp"
#include "massx/oem.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>

namespace massx {

namespace commands {

void setup_truth(CLI::App& app, TruthOptions& o) {
    auto* c = app.add_subcommand(
        "truth", "Fly the CW plan in two-body + J2 gravity: miss, drift, and a re-targeted plan");
    add_common(*c, o.common, "Scenario file (JSON); orbit.inclination_deg is required");
    add_safety(*c, o.common);
    add_time(*c, "--te", o.te, "Throw time, absolute [s] (default: throw.t_e)");
    auto* tm = add_time(*c, "--tm", o.tm, "Catch time, absolute [s] (default: throw.t_m)");
    c->add_option("--plan", o.plan,
                  "Plan the throw first: drift-stop, closest, min-dv or min-time (as error-budget)")
        ->check(CLI::IsMember({"drift-stop", "closest", "min-dv", "min-time"}))
        ->excludes(tm);
    c->add_option("--gravity", o.gravity, "two-body or j2 (default: truth.gravity, else j2)")
        ->check(CLI::IsMember({"two-body", "j2"}));
    c->add_flag("--retarget", o.retarget,
                "Correct dv (Newton, truth STM) until the miss < 1e-4 m, then t_m until the "
                "drift < 1e-3 m/rev");
    add_trajectory(*c, o.common,
                   "Write the truth motion (CW coordinates of the scenario's frame about the "
                   "reference point, CSV as for exchange) from the epoch to the end of --revs");
    c->add_option("--oem", o.oem,
                  "Write the three bodies' inertial motion as a CCSDS OEM 2.0 file (KVN, EME2000, "
                  "UTC from epoch_utc, km and km/s)");
    commands::add_dv(*c, o.dv,
                     "Fly this throw as given, not aimed: the payload's velocity relative to the "
                     "thrower at t_e [m/s], scenario frame (default: throw.dv); needs t_m")
        ->excludes("--plan");
    c->add_option_function<int>("--revs", [&o](const int& v) { o.revs = v; },
                                "Revolutions flown after the catch to measure the drift (default: "
                                "truth.revs, else 10)")
        ->check(CLI::Range(1, max_truth_revs));
}

} // namespace commands

namespace {

using json = nlohmann::ordered_json;

json vec(const Vec3& v) { return json::array({v[0], v[1], v[2]}); }

json drag_json(const TruthModel& m) {
    if (!m.drag) return nullptr;
    auto b = [](const DragBody& d) { return json{{"cd", d.cd}, {"area", d.area}}; };
    return {{"atmosphere", "exponential (Vallado table 8-4), co-rotating"},
            {"thrower", b(m.drag->thrower)}, {"payload", b(m.drag->payload)},
            {"catcher", b(m.drag->catcher)}, {"rotation_rate", m.drag->rotation_rate}};
}

} // namespace

TruthModel truth_model(const Scenario& sc, const std::string& gravity) {
    if (!sc.orientation.inclination_deg)
        throw InputError(sc.source + ": /orbit/inclination_deg: required by truth (the reference "
                                     "orbit's inclination, deg, in [0, 180])");
    TruthModel m;
    const std::optional<Gravity> option = parse_gravity(gravity); // the one conversion of --gravity
    if (!gravity.empty() && !option) throw InputError(fmt::format("--gravity: \"{}\" is not two-body or j2", gravity));
    m.j2 = option.value_or(sc.truth.gravity) == Gravity::j2;
    m.earth_radius = sc.truth.earth_radius;
    m.j2_coefficient = sc.truth.j2;
    m.rtol = sc.truth.rtol;
    m.extended = sc.truth.precision == Precision::extended;
    m.drag = sc.truth.drag;
    ReferenceOrbit& ref = m.reference;
    ref.mu = sc.truth.mu.value_or(sc.orbit_mu.value_or(mu_earth));
    const double w = sc.problem.omega;
    ref.radius = std::cbrt(ref.mu / (w * w));
    ref.inclination = *sc.orientation.inclination_deg * pi / 180.0;
    ref.raan = sc.orientation.raan_deg * pi / 180.0;
    ref.arg_latitude = sc.orientation.arg_latitude_deg * pi / 180.0;
    ref.epoch = sc.problem.epoch;
    if (ref.radius <= m.earth_radius)
        throw InputError(fmt::format("{}: /orbit: the reference orbit's radius {} m (from its mean "
                                     "motion and mu = {} m^3/s^2) is below the Earth's surface ({} m)",
                                     sc.source, ref.radius, ref.mu, m.earth_radius));
    return m;
}

namespace {

/// The truth motion as a trajectory CSV in the scenario's frame: each body in CW coordinates
/// about the (Keplerian) reference point while it flies on its own (the payload between its
/// throw and its catch, or to the end when it is lost), and from the catch the relative motion
/// (the thrower about the catcher, in the catcher's own frame). At an event, the state after it.
std::string truth_csv(const Scenario& sc, const TruthModel& m, const TruthFlight& f, double t_e, double t_m) {
    std::string out = fmt::format(
        "# massx truth trajectory of scenario {}; frame {} (bodies: CW coordinates about the "
        "Keplerian reference point, which J2 and drag move them all away from; relative: the "
        "thrower about the catcher in the catcher's frame); units s, m, m/s; {} gravity{}; events: throw t_e = {} s, catch t_m = {} s{}\n"
        "t,body,x,y,z,vx,vy,vz\n",
        sc.name, frame_name(sc.frame), m.j2 ? "two-body + J2" : "two-body", m.drag ? " + drag" : "",
        t_e, t_m, f.captured ? "" : " (missed: the payload is lost and flies on)");
    auto line = [&](double t, const char* body, const State& s) {
        const State fs = from_paper(s, sc.frame);
        out += fmt::format("{},{},{},{},{},{},{},{}\n", t, body, fs[0], fs[1], fs[2], fs[3], fs[4], fs[5]);
    };
    static constexpr std::array<std::size_t, 3> order{plan_thrower, plan_payload, plan_catcher};
    static constexpr std::array<const char*, 3> names{"thrower", "catcher", "payload"};
    for (std::size_t k : order) {
        std::vector<TrajectoryRecorder::Row> rows;
        for (const TrajectoryRecorder::Row& r : f.trajectory[k]) {
            if (k == plan_payload && !r.free) continue;
            if (!rows.empty() && r.t - rows.back().t < 1e-6) rows.back() = r; // after the event
            else rows.push_back(r);
        }
        for (const TrajectoryRecorder::Row& r : rows) line(r.t, names[k], inertial_to_cw(m.reference, r.t, r.state));
    }
    for (const TrajectoryRecorder::PairRow& r : f.trajectory_relative)
        if (r.t >= t_m) line(r.t, "relative", relative_state(Inertial(r.b_state + r.separation), r.b_state));
    return out;
}

json state_json(const Scenario& sc, const TruthModel& m, double t, const Inertial& x) {
    const State cw = from_paper(inertial_to_cw(m.reference, t, x), sc.frame);
    return {{"inertial", json::array({x[0], x[1], x[2], x[3], x[4], x[5]})},
            {"cw", json::array({cw[0], cw[1], cw[2], cw[3], cw[4], cw[5]})}};
}

/// The flight that --trajectory and --oem write: its plan and every body's state before and
/// after each event (inertial, m and m/s; and CW about the reference point, scenario frame).
json flight_json(const Scenario& sc, const TruthModel& m, const char* which, const TruthPlan& plan,
                 const TruthFlight& f) {
    static constexpr std::array<const char*, 3> names{"thrower", "catcher", "payload"};
    json events = json::array();
    for (const EventRecord* e : {&f.throw_event, &f.catch_event}) {
        json states = json::object();
        for (std::size_t k = 0; k < names.size(); ++k)
            states[names[k]] = {{"before", state_json(sc, m, e->event.t, e->before.x[k])},
                                {"after", state_json(sc, m, e->event.t, e->after.x[k])}};
        json ev{{"event", e->event.kind == EventKind::throw_payload ? "throw" : "catch"}, {"t", e->event.t},
                {"happened", e->happened}};
        if (e->event.kind == EventKind::catch_payload) {
            ev["miss_norm"] = e->miss_norm;
            ev["capture_radius"] = plan.capture_radius;
        }
        ev["states"] = std::move(states);
        events.push_back(std::move(ev));
    }
    return {{"plan", which}, {"t_e", plan.t_e}, {"t_m", plan.t_m}, {"dv", vec(from_paper(plan.dv, sc.frame))},
            {"payload", f.captured ? "caught" : "lost"}, {"events", std::move(events)}};
}

/// The dv given with --dv or the scenario's throw.dv, in the paper frame.
std::optional<Vec3> given_dv(const Scenario& sc, const std::vector<double>& cli) {
    if (!cli.empty()) return commands::dv_option(sc, cli);
    return sc.throw_spec.dv;
}

} // namespace

Outcome run_truth(const TruthOptions& o, const Scenario& sc) {
    if (!o.common.trajectory.empty()) check_writable(o.common.trajectory);
    if (!o.oem.empty()) check_writable(o.oem);
    const TruthModel m = truth_model(sc, o.gravity);
    const int revs = o.revs.value_or(sc.truth.revs);
    const std::optional<Vec3> dv_given = given_dv(sc, o.dv);
    if (dv_given && !o.plan.empty())
        throw InputError(fmt::format("--plan {}: plans the throw; {} gives it (use one)", o.plan,
                                     o.dv.empty() ? sc.source + ": /throw/dv" : std::string("--dv")));
    const double R = sc.errors.capture_radius;
    commands::PlannedTimes pt;
    if (dv_given) {
        pt.times = resolve_throw_times(sc, o.te, o.tm);
        pt.source = o.dv.empty() ? "scenario (throw.dv)" : "options (--dv)";
        if (pt.times.t_e < sc.problem.epoch) // before exchange(), which would propagate CW back
            throw InputError(fmt::format("{}: the truth model flies forward from the epoch {} s; t_e = {} s is "
                                         "before it", o.te ? std::string("--te") : sc.source + ": /throw/t_e",
                                         sc.problem.epoch, pt.times.t_e));
        pt.exchange = exchange(sc.problem, pt.times.t_e, pt.times.t_m, *dv_given, R);
    } else {
        pt = commands::plan_times(sc, o.plan, o.te, o.tm);
        if (!pt.answered) return commands::unanswered(sc, pt.reason);
    }
    const ThrowTimes t = pt.times;
    const std::string& source = pt.source;
    if (t.t_e < sc.problem.epoch)
        throw InputError(fmt::format("{}: the truth model flies forward from the epoch {} s; t_e = {} s is before it",
                                     o.te ? std::string("--te") : o.plan.empty() ? sc.source + ": /throw/t_e"
                                                                                 : "--plan " + o.plan,
                                     sc.problem.epoch, t.t_e));
    const ExchangeResult& ex = pt.exchange;
    Outcome out;
    out.warnings = sc.warnings;
    // the scenario's orbit radius, as every command's warnings use (not the truth model's, which
    // truth.mu moves): one scenario, one set of validity warnings
    for (Warning& w : cw_validity(sc.problem, ex, sc.orbit_radius)) out.warnings.push_back(std::move(w));
    const double T = period(m.reference.omega());
    const bool files = !o.common.trajectory.empty() || !o.oem.empty();
    // the files' samples: 200 per period, coarser for long spans
    auto with_files = [&](TruthOutputs& want, double t_m) {
        want.trajectory_end = t_m + revs * T;
        want.trajectory_step = std::max(T / 200.0, (want.trajectory_end - sc.problem.epoch) / 2e5);
    };
    // the safety block's limit on the flight: refused here, a precondition of fly_plan
    if (t.t_m - t.t_e > max_safety_revs * T)
        throw InputError(fmt::format("truth: the flight t_m - t_e = {} s is more than the {:g} revolutions the "
                                     "safety block searches", t.t_m - t.t_e, max_safety_revs));
    // the plan flown once: the report's miss, drift, closest approach and (without --retarget)
    // the files
    const TruthPlan plan{t.t_e, t.t_m, ex.thrown.dv, R};
    TruthOutputs want;
    want.revs = revs;
    want.safety_revs = o.common.safety_revs;
    if (files && !o.retarget) with_files(want, t.t_m);
    auto fly_checked = [&](const TruthPlan& pl, const TruthOutputs& w) {
        if (!dv_given) return fly_plan(m, sc.problem, pl, w);
        try {
            return fly_plan(m, sc.problem, pl, w);
        } catch (const InputError& e) { // a given throw that takes a body out of the model
            const Vec3 d = from_paper(*dv_given, sc.frame);
            throw InputError(fmt::format("{} = ({}, {}, {}) m/s: {}", o.dv.empty() ? sc.source + ": /throw/dv" : "--dv",
                                         d[0], d[1], d[2], e.what()));
        }
    };
    const TruthFlight f = fly_checked(plan, want);
    const Shape cw_rel = shape(ex.relative);
    json j{{"scenario", sc.name}, {"frame", std::string(frame_name(sc.frame))},
           {"warnings", json::array()}};
    for (const Warning& w : out.warnings)
        j["warnings"].push_back({{"quantity", w.quantity}, {"value", w.value}, {"threshold", w.threshold},
                                 {"message", w.message}});
    j["plan"] = {{"t_e", t.t_e}, {"t_m", t.t_m}, {"dv", vec(from_paper(ex.thrown.dv, sc.frame))},
                 {"dv_norm", ex.thrown.dv.norm()}, {"source", source}};
    if (ex.given) j["plan"]["aimed"] = false;
    j["model"] = {{"gravity", m.j2 ? "j2" : "two-body"}, {"mu", m.reference.mu},
                  {"earth_radius", m.earth_radius}, {"j2", m.j2 ? m.j2_coefficient : 0.0},
                  {"drag", drag_json(m)}, {"rtol", m.rtol},
                  {"precision", m.extended ? "extended" : "double"}, {"revs", revs},
                  {"reference", {{"radius", m.reference.radius},
                                 {"inclination_deg", *sc.orientation.inclination_deg},
                                 {"raan_deg", sc.orientation.raan_deg},
                                 {"arg_latitude_deg", sc.orientation.arg_latitude_deg}}}};
    j["cw"] = {{"miss_norm", ex.miss.norm()}, {"drift_per_rev", cw_rel.drift_per_rev}, {"A", cw_rel.A}, {"B", cw_rel.B}};
    if (ex.given) j["cw"]["captured"] = ex.captured;
    const Safety safe = scenario_safety(sc, ex, o.common.safety_revs); // of the CW plan
    j["safety"] = safety_json(safe);
    const Approach closest = *f.closest; // the same horizon, the plan's own flight
    const char* drift_of = f.captured ? "thrower and catcher, the payload aboard the catcher"
                                      : "thrower and catcher, the payload lost";
    j["truth"] = {{"miss", vec(from_paper(f.miss, sc.frame))}, {"miss_norm", f.miss_norm},
                  {"captured", f.captured}, {"capture_radius", R}, {"payload", f.captured ? "caught" : "lost"},
                  {"drift_per_rev", f.drift_per_rev}, {"drift_of", drift_of}, {"A", f.A}, {"B", f.B},
                  {"min_distance", {{"t", closest.t}, {"distance", closest.distance}}}};
    std::string text = fmt::format(
        "{}: truth ({} frame), {} gravity{}{}, reference orbit r = {:.1f} m, i = {} deg\n"
        "  plan ({}): t_e = {:.3f} s, t_m = {:.3f} s, |dv| = {:.6f} m/s{}\n"
        "  {:>10} {:>14} {:>16} {:>12} {:>12}\n"
        "  {:>10} {:>14.6f} {:>16.6f} {:>12.4f} {:>12.4f}\n"
        "  {:>10} {:>14.6f} {:>16.6f} {:>12.4f} {:>12.4f}\n"
        "  truth miss = ({:.6f}, {:.6f}, {:.6f}) m [{} frame]: {} (capture radius {} m)\n",
        sc.name, frame_name(sc.frame), m.j2 ? "two-body + J2" : "two-body",
        m.drag ? " + drag" : "", m.extended ? ", extended precision (long double)" : "", m.reference.radius,
        *sc.orientation.inclination_deg, source, t.t_e, t.t_m, ex.thrown.dv.norm(),
        ex.given ? " (flown as given, not aimed)" : "", "", "miss [m]",
        "drift [m/rev]", "A [m]", "B [m]", "CW", ex.miss.norm(), cw_rel.drift_per_rev, cw_rel.A, cw_rel.B,
        "truth", f.miss_norm, f.drift_per_rev, f.A, f.B, from_paper(f.miss, sc.frame)[0],
        from_paper(f.miss, sc.frame)[1], from_paper(f.miss, sc.frame)[2], frame_name(sc.frame),
        f.captured ? "captured" : "MISSED", R);
    if (!f.captured)
        text += "  the payload is lost: it flies on by itself; the truth drift is that of thrower and catcher "
                "without it\n";
    text += safety_text(sc, safe);
    text += fmt::format("    in truth: closest thrower-catcher {:.3f} m at t = {:.3f} s (the same horizon, the "
                        "integrated motion)\n",
                        closest.distance, closest.t);
    TruthPlan flown = plan;
    const TruthFlight* written = &f;
    std::optional<TruthFlight> retargeted;
    const char* which = "plan";
    if (o.retarget) {
        const Retarget r = retarget(m, sc.problem, t.t_e, t.t_m, ex.thrown.dv, revs);
        const Vec3 change = r.dv - ex.thrown.dv;
        j["retarget"] = {{"status", std::string(to_string(r.status))}, {"t_e", r.t_e}, {"t_m", r.t_m},
                         {"dv", vec(from_paper(r.dv, sc.frame))}, {"dv_norm", r.dv.norm()},
                         {"dv_change", vec(from_paper(change, sc.frame))},
                         {"dv_change_norm", change.norm()}, {"t_m_change", r.t_m - t.t_m},
                         {"miss_norm", r.miss_norm}, {"drift_per_rev", r.drift_per_rev},
                         {"iterations", r.iterations}, {"drift_iterations", r.drift_iterations}};
        if (!r.ok()) j["retarget"]["reason"] = r.reason;
        text += fmt::format("retarget: {}: t_m = {:.6f} s ({:+.6f} s), dv = ({:.6f}, {:.6f}, {:.6f}) m/s "
                            "(change {:.3e} m/s), miss {:.2e} m, drift {:.2e} m/rev, {} flights\n",
                            to_string(r.status), r.t_m, r.t_m - t.t_m, from_paper(r.dv, sc.frame)[0],
                            from_paper(r.dv, sc.frame)[1], from_paper(r.dv, sc.frame)[2],
                            change.norm(), r.miss_norm, r.drift_per_rev, r.iterations);
        if (!r.ok()) {
            out.answered = false;
            out.reason = "--retarget: " + r.reason;
        } else {
            // the corrected plan flown once more: what the files and the flight block show
            flown = {r.t_e, r.t_m, r.dv, R};
            TruthOutputs w;
            if (files) with_files(w, r.t_m);
            retargeted = fly_plan(m, sc.problem, flown, w);
            written = &*retargeted;
            which = "retargeted";
        }
    }
    j["flight"] = flight_json(sc, m, which, flown, *written);
    if (files && out.answered) {
        if (!o.common.trajectory.empty())
            write_file_atomically(o.common.trajectory, truth_csv(sc, m, *written, flown.t_e, flown.t_m));
        if (!o.oem.empty())
            write_file_atomically(o.oem, render_oem(sc.name, trajectory_samples(written->trajectory),
                                                    sc.problem.epoch, sc.epoch_utc.value_or(0.0)));
        if (retargeted)
            text += "  --trajectory and --oem: the retargeted flight\n";
    }
    if (o.common.format() == Format::json) out.json = std::move(j);
    else out.text = std::move(text);
    return out;
}

} // namespace massx
