#include "massx/report.hpp"

#include "render_util.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <unistd.h>

namespace massx {

using json = nlohmann::ordered_json;
using render::consts;
using render::finish;
using render::fixed;
using render::v3;
using render::vec;
using render::warnings_json;

namespace {

/// A CW orbit as a motion r(θ) = offset + secular θ + cos θ · cos_part + sin θ · sin_part,
/// θ = ω t (t absolute), every vector in frame f: eq. (5) regrouped, C1..C6 at c[0..5]
/// (x = C4 − 3 C1 θ + 2 C2 cos θ + 2 C3 sin θ, y = C6 cos θ + C5 sin θ,
/// z = 2 C1 − C3 cos θ + C2 sin θ in the paper's frame).
struct Motion {
    Vec3 offset, secular, cos_part, sin_part; ///< m
};

Motion motion_in(const Constants& c, Frame f) {
    return {from_paper(Vec3(c[3], 0.0, 2.0 * c[0]), f), from_paper(Vec3(-3.0 * c[0], 0.0, 0.0), f),
            from_paper(Vec3(2.0 * c[1], c[5], -c[2]), f), from_paper(Vec3(2.0 * c[2], c[4], c[1]), f)};
}

json orbit_json(const Constants& c, bool with_drift, Frame f) {
    const Shape sh = shape(c);
    json o{{"C", consts(c)}, {"A", sh.A}, {"B", sh.B}, {"phi", sh.phi}, {"psi", sh.psi}};
    if (with_drift) o["drift_per_rev"] = sh.drift_per_rev;
    const Motion m = motion_in(c, f);
    o["motion"] = {{"frame", std::string(frame_name(f))},
                   {"offset", vec(m.offset)},
                   {"secular", vec(m.secular)},
                   {"cos", vec(m.cos_part)},
                   {"sin", vec(m.sin_part)}};
    return o;
}

json header(const Scenario& sc) {
    return json{{"scenario", sc.name},
                {"frame", std::string(frame_name(sc.frame))},
                {"constants_frame", "paper"},
                {"mean_motion", sc.problem.omega}};
}

/// Each satellite's own velocity change at the exchange, in the scenario's frame: the thrower's
/// recoil at t_e and the catcher's impulse at t_m.
struct SatelliteDv {
    Vec3 thrower, catcher;
};
SatelliteDv satellite_dv(const Scenario& sc, const ExchangeResult& r) {
    return {from_paper(Vec3(r.thrower_after.tail<3>() - r.thrower_before.tail<3>()), sc.frame),
            from_paper(Vec3(r.catcher_after.tail<3>() - r.catcher_before.tail<3>()), sc.frame)};
}


json throw_json(const Scenario& sc, const ExchangeResult& r) {
    const Vec3 dv = from_paper(r.thrown.dv, sc.frame);
    json t{{"t_e", r.t_e},
           {"t_m", r.t_m},
           {"flight_time", r.t_m - r.t_e},
           {"u", r.thrown.u},
           {"s", 0.5 * r.thrown.u},
           {"delta", r.thrown.delta},
           {"status", std::string(to_string(r.thrown.status))}};
    if (r.ok()) {
        t["dv"] = vec(dv);
        t["dv_norm"] = dv.norm();
        const SatelliteDv own = satellite_dv(sc, r);
        t["thrower_dv"] = vec(own.thrower);
        t["thrower_dv_norm"] = own.thrower.norm();
        t["catcher_dv"] = vec(own.catcher);
        t["catcher_dv_norm"] = own.catcher.norm();
        t["conditioning"] = conditioning_json(sc, r.thrown.conditioning);
    }
    if (r.given) {
        t["aimed"] = false;
        t["miss"] = vec(from_paper(r.miss, sc.frame));
        t["miss_norm"] = r.miss.norm();
        t["captured"] = r.captured;
        t["payload"] = r.captured ? "caught" : "lost";
    }
    return t;
}

json after_json(const ExchangeResult& r, Frame f) {
    return json{{"thrower", orbit_json(r.thrower, true, f)},
                {"catcher", orbit_json(r.catcher, true, f)},
                {"relative", orbit_json(r.relative, true, f)}};
}

json events_json(const Scenario& sc, const ExchangeResult& r) {
    auto st = [&](const State& s) {
        const State f = from_paper(s, sc.frame);
        return json{{"position", vec(f.head<3>())}, {"velocity", vec(f.tail<3>())}};
    };
    return json{{"thrower_before", st(r.thrower_before)}, {"thrower_after", st(r.thrower_after)},
                {"payload_release", st(r.payload_release)},
                {"payload_arrival", st(r.payload_arrival)},
                {"catcher_before", st(r.catcher_before)}, {"catcher_after", st(r.catcher_after)}};
}

/// The drift in words: drift_per_rev = 6π C1 is minus the change of the along-track
/// coordinate per revolution, so a positive drift falls behind (the whole phrase is frame-free).
std::string drift_words(std::string_view who, std::string_view of, double drift) {
    const std::string d = fixed(std::abs(drift), 4);
    if (d.find_first_not_of("0.") == std::string::npos) return fmt::format("{} keeps its place", who);
    return fmt::format("{} {} {} by {} m per revolution", who, drift > 0 ? "falls behind" : "moves ahead of",
                       of, d);
}

std::string orbit_line(std::string_view who, const Constants& c) {
    const Shape sh = shape(c);
    const std::string words =
        who == "relative" ? drift_words("the thrower", "the catcher", sh.drift_per_rev)
                          : drift_words(who == "orbit" ? "the satellite" : who, "the reference point", sh.drift_per_rev);
    return fmt::format("  {:<9} C = [{}, {}, {}, {}, {}, {}] m   A = {} m  B = {} m  drift/rev = {} m ({})\n",
                       who, fixed(c[0], 4), fixed(c[1], 4), fixed(c[2], 4), fixed(c[3], 4),
                       fixed(c[4], 4), fixed(c[5], 4), fixed(sh.A, 4), fixed(sh.B, 4),
                       fixed(sh.drift_per_rev, 4), words);
}

/// The relative orbit in the scenario's frame, one line per axis: what the constants mean there.
std::string motion_text(const Constants& c, Frame f) {
    const Motion m = motion_in(c, f);
    const auto dirs = axis_directions(f);
    std::string out = fmt::format("  the relative orbit in the {} frame, r = offset + secular*theta + c*cos(theta) + "
                                  "s*sin(theta), theta = omega*t [m]:\n",
                                  frame_name(f));
    for (int k = 0; k < 3; ++k)
        out += fmt::format("    {} {:<14} offset {:>12}  secular {:>12}  c {:>12}  s {:>12}\n",
                           "xyz"[k], dirs[static_cast<std::size_t>(k)], fixed(m.offset[k], 4),
                           fixed(m.secular[k], 4), fixed(m.cos_part[k], 4), fixed(m.sin_part[k], 4));
    return out;
}

std::string exchange_text(const Scenario& sc, const ExchangeResult& r, const Safety& safety) {
    std::string out;
    const Vec3 dv = from_paper(r.thrown.dv, sc.frame);
    const double T = period(sc.problem.omega);
    out += fmt::format("  throw t_e = {:.3f} s, catch t_m = {:.3f} s, flight {:.3f} s = {:.4f} rev "
                       "(u = {:.6f} rad = {:.3f} deg, s = u/2 = {:.6f})\n",
                       r.t_e, r.t_m, r.t_m - r.t_e, (r.t_m - r.t_e) / T, r.thrown.u, r.thrown.u * 180.0 / pi,
                       0.5 * r.thrown.u);
    if (sc.show_revs)
        out += fmt::format("  t_e = {:.4f} rev, t_m = {:.4f} rev after the epoch\n", (r.t_e - sc.problem.epoch) / T,
                           (r.t_m - sc.problem.epoch) / T);
    if (r.given)
        out += fmt::format("  the throw as given, not aimed: at t_m the payload is {:.6f} m from the catcher: {}\n",
                           r.miss.norm(), r.captured ? "captured" : "MISSED, the payload is lost (the catcher keeps its orbit)");
    out += fmt::format("  dv = {} m/s [{} frame], |dv| = {:.6f} m/s (the payload's velocity "
                       "relative to the thrower)\n",
                       v3(dv), frame_name(sc.frame), dv.norm());
    const SatelliteDv own = satellite_dv(sc, r);
    out += fmt::format("  each satellite's velocity change: thrower (recoil) {} m/s, |{:.6f}|; "
                       "catcher (catch) {} m/s, |{:.6f}|\n",
                       v3(own.thrower), own.thrower.norm(), v3(own.catcher), own.catcher.norm());
    out += conditioning_text(r.thrown.conditioning);
    out += safety_text(sc, safety);
    out += "  after the exchange (constants of eq. (4), paper frame):\n";
    out += orbit_line("thrower", r.thrower);
    out += orbit_line("catcher", r.catcher);
    out += orbit_line("relative", r.relative);
    if (sc.frame != Frame::paper) out += motion_text(r.relative, sc.frame);
    return out;
}

/// CSV of exchanges, one row per solution (17 significant digits; vectors in the scenario's
/// frame). `extra` names columns before the common ones (e.g. "root", "value").
std::string exchange_csv_header(const Scenario& sc, const std::string& what, const std::string& extra) {
    return fmt::format("# massx {} of scenario {}; frame {}; units s, m, m/s; min_distance over safety_horizon "
                       "s after the catch\n"
                       "{}t_e,t_m,flight_time,dv_x,dv_y,dv_z,dv_norm,thrower_dv_norm,catcher_dv_norm,"
                       "relative_A,relative_B,drift_per_rev,min_distance,min_distance_t,"
                       "min_radial_cross_track,safety_horizon\n",
                       what, sc.name, frame_name(sc.frame), extra);
}

std::string exchange_csv_row(const Scenario& sc, const ExchangeResult& r, const Safety& sf,
                             const std::string& extra) {
    const Vec3 dv = from_paper(r.thrown.dv, sc.frame);
    const SatelliteDv own = satellite_dv(sc, r);
    const double thr = own.thrower.norm(), cat = own.catcher.norm();
    const Shape rel = shape(r.relative);
    return fmt::format("{}{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},"
                       "{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n",
                       extra, r.t_e, r.t_m, r.t_m - r.t_e, dv[0], dv[1], dv[2], dv.norm(), thr, cat, rel.A,
                       rel.B, rel.drift_per_rev, sf.min_distance.distance, sf.min_distance.t,
                       sf.passive.min_radial_cross_track.distance, sf.horizon);
}

} // namespace

json conditioning_json(const Scenario& sc, const ThrowConditioning& k) {
    // a singular transfer's infinities would print as null: they stay absent instead
    json j{{"miss_per_dv", k.miss_per_dv},
           {"miss_per_throw_time", vec(from_paper(k.miss_per_te, sc.frame))},
           {"miss_per_throw_time_norm", k.miss_per_te.norm()}};
    if (std::isfinite(k.dv_per_miss)) j["dv_per_miss"] = k.dv_per_miss;
    if (std::isfinite(k.condition_number)) j["condition_number"] = k.condition_number;
    j["ill_conditioned"] = k.ill_conditioned();
    j["ill_conditioned_threshold"] = ill_conditioned_threshold;
    return j;
}

std::string conditioning_text(const ThrowConditioning& k) {
    return fmt::format("  conditioning: 1 mm/s of dv error moves the catch by up to {:.4g} m, 1 s of throw-time "
                       "error by {:.4g} m; 1 cm of aim error needs up to {:.4g} mm/s; condition number "
                       "{:.4g}{}\n",
                       1e-3 * k.miss_per_dv, k.miss_per_te.norm(), 10.0 * k.dv_per_miss, k.condition_number,
                       k.ill_conditioned() ? fmt::format(" (ILL-CONDITIONED: above {:g})", ill_conditioned_threshold)
                                           : "");
}

json safety_json(const Safety& s) {
    // no nulls (a NaN prints as null): an approach that does not happen is {"found": false}
    auto approach = [](const std::optional<Approach>& a) {
        return a ? json{{"found", true}, {"distance", a->distance}, {"t", a->t}} : json{{"found", false}};
    };
    const PassiveSafety& p = s.passive;
    json passive{{"min_radial_cross_track", approach(p.min_radial_cross_track)},
                 {"de", json::array({p.de[0], p.de[1]})},
                 {"di", json::array({p.di[0], p.di[1]})}};
    if (p.ei_angle_deg) passive["ei_angle_deg"] = *p.ei_angle_deg; // absent: δe or δi is zero
    passive["radial_offset"] = p.radial_offset;
    return json{{"horizon_revs", s.revs},
                {"horizon", s.horizon},
                {"min_distance", approach(s.min_distance)},
                {"passive", std::move(passive)},
                {"payload_thrower", approach(s.payload_thrower)},
                {"payload_catcher", approach(s.payload_catcher)}};
}

std::string at_time(const Scenario& sc, double t) {
    std::string out = fmt::format("t = {:.3f} s", t);
    if (sc.show_revs) out += fmt::format(" ({:.4f} rev)", (t - sc.problem.epoch) / period(sc.problem.omega));
    return out;
}

std::string safety_text(const Scenario& sc, const Safety& s) {
    const PassiveSafety& p = s.passive;
    std::string out = fmt::format("  safety (CW, from the throw to {:g} revolutions ({:.0f} s) after the catch):\n",
                                  s.revs, s.horizon);
    out += fmt::format("    closest thrower-catcher   {:.3f} m at {}\n", s.min_distance.distance,
                       at_time(sc, s.min_distance.t));
    out += fmt::format("    radial/cross-track min    {:.3f} m at {} (passive safety; a.de = ({:.3f}, "
                       "{:.3f}) m, a.di = ({:.3f}, {:.3f}) m, {})\n",
                       p.min_radial_cross_track.distance, at_time(sc, p.min_radial_cross_track.t), p.de[0], p.de[1],
                       p.di[0], p.di[1],
                       p.ei_angle_deg ? fmt::format("{:.1f} deg apart", *p.ei_angle_deg)
                                      : std::string("one of them is zero"));
    out += s.payload_thrower
               ? fmt::format("    payload-thrower           closest return {:.3f} m at {}\n",
                             s.payload_thrower->distance, at_time(sc, s.payload_thrower->t))
               : std::string("    payload-thrower           none: the payload moves away from the thrower all the flight\n");
    out += s.payload_catcher
               ? fmt::format("    payload-catcher           closest pass {:.3f} m at {}, before the catch\n",
                             s.payload_catcher->distance, at_time(sc, s.payload_catcher->t))
               : std::string("    payload-catcher           none: the payload closes in on the catcher all the way\n");
    return out;
}

std::string warning_lines(const std::vector<Warning>& ws) {
    std::string out;
    for (const Warning& w : ws) out += "warning: " + w.message + "\n";
    return out;
}

std::string render_propagate(const Scenario& sc, std::string_view body, const Constants& c,
                             const std::vector<Sample>& states, Format f, json* json_out) {
    const Shape sh = shape(c);
    if (f == Format::json) {
        json j = header(sc);
        j["body"] = std::string(body);
        j["C"] = consts(c);
        j["A"] = sh.A;
        j["B"] = sh.B;
        j["phi"] = sh.phi;
        j["psi"] = sh.psi;
        j["drift_per_rev"] = sh.drift_per_rev;
        // the same orbit as the scenario can be given it (a body's "relative_orbit")
        j["relative_orbit"] = {{"drift_per_rev", sh.drift_per_rev}, {"along_track_offset", c[3]},
                               {"A", sh.A}, {"B", sh.B}, {"phi_deg", sh.phi * 180.0 / pi},
                               {"psi_deg", sh.psi * 180.0 / pi}};
        json arr = json::array();
        for (const auto& s : states) {
            const State x = from_paper(s.state, sc.frame);
            arr.push_back({{"t", s.t}, {"position", vec(x.head<3>())}, {"velocity", vec(x.tail<3>())}});
        }
        j["states"] = std::move(arr);
        return finish(std::move(j), json_out);
    }
    if (f == Format::csv) {
        std::string out = fmt::format("# massx propagate: {} of scenario {}; frame {}; units s, m, m/s\n"
                                      "t,x,y,z,vx,vy,vz\n",
                                      body, sc.name, frame_name(sc.frame));
        for (const auto& s : states) {
            const State x = from_paper(s.state, sc.frame);
            out += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", s.t,
                               x[0], x[1], x[2], x[3], x[4], x[5]);
        }
        return out;
    }
    std::string out = fmt::format("{}: {} ({} frame)\n", sc.name, body, frame_name(sc.frame));
    out += orbit_line("orbit", c);
    out += sc.show_revs ? fmt::format("  phases: phi = {:.6f} rad = {:.3f} deg, psi = {:.6f} rad = {:.3f} deg\n",
                                      sh.phi, sh.phi * 180.0 / pi, sh.psi, sh.psi * 180.0 / pi)
                        : fmt::format("  phases: phi = {:.6f} rad, psi = {:.6f} rad\n", sh.phi, sh.psi);
    out += fmt::format("  {:>12} {:>14} {:>14} {:>14} {:>12} {:>12} {:>12}\n", "t [s]", "x [m]",
                       "y [m]", "z [m]", "vx [m/s]", "vy [m/s]", "vz [m/s]");
    for (const auto& s : states) {
        const State x = from_paper(s.state, sc.frame);
        out += fmt::format("  {:12.3f} {:14.6f} {:14.6f} {:14.6f} {:12.6f} {:12.6f} {:12.6f}\n", s.t,
                           x[0], x[1], x[2], x[3], x[4], x[5]);
    }
    return out;
}

