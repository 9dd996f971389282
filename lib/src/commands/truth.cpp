// massx truth: the CW plan flown in two-body (+ J2) gravity; its miss and drift, and the plan
// re-targeted so that it really hits and really stops the drift (truth.hpp).
#include "internal.hpp"

#include "massx/keep.hpp"
#include "massx/oem.hpp"

#include <fmt/format.h>

#include <cmath>

namespace massx {

namespace commands {

const ChoiceRule& gravity_rule() {
    static const ChoiceRule r{{"two-body", "j2"}};
    return r;
}

void declare_truth(CLI::App& app, TruthOptions& o, unsigned /*threads*/) {
    auto* c = add_command(app, 
        "truth", "Fly the CW plan in two-body + J2 gravity: miss, drift, and a re-targeted plan");
    add_common(*c, o.common, "Scenario file (JSON); orbit.inclination_deg is required");
    add_safety(*c, o.common);
    add_time(*c, "--te", o.te, "Throw time, absolute [s] (default: throw.t_e)");
    auto* tm = add_time(*c, "--tm", o.tm, "Catch time, absolute [s] (default: throw.t_m)");
    c->add_option("--plan", o.plan,
                  "Plan the throw first: drift-stop, closest, min-dv or min-time (as error-budget)")
        ->check(plan_rule().validator())
        ->excludes(tm);
    c->add_option("--gravity", o.gravity, "two-body or j2 (default: truth.gravity, else j2)")
        ->check(gravity_rule().validator());
    c->add_flag("--retarget", o.retarget,
                "Correct dv (Newton, truth STM) until the miss < 1e-4 m, then t_m until the "
                "drift < 1e-3 m/rev");
    add_trajectory(*c, o.common,
                   "Write the truth motion (CW coordinates of the scenario's frame about the "
                   "reference point, CSV as for exchange) from the epoch to the end of --revs");
    c->add_option("--oem", o.common.oem,
                  "Write the three bodies' inertial motion as a CCSDS OEM file (KVN, EME2000, "
                  "UTC from epoch_utc, km and km/s; CREATION_DATE the time of writing, or SOURCE_DATE_EPOCH)");
    c->add_option("--oem-version", o.common.oem_version,
                  "2.0 (CCSDS 502.0-B-2, one file; default) or 1.0 (502.0-B-1, as GMAT reads it: one file "
                  "per body, FILE with -thrower, -catcher, -payload before its extension)")
        ->check(CLI::IsMember({"1.0", "2.0"}));
    commands::add_dv(*c, o.dv,
                     "Fly this throw as given, not aimed: the payload's velocity relative to the "
                     "thrower at t_e [m/s], scenario frame (default: throw.dv); needs t_m")
        ->excludes("--plan");
    c->add_option_function<int>("--revs", [&o](const int& v) { o.revs = v; },
                                "Revolutions flown after the catch to measure the drift (default: "
                                "truth.revs, else 10)")
        ->transform(integral_number())
        ->check(revs_rule().validator());
}

} // namespace commands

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

/// The dv given with --dv or the scenario's throw.dv, in the paper frame.
std::optional<Vec3> given_dv(const Scenario& sc, const std::vector<double>& cli) {
    if (!cli.empty()) return commands::dv_option(sc, cli);
    return sc.throw_spec.dv;
}

} // namespace

