// Rendering the truth subcommand's report (reports.hpp's TruthReport) and its trajectory file:
// formatting only.
#include "massx/report.hpp"

#include "render_util.hpp"

#include <fmt/format.h>

#include <array>

namespace massx {

using render::json;
using render::vec;

namespace {

json drag_json(const TruthModel& m) {
    if (!m.drag) return nullptr;
    auto b = [](const DragBody& d) { return json{{"cd", d.cd}, {"area", d.area}}; };
    return {{"atmosphere", "exponential (Vallado table 8-4), co-rotating"},
            {"thrower", b(m.drag->thrower)}, {"payload", b(m.drag->payload)},
            {"catcher", b(m.drag->catcher)}, {"rotation_rate", m.drag->rotation_rate}};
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

json truth_json(const Scenario& sc, const TruthReport& r) {
    const TruthModel& m = r.model;
    const ThrowTimes& t = r.times;
    const ExchangeResult& ex = r.exchange;
    const TruthFlight& f = r.flight;
    const Shape cw_rel = shape(ex.relative);
    json j{{"scenario", sc.name}, {"frame", std::string(frame_name(sc.frame))},
           {"warnings", render::warnings_json(r.warnings)}};
    j["plan"] = {{"t_e", t.t_e}, {"t_m", t.t_m}, {"dv", vec(from_paper(ex.thrown.dv, sc.frame))},
                 {"dv_norm", ex.thrown.dv.norm()}, {"source", r.source}};
    if (ex.given) j["plan"]["aimed"] = false;
    j["plan"]["conditioning"] = conditioning_json(sc, ex.thrown.conditioning);
    j["model"] = {{"gravity", m.j2 ? "j2" : "two-body"}, {"mu", m.reference.mu},
                  {"earth_radius", m.earth_radius}, {"j2", m.j2 ? m.j2_coefficient : 0.0},
                  {"drag", drag_json(m)}, {"rtol", m.rtol},
                  {"precision", m.extended ? "extended" : "double"}, {"revs", r.revs},
                  {"reference", {{"radius", m.reference.radius},
                                 {"inclination_deg", *sc.orientation.inclination_deg},
                                 {"raan_deg", sc.orientation.raan_deg},
                                 {"arg_latitude_deg", sc.orientation.arg_latitude_deg}}}};
    j["cw"] = {{"miss_norm", ex.miss.norm()}, {"drift_per_rev", cw_rel.drift_per_rev}, {"A", cw_rel.A}, {"B", cw_rel.B}};
    if (ex.given) j["cw"]["captured"] = ex.captured;
    j["safety"] = safety_json(r.safety);
    const Approach closest = *f.closest; // the same horizon, the plan's own flight
    const char* drift_of = f.captured ? "thrower and catcher, the payload aboard the catcher"
                                      : "thrower and catcher, the payload lost";
    j["truth"] = {{"miss", vec(from_paper(f.miss, sc.frame))}, {"miss_norm", f.miss_norm},
                  {"captured", f.captured}, {"capture_radius", r.capture_radius},
                  {"payload", f.captured ? "caught" : "lost"}, {"drift_per_rev", f.drift_per_rev},
                  {"drift_rate_per_day", f.drift_rate_per_day}, {"drift_of", drift_of}, {"A", f.A}, {"B", f.B},
                  {"min_distance", {{"t", closest.t}, {"distance", closest.distance}}}};
    if (r.retarget) {
        const Retarget& rt = *r.retarget;
        const Vec3 change = rt.dv - ex.thrown.dv;
        j["retarget"] = {{"status", std::string(to_string(rt.status))}, {"t_e", rt.t_e}, {"t_m", rt.t_m},
                         {"dv", vec(from_paper(rt.dv, sc.frame))}, {"dv_norm", rt.dv.norm()},
                         {"dv_change", vec(from_paper(change, sc.frame))},
                         {"dv_change_norm", change.norm()}, {"t_m_change", rt.t_m - t.t_m},
                         {"miss_norm", rt.miss_norm}, {"drift_per_rev", rt.drift_per_rev},
                         {"iterations", rt.iterations}, {"drift_iterations", rt.drift_iterations}};
        if (r.retargeted) j["retarget"]["drift_rate_per_day"] = r.retargeted->drift_rate_per_day;
        if (!rt.ok()) j["retarget"]["reason"] = rt.reason;
        if (!rt.ok()) {
            j["retarget"]["reason"] = rt.reason;
            j["retarget"]["ill_conditioned"] = rt.ill_conditioned;
        }
    }
    j["flight"] = flight_json(sc, m, r.retargeted ? "retargeted" : "plan", r.flown, r.written());
    return j;
}

std::string truth_text(const Scenario& sc, const TruthReport& r) {
    const TruthModel& m = r.model;
    const ThrowTimes& t = r.times;
    const ExchangeResult& ex = r.exchange;
    const TruthFlight& f = r.flight;
    const Shape cw_rel = shape(ex.relative);
    const Vec3 miss = from_paper(f.miss, sc.frame);
    std::string text = fmt::format(
        "{}: truth ({} frame), {} gravity{}{}, reference orbit r = {:.1f} m, i = {} deg\n"
        "  plan ({}): t_e = {:.3f} s, t_m = {:.3f} s, |dv| = {:.6f} m/s{}\n"
        "  {:>10} {:>14} {:>16} {:>12} {:>12}\n"
        "  {:>10} {:>14.6f} {:>16.6f} {:>12.4f} {:>12.4f}\n"
        "  {:>10} {:>14.6f} {:>16.6f} {:>12.4f} {:>12.4f}\n"
        "  truth miss = ({:.6f}, {:.6f}, {:.6f}) m [{} frame]: {} (capture radius {} m)\n",
        sc.name, frame_name(sc.frame), m.j2 ? "two-body + J2" : "two-body",
        m.drag ? " + drag" : "", m.extended ? ", extended precision (long double)" : "", m.reference.radius,
        *sc.orientation.inclination_deg, r.source, t.t_e, t.t_m, ex.thrown.dv.norm(),
        ex.given ? " (flown as given, not aimed)" : "", "", "miss [m]",
        "drift [m/rev]", "A [m]", "B [m]", "CW", ex.miss.norm(), cw_rel.drift_per_rev, cw_rel.A, cw_rel.B,
        "truth", f.miss_norm, f.drift_per_rev, f.A, f.B, miss[0], miss[1], miss[2], frame_name(sc.frame),
        f.captured ? "captured" : "MISSED", r.capture_radius);
    if (!f.captured)
        text += "  the payload is lost: it flies on by itself; the truth drift is that of thrower and catcher "
                "without it\n";
    if (m.drag)
        text += fmt::format("  with drag the truth drift changes by {:+.3e} m/rev per day\n", f.drift_rate_per_day);
    text += conditioning_text(ex.thrown.conditioning);
    text += safety_text(sc, r.safety);
    const Approach closest = *f.closest;
    text += fmt::format("    in truth: closest thrower-catcher {:.3f} m at t = {:.3f} s (the same horizon, the "
                        "integrated motion)\n",
                        closest.distance, closest.t);
    if (r.retarget) {
        const Retarget& rt = *r.retarget;
        const Vec3 change = rt.dv - ex.thrown.dv;
        const Vec3 dv = from_paper(rt.dv, sc.frame);
        text += fmt::format("retarget: {}: t_m = {:.6f} s ({:+.6f} s), dv = ({:.6f}, {:.6f}, {:.6f}) m/s "
                            "(change {:.3e} m/s), miss {:.2e} m, drift {:.2e} m/rev, {} flights\n",
                            to_string(rt.status), rt.t_m, rt.t_m - t.t_m, dv[0], dv[1], dv[2], change.norm(), rt.miss_norm,
                            rt.drift_per_rev, rt.iterations);
        if (m.drag && r.retargeted)
            text += fmt::format("  with drag that drift then changes by {:+.3e} m/rev per day: it is stopped at the "
                                "catch, not for good\n",
                                r.retargeted->drift_rate_per_day);
    }
    if (r.files && r.retargeted) text += "  --trajectory and --oem: the retargeted flight\n";
    return text;
}

} // namespace

std::string render_truth(const Scenario& sc, const TruthReport& r, Format f, json* out) {
    if (f == Format::json) return render::finish(truth_json(sc, r), out);
    return truth_text(sc, r);
}

std::string render_truth_trajectory(const Scenario& sc, const TruthModel& m, const TruthFlight& f, double t_e,
                                    double t_m, const TrajectoryTable& rows) {
    std::string out = fmt::format(
        "# massx truth trajectory of scenario {}; frame {} (bodies: CW coordinates about the "
        "Keplerian reference point, which J2 and drag move them all away from; relative: the "
        "thrower about the catcher in the catcher's frame); units s, m, m/s; {} gravity{}; events: throw t_e = {} s, catch t_m = {} s{}\n"
        "t,body,x,y,z,vx,vy,vz\n",
        sc.name, frame_name(sc.frame), m.j2 ? "two-body + J2" : "two-body", m.drag ? " + drag" : "",
        t_e, t_m, f.captured ? "" : " (missed: the payload is lost and flies on)");
    for (const TrajectoryTable::Row& r : rows.rows) {
        const State& fs = r.values;
        out += fmt::format("{},{},{},{},{},{},{},{}\n", r.t, r.body, fs[0], fs[1], fs[2], fs[3], fs[4], fs[5]);
    }
    return out;
}

} // namespace massx