std::string render_exchange(const Scenario& sc, const ExchangeReport& rep, Format f, json* json_out) {
    const ExchangeResult& r = rep.exchange;
    if (f == Format::json) {
        json j = header(sc);
        j["warnings"] = warnings_json(rep.warnings);
        j["throw"] = throw_json(sc, r);
        if (r.ok()) {
            j["after"] = after_json(r, sc.frame);
            j["safety"] = safety_json(*rep.safety);
            j["events"] = events_json(sc, r);
        } else {
            j["reason"] = std::string(explain(r.thrown.status));
        }
        return finish(std::move(j), json_out);
    }
    if (f == Format::csv)
        return exchange_csv_header(sc, "exchange", "") + (r.ok() ? exchange_csv_row(sc, r, *rep.safety, "") : "");
    std::string out = fmt::format("{}: exchange ({} frame)\n", sc.name, frame_name(sc.frame));
    if (!r.ok())
        return out + fmt::format("  no throw reaches the catcher: {} (t_e = {} s, t_m = {} s)\n",
                                 explain(r.thrown.status), r.t_e, r.t_m);
    out += exchange_text(sc, r, *rep.safety);
    out += fmt::format("  states at the events ({} frame; position m, velocity m/s):\n", frame_name(sc.frame));
    auto event = [&](std::string_view what, double t, const State& st) {
        const State f = from_paper(st, sc.frame);
        out += fmt::format("    {:<18} t = {:>12.3f} s{}  r = {}  v = {}\n", what, t,
                           sc.show_revs ? fmt::format(" ({:7.4f} rev)", (t - sc.problem.epoch) / period(sc.problem.omega))
                                        : std::string(),
                           v3(f.head<3>(), 3), v3(f.tail<3>(), 6));
    };
    event("thrower, before", r.t_e, r.thrower_before);
    event("thrower, after", r.t_e, r.thrower_after);
    event("payload, released", r.t_e, r.payload_release);
    event("payload, arriving", r.t_m, r.payload_arrival);
    event("catcher, before", r.t_m, r.catcher_before);
    event("catcher, after", r.t_m, r.catcher_after);
    return out;
}

