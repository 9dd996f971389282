// massx truth: the CW plan flown in two-body (+ J2) gravity; its miss and drift, and the plan
// re-targeted so that it really hits and really stops the drift (truth.hpp).
#include "internal.hpp"

#include <fmt/format.h>

#include <cmath>

namespace massx {

namespace commands {

void setup_truth(CLI::App& app, TruthOptions& o) {
    auto* c = app.add_subcommand(
        "truth", "Fly the CW plan in two-body + J2 gravity: miss, drift, and a re-targeted plan");
    add_common(*c, o.common, "Scenario file (JSON); orbit.inclination_deg is required");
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
    c->add_option_function<int>("--revs", [&o](const int& v) { o.revs = v; },
                                "Revolutions flown after the catch to measure the drift (default: "
                                "truth.revs, else 10)")
        ->check(CLI::Range(1, max_truth_revs));
}

} // namespace commands

namespace {

using json = nlohmann::ordered_json;

json vec(const Vec3& v) { return json::array({v[0], v[1], v[2]}); }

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

Outcome run_truth(const TruthOptions& o, const Scenario& sc) {
    const TruthModel m = truth_model(sc, o.gravity);
    const int revs = o.revs.value_or(sc.truth.revs);
    Outcome out;
    out.warnings = sc.warnings;
    const commands::PlannedTimes pt = commands::plan_times(sc, o.plan, o.te, o.tm);
    if (!pt.answered) {
        out.answered = false;
        out.reason = pt.reason;
        return out;
    }
    const ThrowTimes t = pt.times;
    const std::string& source = pt.source;
    if (t.t_e < sc.problem.epoch)
        throw InputError(fmt::format("--te: the truth model flies forward from the epoch {} s; "
                                     "t_e = {} s is before it", sc.problem.epoch, t.t_e));
    const ExchangeResult ex = exchange(sc.problem, t.t_e, t.t_m);
    if (!ex.ok()) {
        out.answered = false;
        out.reason = fmt::format("no throw reaches the catcher at t_m = {} s: {}", t.t_m,
                                 explain(ex.thrown.status));
        return out;
    }
    for (Warning& w : cw_validity(sc.problem, ex, m.reference.radius)) out.warnings.push_back(std::move(w));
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
                  {"drag", nullptr}, {"rtol", m.rtol}, {"revs", revs},
                  {"reference", {{"radius", m.reference.radius},
                                 {"inclination_deg", *sc.orientation.inclination_deg},
                                 {"raan_deg", sc.orientation.raan_deg},
                                 {"arg_latitude_deg", sc.orientation.arg_latitude_deg}}}};
    j["cw"] = {{"miss_norm", 0.0}, {"drift_per_rev", cw_rel.drift_per_rev}, {"A", cw_rel.A}, {"B", cw_rel.B}};
    j["truth"] = {{"miss", vec(from_paper(f.miss, sc.frame))}, {"miss_norm", f.miss_norm},
                  {"captured", f.miss_norm <= R}, {"capture_radius", R},
                  {"drift_per_rev", f.drift_per_rev}, {"A", f.A}, {"B", f.B}};
    std::string text = fmt::format(
        "{}: truth ({} frame), {} gravity, reference orbit r = {:.1f} m, i = {} deg\n"
        "  plan ({}): t_e = {:.3f} s, t_m = {:.3f} s, |dv| = {:.6f} m/s\n"
        "  {:>10} {:>14} {:>16} {:>12} {:>12}\n"
        "  {:>10} {:>14.6f} {:>16.6f} {:>12.4f} {:>12.4f}\n"
        "  {:>10} {:>14.6f} {:>16.6f} {:>12.4f} {:>12.4f}\n"
        "  truth miss = ({:.6f}, {:.6f}, {:.6f}) m [{} frame]: {} (capture radius {} m)\n",
        sc.name, frame_name(sc.frame), m.j2 ? "two-body + J2" : "two-body", m.reference.radius,
        *sc.orientation.inclination_deg, source, t.t_e, t.t_m, ex.thrown.dv.norm(), "", "miss [m]",
        "drift [m/rev]", "A [m]", "B [m]", "CW", 0.0, cw_rel.drift_per_rev, cw_rel.A, cw_rel.B,
        "truth", f.miss_norm, f.drift_per_rev, f.A, f.B, from_paper(f.miss, sc.frame)[0],
        from_paper(f.miss, sc.frame)[1], from_paper(f.miss, sc.frame)[2], frame_name(sc.frame),
        f.miss_norm <= R ? "captured" : "MISSED", R);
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