Outcome run_truth(const TruthOptions& o, const Scenario& sc) {
    if (!o.common.trajectory.empty()) check_writable(o.common.trajectory);
    if (!o.common.oem.empty()) check_oem_writable(o.common.oem, o.common.oem_version);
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
    TruthReport rep;
    rep.model = m;
    rep.revs = revs;
    rep.source = source;
    rep.times = t;
    rep.exchange = ex;
    rep.capture_radius = R;
    rep.warnings = sc.warnings;
    // the scenario's orbit radius, as every command's warnings use (not the truth model's, which
    // truth.mu moves): one scenario, one set of validity warnings
    for (Warning& w : cw_validity(sc.problem, ex, sc.orbit_radius)) rep.warnings.push_back(std::move(w));
    const double T = period(m.reference.omega());
    rep.files = commands::wants_trajectory(o.common) || !o.common.oem.empty();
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
    if (rep.files && !o.retarget) with_files(want, t.t_m);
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
    rep.flight = fly_checked(plan, want);
    rep.safety = scenario_safety(sc, ex, o.common.safety_revs); // of the CW plan
    rep.flown = plan;
    Outcome out;
    if (o.retarget) {
        rep.retarget = retarget(m, sc.problem, t.t_e, t.t_m, ex.thrown.dv, revs);
        const Retarget& r = *rep.retarget;
        if (!r.ok()) {
            out.answered = false;
            out.reason = "--retarget: " + r.reason;
        } else {
            // the corrected plan flown once more: what the files and the flight block show
            rep.flown = {r.t_e, r.t_m, r.dv, R};
            TruthOutputs w;
            w.revs = revs; // its drift's rate of change (with drag the drift comes back)
            if (rep.files) with_files(w, r.t_m);
            rep.retargeted = fly_plan(m, sc.problem, rep.flown, w);
        }
    }
    rep.files = rep.files && out.answered;
    if (rep.files) {
        const TruthFlight& written = rep.written();
        if (commands::wants_trajectory(o.common))
            commands::emit_trajectory(out, o.common, truth_trajectory_table(sc, m, written, rep.flown.t_m),
                                      [&](const TrajectoryTable& t) {
                                          return render_truth_trajectory(sc, m, written, rep.flown.t_e,
                                                                         rep.flown.t_m, t);
                                      });
        if (!o.common.oem.empty())
            for (const OemFile& f : render_oem_files(o.common.oem, o.common.oem_version, sc.name,
                                                     trajectory_samples(written.trajectory), sc.problem.epoch,
                                                     sc.epoch_utc.value_or(0.0), oem_creation_time()))
                write_file_atomically(f.path, f.text);
    }
    out.warnings = rep.warnings;
    commands::render_into(out, o.common.format(), [&](Format f, nlohmann::ordered_json* j) {
        return render_truth(sc, rep, f, j);
    });
    return out;
}


void check(const TruthOptions& o) {
    commands::check_common(o.common);
    commands::check_time("--te", o.te);
    commands::check_time("--tm", o.tm);
    if (!o.plan.empty()) commands::refuse("--plan", commands::plan_rule().message(o.plan));
    if (!o.plan.empty() && o.tm) throw InputError("--plan excludes --tm");
    if (!o.plan.empty() && !o.dv.empty()) throw InputError("--dv excludes --plan");
    if (!o.gravity.empty()) commands::refuse("--gravity", commands::gravity_rule().message(o.gravity));
    if (o.revs) commands::refuse("--revs", commands::revs_rule().message(*o.revs, commands::shown(*o.revs)));
}

namespace {
constexpr SweepColumn truth_columns[] = {
    {"t_e", "/plan/t_e"}, {"t_m", "/plan/t_m"}, {"truth_miss_norm", "/truth/miss_norm"},
    {"truth_drift_per_rev", "/truth/drift_per_rev"}, {"truth_captured", "/truth/captured"},
    {"retarget_status", "/retarget/status"}, {"retarget_t_m", "/retarget/t_m"},
    {"retarget_dv_change_norm", "/retarget/dv_change_norm"},
    {"retarget_miss_norm", "/retarget/miss_norm"},
    {"retarget_drift_per_rev", "/retarget/drift_per_rev"},
    {"min_distance", "/safety/min_distance/distance"},
    {"min_radial_cross_track", "/safety/passive/min_radial_cross_track/distance"}};
} // namespace

const Command truth_command{
    "truth", true, commands::setup_of<TruthOptions, commands::declare_truth>,
    commands::run_of<TruthOptions, run_truth>, truth_columns};

} // namespace massx