std::string render_drift_stop(const Scenario& sc, const DriftStopReport& rep, Format f, json* json_out) {
    const DriftStopResult& r = rep.result;
    const DriftStopRequest& q = rep.request;
    const bool both_closed = rep.both_closed;
    const std::size_t found = r.solutions.size();
    const bool short_of = r.status == DriftStopStatus::ok && found < r.requested;
    const std::string lo_src = q.lo_source.empty() ? "default" : q.lo_source;
    const std::string hi_src =
        q.hi_source.empty() ? fmt::format("default: until {} root{} {} found, at most {} periods",
                                          r.requested, r.requested == 1 ? "" : "s",
                                          r.requested == 1 ? "is" : "are",
                                          max_window_periods)
                            : q.hi_source;
    if (f == Format::json) {
        json j = header(sc);
        j["warnings"] = warnings_json(rep.warnings);
        j["problem"] = both_closed ? "both-closed" : "drift-stop";
        j["status"] = std::string(to_string(r.status));
        json wj{{"flight_time", json::array({r.flight_lo, r.flight_hi})},
                {"flight_time_source", json::array({lo_src, hi_src})},
                {"open_ended", r.open_ended}};
        if (q.options.max_throw_speed) {
            wj["max_throw_speed"] = *q.options.max_throw_speed;
            wj["max_throw_speed_source"] = q.speed_source;
        }
        if (q.options.max_miss_sensitivity) {
            wj["max_miss_sensitivity"] = *q.options.max_miss_sensitivity;
            wj["max_miss_sensitivity_source"] = q.sensitivity_source;
        }
        j["window"] = std::move(wj);
        j["requested"] = r.requested;
        j["found"] = found;
        j["rejected_singular"] = r.rejected_singular;
        j["rejected_speed"] = r.rejected_speed;
        j["rejected_sensitivity"] = r.rejected_sensitivity;
        if (r.slowest_dropped_speed) j["slowest_dropped_speed"] = *r.slowest_dropped_speed;
        if (r.flight_below) j["flight_below"] = *r.flight_below;
        if (r.flight_above) j["flight_above"] = *r.flight_above;
        if (!r.reason.empty()) j["reason"] = r.reason;
        json arr = json::array();
        for (std::size_t i = 0; i < r.solutions.size(); ++i) {
            const ExchangeResult& s = r.solutions[i];
            json e = throw_json(sc, s);
            e["after"] = after_json(s, sc.frame);
            e["safety"] = safety_json(rep.safety[i]);
            arr.push_back(std::move(e));
        }
        j["solutions"] = std::move(arr);
        return finish(std::move(j), json_out);
    }
    if (f == Format::csv) {
        std::string out = exchange_csv_header(sc, both_closed ? "solve-drift-stop --both-closed" : "solve-drift-stop", "root,");
        for (std::size_t i = 0; i < r.solutions.size(); ++i)
            out += exchange_csv_row(sc, r.solutions[i], rep.safety[i], fmt::format("{},", i + 1));
        return out;
    }
    std::string out = fmt::format(
        "{}: {} ({} frame)\n  window: flight time t_m - t_e in [{:.3f}, {:.3f}] s (lower bound: {}; "
        "upper bound: {})",
        sc.name, both_closed ? "close both orbits (paper 2.2)" : "stop the relative drift (paper 2.1)",
        frame_name(sc.frame), r.flight_lo, r.flight_hi, lo_src, hi_src);
    out += q.options.max_throw_speed
               ? fmt::format(", |dv| <= {} m/s (from {})", *q.options.max_throw_speed, q.speed_source)
               : std::string(", no speed limit");
    out += q.options.max_miss_sensitivity
               ? fmt::format(", miss sensitivity <= {} m per m/s (from {})\n", *q.options.max_miss_sensitivity,
                             q.sensitivity_source)
               : std::string("\n");
    if (r.rejected_speed > 0)
        out += fmt::format("  {} root{} dropped: |dv| above max_throw_speed\n", r.rejected_speed,
                           r.rejected_speed == 1 ? "" : "s");
    if (r.rejected_sensitivity > 0)
        out += fmt::format("  {} root{} dropped: miss sensitivity above max_miss_sensitivity\n",
                           r.rejected_sensitivity, r.rejected_sensitivity == 1 ? "" : "s");
    if (r.status != DriftStopStatus::ok) return out + "  no solution: " + r.reason + "\n";
    for (std::size_t i = 0; i < r.solutions.size(); ++i) {
        out += fmt::format("root {}:\n", i + 1);
        out += exchange_text(sc, r.solutions[i], rep.safety[i]);
    }
    if (short_of)
        out += fmt::format("note: found {} of the {} roots requested in this window; widen it with "
                           "--window or search.flight_time\n",
                           found, r.requested);
    return out;
}

