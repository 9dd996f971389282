// massx truth: the CW plan flown in two-body (+ J2) gravity; its miss and drift, and the plan
// re-targeted so that it really hits and really stops the drift (truth.hpp).
#include "internal.hpp"

#include "massx/keep.hpp"
#include "massx/oem.hpp"

#include <fmt/format.h>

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
    m.j2 = (gravity.empty() ? sc.truth.gravity : gravity) == "j2";
    m.earth_radius = sc.truth.earth_radius;
    m.j2_coefficient = sc.truth.j2;
    m.rtol = sc.truth.rtol;
    m.extended = sc.truth.precision == "extended";
    m.drag = sc.truth.drag;
    ReferenceOrbit& ref = m.reference;
    ref.mu = sc.truth.mu.value_or(sc.orbit_mu.value_or(earth_mu));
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
/// about the (Keplerian) reference point, and after the catch the relative motion (thrower
/// about the catcher, in the catcher's own frame).
std::string truth_csv(const Scenario& sc, const TruthModel& m, const std::vector<TruthSample>& rows,
                      double t_e, double t_m) {
    std::string out = fmt::format(
        "# massx truth trajectory of scenario {}; frame {} (bodies: CW coordinates about the "
        "Keplerian reference point, which J2 and drag move them all away from; relative: the "
        "thrower about the catcher in the catcher's frame); units s, m, m/s; {} gravity{}; events: throw t_e = {} s, catch t_m = {} s\n"
        "t,body,x,y,z,vx,vy,vz\n",
        sc.name, frame_name(sc.frame), m.j2 ? "two-body + J2" : "two-body", m.drag ? " + drag" : "",
        t_e, t_m);
    std::vector<std::pair<double, Inertial>> thrower_after, catcher_after;
    auto line = [&](double t, const char* body, const State& s) {
        const State f = from_paper(s, sc.frame);
        out += fmt::format("{},{},{},{},{},{},{},{}\n", t, body, f[0], f[1], f[2], f[3], f[4], f[5]);
    };
    for (const TruthSample& r : rows) {
        const State s = inertial_to_cw(m.reference, r.t, r.state);
        line(r.t, r.body, s);
        if (r.t >= t_m && std::string_view(r.body) == "thrower") thrower_after.emplace_back(r.t, r.state);
        if (r.t >= t_m && std::string_view(r.body) == "catcher") catcher_after.emplace_back(r.t, r.state);
    }
    for (std::size_t k = 0; k < thrower_after.size() && k < catcher_after.size(); ++k)
        line(thrower_after[k].first, "relative",
             relative_state(thrower_after[k].second, catcher_after[k].second));
    return out;
}

} // namespace