std::string render_error_budget(const Scenario& sc, const ErrorBudgetReport& rep, Format f, json* json_out) {
    const ErrorBudget& b = rep.budget;
    const std::string_view plan = rep.plan;
    auto fv = [&](const Vec3& v) { return from_paper(v, sc.frame); };
    const TimingBudget& t = b.timing;
    const VelocityBudget& v = b.velocity;
    const OffCenterBudget& o = b.offcenter;
    const std::optional<MissEllipsoid>& el = rep.miss_ellipsoid;
    if (f == Format::json) {
        json j = header(sc);
        j["warnings"] = warnings_json(rep.warnings);
        j["plan"] = json{{"t_e", b.t_e}, {"t_m", b.t_m}, {"flight_time", b.t_m - b.t_e},
                         {"u", sc.problem.omega * (b.t_m - b.t_e)}, {"source", std::string(plan)}};
        j["capture_radius"] = b.capture_radius;
        // A bound that no error reaches is "unbounded": true instead of a number.
        auto bound = [](json& o, const char* key, double x) {
            if (std::isfinite(x) && x < 1e300) o[key] = x;
            else o[std::string(key) + "_unbounded"] = true;
        };
        json tj{{"sensitivity", vec(fv(t.sensitivity))}, {"sensitivity_norm", t.sensitivity.norm()}};
        bound(tj, "max_error_linear", t.max_error_linear);
        tj["max_early"] = t.max_early;
        tj["max_late"] = t.max_late;
        j["timing"] = std::move(tj);
        json vj{{"A", v.A}, {"B", v.B}, {"C", v.C}, {"D", v.D}};
        bound(vj, "equal_component_bound", v.equal_component_bound);
        vj["worst_direction_bound"] = v.worst_direction_bound;
        vj["worst_direction"] = vec(fv(v.worst_direction));
        bound(vj, "best_direction_bound", v.best_direction_bound);
        vj["best_direction"] = vec(fv(v.best_direction));
        if (el) {
            json axes = json::array();
            for (int i = 0; i < 3; ++i) axes.push_back(vec(fv(el->axes.col(i))));
            vj["miss_ellipsoid"] = json{{"sigma", vec(el->sigma)}, {"axes", axes}};
        }
        j["velocity"] = std::move(vj);
        j["offcenter"] = json{{"com_shift", o.com_shift},
                              {"max_delta_c1", o.max_delta_c1},
                              {"max_drift_per_rev", o.max_drift_per_rev},
                              {"worst_direction", vec(fv(o.worst_direction))},
                              {"delta_constants", consts(o.delta_constants)},
                              {"max_delta_constants", consts(o.max_delta_constants)}};
        if (b.monte_carlo) {
            const MonteCarloResult& m = *b.monte_carlo;
            json mp, dp;
            for (std::size_t k = 0; k < percentile_levels.size(); ++k) {
                const std::string key = fmt::format("p{}", percentile_levels[k]);
                mp[key] = m.miss_percentiles[k];
                dp[key] = m.drift_percentiles[k];
            }
            j["monte_carlo"] = json{{"samples", m.samples},
                                    {"seed", m.seed},
                                    {"captured", m.captured},
                                    {"capture_probability", m.capture_probability},
                                    {"ci95", json::array({m.ci95[0], m.ci95[1]})},
                                    {"miss_percentiles", mp},
                                    {"drift_per_rev_abs_percentiles", dp},
                                    {"drift_per_rev_mean", m.drift_mean}};
        }
        return finish(std::move(j), json_out);
    }
    std::string out = fmt::format("{}: error budget ({} frame), plan from {}: t_e = {:.3f} s, "
                                  "t_m = {:.3f} s (u = {:.4f}), capture radius R = {} m\n",
                                  sc.name, frame_name(sc.frame), plan, b.t_e, b.t_m,
                                  sc.problem.omega * (b.t_m - b.t_e), b.capture_radius);
    out += fmt::format("throw time (4.1): miss = {} m/s x eps_t, |.| = {:.6f} m/s\n",
                       v3(fv(t.sensitivity)), t.sensitivity.norm());
    auto bnd = [](double x, std::string_view unit) {
        return std::isfinite(x) && x < 1e300 ? fmt::format("{:.6g} {}", x, unit) : std::string("unbounded");
    };
    out += fmt::format("  linear bound |eps_t| <= {}; exact: {:.6f} s early, {:.6f} s late\n",
                       bnd(t.max_error_linear, "s"), t.max_early, t.max_late);
    out += fmt::format("throw velocity (4.2): |miss|^2 w^2 = A ex^2 + B ey^2 + C ez^2 + 2D ex ez for a velocity "
                       "error (ex, ey, ez), with the dimensionless A = {:.6f}, B = {:.6f}, C = {:.6f}, D = {:.6f}\n",
                       v.A, v.B, v.C, v.D);
    out += fmt::format("  equal components: eps <= {}; worst direction {} : |eps| <= {:.6g} m/s; "
                       "best direction {} : |eps| <= {}\n",
                       bnd(v.equal_component_bound, "m/s"), v3(fv(v.worst_direction), 4),
                       v.worst_direction_bound, v3(fv(v.best_direction), 4),
                       bnd(v.best_direction_bound, "m/s"));
    if (el)
        out += fmt::format("  miss ellipsoid (1 sigma, axes in the {} frame): {:.6g} m along {}, {:.6g} m along {}, "
                           "{:.6g} m along {}\n",
                           frame_name(sc.frame), el->sigma[0], v3(fv(el->axes.col(0)), 4), el->sigma[1],
                           v3(fv(el->axes.col(1)), 4), el->sigma[2], v3(fv(el->axes.col(2)), 4));
    out += fmt::format("off-centre catch (4.3): centre of mass shift <= {:.6g} m, |dC1bar| <= {:.6g} m, "
                       "drift <= {:.6g} m per revolution (radial offset)\n",
                       o.com_shift, o.max_delta_c1, o.max_drift_per_rev);
    if (b.monte_carlo) {
        const MonteCarloResult& m = *b.monte_carlo;
        out += fmt::format("Monte Carlo: {} samples (seed {}): capture probability {:.6f} "
                           "(95% CI [{:.6f}, {:.6f}])\n",
                           m.samples, m.seed, m.capture_probability, m.ci95[0], m.ci95[1]);
        out += fmt::format("  miss [m]: median {:.4g}, p90 {:.4g}, p95 {:.4g}, p99 {:.4g}, max {:.4g}\n",
                           m.miss_percentiles[0], m.miss_percentiles[1], m.miss_percentiles[2],
                           m.miss_percentiles[3], m.miss_percentiles[4]);
        out += fmt::format("  |drift| per revolution after capture [m]: median {:.4g}, p95 {:.4g}, "
                           "max {:.4g}; mean drift {:.4g}\n",
                           m.drift_percentiles[0], m.drift_percentiles[2], m.drift_percentiles[4],
                           m.drift_mean);
    }
    return out;
}

std::string render_trajectory(const Scenario& sc, const ExchangeResult& r,
                              const TrajectoryTable& rows) {
    std::string out = fmt::format(
        "# massx trajectory of scenario {}; frame {}; units: t [s], position [m], velocity [m/s]\n"
        "# events: throw t_e = {:.17g} s, {} t_m = {:.17g} s; body relative = thrower - catcher "
        "after the exchange\n"
        "t,body,x,y,z,vx,vy,vz\n",
        sc.name, frame_name(sc.frame), r.t_e,
        r.captured ? "catch" : "catch missed (the payload is lost; its rows end where it passes)", r.t_m);
    for (const TrajectoryTable::Row& b : rows.rows) {
        const State& x = b.values;
        out += fmt::format("{:.17g},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", b.t,
                           b.body, x[0], x[1], x[2], x[3], x[4], x[5]);
    }
    return out;
}

std::string without_negative_zeros(std::string text) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size(); ++i) {
        const bool digit_before = i > 0 && (std::isdigit(static_cast<unsigned char>(text[i - 1])) != 0 ||
                                            text[i - 1] == '.' || text[i - 1] == 'e' || text[i - 1] == 'E');
        if (text[i] == '-' && !digit_before && i + 2 < text.size() && text[i + 1] == '0' && text[i + 2] == '.') {
            std::size_t j = i + 3;
            while (j < text.size() && text[j] == '0') ++j;
            const bool zero = j > i + 3 && (j == text.size() || std::isdigit(static_cast<unsigned char>(text[j])) == 0) &&
                              (j == text.size() || (text[j] != 'e' && text[j] != 'E'));
            if (zero) {
                if (i > 0 && text[i - 1] == ' ') out += ' ';
                continue; // the '-' dropped (or a space in its place)
            }
        }
        out += text[i];
    }
    return out;
}