Outcome run_truth(const TruthOptions& o, const Scenario& sc) {
    if (!o.common.trajectory.empty()) check_writable(o.common.trajectory);
    if (!o.oem.empty()) check_writable(o.oem);
    const TruthModel m = truth_model(sc, o.gravity);
    const int revs = o.revs.value_or(sc.truth.revs);
    const commands::PlannedTimes pt = commands::plan_times(sc, o.plan, o.te, o.tm);
    if (!pt.answered) return commands::unanswered(sc, pt.reason);
    const ThrowTimes t = pt.times;
    const std::string& source = pt.source;
    if (t.t_e < sc.problem.epoch)
        throw InputError(fmt::format("--te: the truth model flies forward from the epoch {} s; "
                                     "t_e = {} s is before it", sc.problem.epoch, t.t_e));
    const ExchangeResult& ex = pt.exchange;
    Outcome out;
    out.warnings = sc.warnings;
    for (Warning& w : cw_validity(sc.problem, ex, m.reference.radius)) out.warnings.push_back(std::move(w));
    if (!o.common.trajectory.empty() || !o.oem.empty()) {
        // 200 samples per period, coarser for long spans
        const double T = period(m.reference.omega());
        const double span = t.t_m + revs * T - sc.problem.epoch;
        const auto rows = truth_trajectory(m, sc.problem, t.t_e, t.t_m, ex.thrown.dv, revs,
                                           std::max(T / 200.0, span / 2e5));
        if (!o.common.trajectory.empty())
            write_file_atomically(o.common.trajectory, truth_csv(sc, m, rows, t.t_e, t.t_m));
        if (!o.oem.empty()) {
            // the plan as a campaign of one exchange: the payload aboard the thrower before it,
            // aboard the catcher after it, and a new segment at each impulse (keep.hpp)
            const Mat3 ee = reference_axes(m.reference, t.t_e);
            const Vec3 dv = ex.thrown.dv;
            const std::vector<TruthEvent> ev{{0, t.t_e, t.t_m, dv[2] * ee.col(0) + dv[0] * ee.col(1) + dv[1] * ee.col(2)}};
            write_file_atomically(o.oem, render_oem(sc.name,
                                                    campaign_states(m, sc.problem, ev, t.t_m + revs * T,
                                                                    std::max(T / 200.0, span / 2e5)),
                                                    sc.problem.epoch, sc.epoch_utc.value_or(0.0)));
        }
    }
    const TruthFlight f = fly_plan(m, sc.problem, t.t_e, t.t_m, ex.thrown.dv, revs);
    const Shape cw_rel = shape(ex.relative);
    const double R = sc.errors.capture_radius;
    json j{{"scenario", sc.name}, {"frame", std::string(frame_name(sc.frame))},
           {"warnings", json::array()}};
    for (const Warning& w : out.warnings)
        j["warnings"].push_back({{"quantity", w.quantity}, {"value", w.value}, {"threshold", w.threshold},
                                 {"message", w.message}});
    j["plan"] = {{"t_e", t.t_e}, {"t_m", t.t_m}, {"dv", vec(from_paper(ex.thrown.dv, sc.frame))},
                 {"dv_norm", ex.thrown.dv.norm()}, {"source", source}};
    j["model"] = {{"gravity", m.j2 ? "j2" : "two-body"}, {"mu", m.reference.mu},
                  {"earth_radius", m.earth_radius}, {"j2", m.j2 ? m.j2_coefficient : 0.0},
                  {"drag", drag_json(m)}, {"rtol", m.rtol},
                  {"precision", m.extended ? "extended" : "double"}, {"revs", revs},
                  {"reference", {{"radius", m.reference.radius},
                                 {"inclination_deg", *sc.orientation.inclination_deg},
                                 {"raan_deg", sc.orientation.raan_deg},
                                 {"arg_latitude_deg", sc.orientation.arg_latitude_deg}}}};
    j["cw"] = {{"miss_norm", 0.0}, {"drift_per_rev", cw_rel.drift_per_rev}, {"A", cw_rel.A}, {"B", cw_rel.B}};
    const Safety safe = scenario_safety(sc, ex, o.common.safety_revs); // of the CW plan
    j["safety"] = safety_json(safe);
    // the same closest approach in truth, over the same horizon
    const Approach closest = truth_min_distance(m, sc.problem, t.t_e, t.t_m, ex.thrown.dv, o.common.safety_revs);
    j["truth"] = {{"miss", vec(from_paper(f.miss, sc.frame))}, {"miss_norm", f.miss_norm},
                  {"captured", f.miss_norm <= R}, {"capture_radius", R},
                  {"drift_per_rev", f.drift_per_rev}, {"A", f.A}, {"B", f.B},
                  {"min_distance", {{"t", closest.t}, {"distance", closest.distance}}}};
    std::string text = fmt::format(
        "{}: truth ({} frame), {} gravity{}{}, reference orbit r = {:.1f} m, i = {} deg\n"
        "  plan ({}): t_e = {:.3f} s, t_m = {:.3f} s, |dv| = {:.6f} m/s\n"
        "  {:>10} {:>14} {:>16} {:>12} {:>12}\n"
        "  {:>10} {:>14.6f} {:>16.6f} {:>12.4f} {:>12.4f}\n"
        "  {:>10} {:>14.6f} {:>16.6f} {:>12.4f} {:>12.4f}\n"
        "  truth miss = ({:.6f}, {:.6f}, {:.6f}) m [{} frame]: {} (capture radius {} m)\n",
        sc.name, frame_name(sc.frame), m.j2 ? "two-body + J2" : "two-body",
        m.drag ? " + drag" : "", m.extended ? ", extended precision (long double)" : "", m.reference.radius,
        *sc.orientation.inclination_deg, source, t.t_e, t.t_m, ex.thrown.dv.norm(), "", "miss [m]",
        "drift [m/rev]", "A [m]", "B [m]", "CW", 0.0, cw_rel.drift_per_rev, cw_rel.A, cw_rel.B,
        "truth", f.miss_norm, f.drift_per_rev, f.A, f.B, from_paper(f.miss, sc.frame)[0],
        from_paper(f.miss, sc.frame)[1], from_paper(f.miss, sc.frame)[2], frame_name(sc.frame),
        f.miss_norm <= R ? "captured" : "MISSED", R);
    text += safety_text(sc, safe);
    text += fmt::format("    in truth: closest thrower-catcher {:.3f} m at t = {:.3f} s (the same horizon, the "
                        "integrated motion)\n",
                        closest.distance, closest.t);
    if (o.retarget) {
        const Retarget r = retarget(m, sc.problem, t.t_e, t.t_m, ex.thrown.dv, revs);
        const Vec3 change = r.dv - ex.thrown.dv;
        j["retarget"] = {{"status", r.status}, {"t_e", r.t_e}, {"t_m", r.t_m},
                         {"dv", vec(from_paper(r.dv, sc.frame))}, {"dv_norm", r.dv.norm()},
                         {"dv_change", vec(from_paper(change, sc.frame))},
                         {"dv_change_norm", change.norm()}, {"t_m_change", r.t_m - t.t_m},
                         {"miss_norm", r.miss_norm}, {"drift_per_rev", r.drift_per_rev},
                         {"iterations", r.iterations}, {"drift_iterations", r.drift_iterations}};
        if (!r.ok()) j["retarget"]["reason"] = r.reason;
        text += fmt::format("retarget: {}: t_m = {:.6f} s ({:+.6f} s), dv = ({:.6f}, {:.6f}, {:.6f}) m/s "
                            "(change {:.3e} m/s), miss {:.2e} m, drift {:.2e} m/rev, {} flights\n",
                            r.status, r.t_m, r.t_m - t.t_m, from_paper(r.dv, sc.frame)[0],
                            from_paper(r.dv, sc.frame)[1], from_paper(r.dv, sc.frame)[2],
                            change.norm(), r.miss_norm, r.drift_per_rev, r.iterations);
        if (!r.ok()) {
            out.answered = false;
            out.reason = "--retarget: " + r.reason;
        }
    }
    if (o.common.format() == Format::json) out.json = std::move(j);
    else out.text = std::move(text);
    return out;
}

} // namespace massx