namespace {

std::string temp_name(const std::string& path) {
    return path + ".tmp." + std::to_string(static_cast<long>(::getpid()));
}

} // namespace

void check_writable(const std::string& path) {
    const std::string tmp = temp_name(path);
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(path + ": cannot write here: " + std::strerror(errno));
    std::fclose(f);
    std::remove(tmp.c_str());
}

void write_file_atomically(const std::string& path, const std::string& content) {
    const std::string tmp = temp_name(path);
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(path + ": cannot write here: " + std::strerror(errno));
    const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size() &&
                    std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
    if (std::fclose(f) != 0 || !ok) {
        std::remove(tmp.c_str());
        throw InputError(path + ": writing failed");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        std::remove(tmp.c_str());
        throw InputError(path + ": cannot rename into place: " + why);
    }
}

namespace {

json window_json(const SearchWindow& w, std::string_view source) {
    json j{{"t_e", json::array({w.te_lo, w.te_hi})},
           {"flight_time", json::array({w.flight_lo, w.flight_hi})}};
    if (w.max_throw_speed) j["max_throw_speed"] = *w.max_throw_speed; // absent: no limit
    if (w.max_miss_sensitivity) j["max_miss_sensitivity"] = *w.max_miss_sensitivity;
    if (w.min_separation) {
        j["min_separation"] = *w.min_separation;
        j["separation_revs"] = w.separation_revs;
    }
    j["source"] = std::string(source);
    return j;
}

json optimum_json(const Scenario& sc, const Optimum& o, const Safety& safety) {
    json t = throw_json(sc, o.exchange);
    t["value"] = o.value;
    t["constraint_violation"] = o.constraint_violation;
    t["active_bounds"] = o.active_bounds;
    t["after"] = after_json(o.exchange, sc.frame);
    t["safety"] = safety_json(safety);
    return t;
}

std::string_view value_unit(Objective o) {
    switch (o) {
    case Objective::closest: return "m^2";
    case Objective::min_dv: return "(m/s)^2";
    case Objective::min_time: return "s";
    }
    return "";
}

/// What binds in an infeasible search, and the values that are reachable (null: none found).
json infeasibility_json(const Infeasibility& d) {
    auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
    return {{"binding", d.binding},
            {"flight_below", opt(d.flight_below)},
            {"flight_above", opt(d.flight_above)},
            {"flight_horizon", d.flight_horizon},
            {"t_e_from", opt(d.t_e_from)},
            {"cheapest_speed", opt(d.cheapest_speed)},
            {"cheapest_keeps_separation", d.cheapest_keeps_separation},
            {"widest_separation", opt(d.widest_separation)},
            {"widest_within_speed", d.widest_within_speed},
            {"least_miss_sensitivity", opt(d.least_miss_sensitivity)}};
}
} // namespace

std::string render_optimize(const Scenario& sc, const OptimizeReport& rep, Format f, json* json_out) {
    const OptimizeResult& r = rep.result;
    const std::string_view window_source = rep.window_source;
    const SearchWindow& w = r.window;
    if (f == Format::json) {
        json j = header(sc);
        j["warnings"] = warnings_json(rep.warnings);
        j["objective"] = std::string(to_string(r.objective));
        j["status"] = std::string(to_string(r.status));
        j["window"] = window_json(w, window_source);
        if (r.objective == Objective::closest) {
            const Shape target = shape(thrower_constants(sc.problem) - catcher_constants(sc.problem));
            j["target"] = {{"A", target.A}, {"B", target.B}};
        }
        if (!r.reason.empty()) j["reason"] = r.reason;
        if (r.infeasibility) j["infeasibility"] = infeasibility_json(*r.infeasibility);
        if (!r.optima.empty()) {
            json arr = json::array();
            for (std::size_t i = 0; i < r.optima.size(); ++i) arr.push_back(optimum_json(sc, r.optima[i], rep.safety[i]));
            j["best"] = arr.front();
            j["local_optima"] = std::move(arr);
        } else {
            j["best"] = nullptr;
            j["local_optima"] = json::array();
        }
        j["branches"] = r.branches;
        j["samples"] = r.samples;
        j["evaluations"] = r.evaluations;
        j["throw_evaluations"] = r.throw_evaluations;
        j["local_solves"] = r.local_solves;
        j["slsqp_solves"] = r.slsqp_solves;
        j["corrected"] = r.corrected;
        j["solver"] = "C1bar = 0 solved exactly on slices of constant t_e and of constant flight "
                      "time; every local minimum along a branch refined along it (regula falsi on "
                      "the objective's derivative along C1bar = 0), or by NLopt LD_SLSQP (analytic "
                      "gradients) where that does not apply; each result verified by a walk along "
                      "its branch";
        return finish(std::move(j), json_out);
    }
    if (f == Format::csv) {
        std::string out = exchange_csv_header(sc, fmt::format("optimize {} (best first)", to_string(r.objective)),
                                              "rank,value,");
        for (std::size_t i = 0; i < r.optima.size(); ++i)
            out += exchange_csv_row(sc, r.optima[i].exchange, rep.safety[i],
                                    fmt::format("{},{:.17g},", i + 1, r.optima[i].value));
        return out;
    }
    std::string out = fmt::format("{}: optimize {} subject to C1bar = 0 ({} frame)\n", sc.name,
                                  to_string(r.objective), frame_name(sc.frame));
    out += fmt::format("  window ({}): t_e in [{:.3f}, {:.3f}] s, flight time in [{:.3f}, {:.3f}] s",
                       window_source, w.te_lo, w.te_hi, w.flight_lo, w.flight_hi);
    out += w.max_throw_speed ? fmt::format(", |dv| <= {} m/s", *w.max_throw_speed)
                             : std::string(", no speed limit");
    if (w.max_miss_sensitivity) out += fmt::format(", miss sensitivity <= {} m per m/s", *w.max_miss_sensitivity);
    out += w.min_separation ? fmt::format(", separation >= {} m until {:g} revolutions after the catch\n",
                                          *w.min_separation, w.separation_revs)
                            : std::string("\n");
    if (r.status != OptimizeStatus::ok) return out + "  " + r.reason + "\n";
    const Optimum& b = r.optima.front();
    out += fmt::format("best: value = {:.6g} {}{}\n", b.value, value_unit(r.objective),
                       b.active_bounds.empty() ? std::string()
                                               : " (on the bound " + fmt::format("{}", fmt::join(b.active_bounds, ", ")) + ")");
    if (r.objective == Objective::min_dv)
        out += fmt::format("  |dv| = {:.6f} m/s (the objective is |dv|^2)\n", b.exchange.thrown.dv.norm());
    if (r.objective == Objective::closest) {
        const Shape target = shape(thrower_constants(sc.problem) - catcher_constants(sc.problem));
        const Shape got = shape(b.exchange.relative);
        out += fmt::format("  target A = {:.4f} m, B = {:.4f} m (the relative orbit before the exchange); "
                           "reached Abar = {:.4f} m, Bbar = {:.4f} m\n",
                           target.A, target.B, got.A, got.B);
    }
    out += exchange_text(sc, b.exchange, rep.safety.front());
    out += fmt::format("  |C1bar| = {:.3g} m\n", b.constraint_violation);
    if (r.optima.size() > 1) {
        out += fmt::format("other local optima ({}):\n  {:>12} {:>12} {:>12} {:>10} {:>14} {:>14}\n",
                           r.optima.size() - 1, "t_e [s]", "t_m [s]", "flight [s]", "|dv| [m/s]",
                           fmt::format("value [{}]", value_unit(r.objective)), "closest [m]");
        for (std::size_t i = 1; i < r.optima.size() && i < 11; ++i) {
            const auto& o = r.optima[i];
            out += fmt::format("  {:12.3f} {:12.3f} {:12.3f} {:10.6f} {:14.6g} {:14.3f}\n", o.exchange.t_e,
                               o.exchange.t_m, o.exchange.t_m - o.exchange.t_e,
                               o.exchange.thrown.dv.norm(), o.value,
                               rep.safety[i].min_distance.distance);
        }
    }
    out += fmt::format("  {} branch(es) of C1bar = 0, {} feasible samples, {} evaluations, {} local solves ({} by SLSQP)\n",
                       r.branches, r.samples, r.evaluations, r.local_solves, r.slsqp_solves);
    return out;
}

} // namespace massx
