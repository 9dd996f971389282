#include "massx/scenario.hpp"

#include "massx/oem.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

namespace massx {

using json = nlohmann::json;

namespace {

constexpr int max_depth = 64;

/// Longest JSON value quoted in a message, characters.
constexpr std::size_t max_quote = 60;

/// A mean motion in (max_mean_motion, this] 1/s is taken for revolutions per day in the message
/// (LEO to GEO is 1 to 16 revolutions per day).
constexpr double max_rev_per_day_hint = 20.0;

/// Largest errors.seed: 2^53, the largest integer up to which a JSON number (a double) holds
/// every integer.
constexpr double max_seed = 9007199254740992.0;

/// A radius below the Earth's surface is hinted at as an altitude (m) when R_E + it is an orbit
/// from min_altitude_hint above the surface to max_orbit_hint from the centre (LEO to beyond
/// GEO), else as kilometres when it would be such an orbit read in km.
constexpr double min_altitude_hint = 1e5;
constexpr double max_orbit_hint = 5e7;

/// Largest orbit.altitude (m): the Moon's distance.
constexpr double max_altitude = 4e8;

constexpr double seconds_per_day = 86400.0;

std::string quote(const json& v) {
    std::string s = v.dump();
    if (s.size() > max_quote) s = s.substr(0, max_quote - 3) + "...";
    return s;
}

[[noreturn]] void fail(const std::string& source, const std::string& path, const std::string& what) {
    throw InputError(fmt::format("{}: {}: {}", source, path.empty() ? "/" : path, what));
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
        }
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

/// Reads one JSON object, checking keys against the allowed ones.
class Reader {
  public:
    Reader(const std::string& source, const json& obj, std::string path,
           std::span<const std::string_view> allowed)
        : src_(source), obj_(obj), path_(std::move(path)) {
        if (!obj_.is_object()) fail(src_, path_, "must be an object, got " + quote(obj_));
        for (const auto& [key, value] : obj_.items()) {
            if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
            std::string msg = fmt::format("unknown key \"{}\"", key);
            if (auto near = nearest_name(key, allowed)) {
                msg += fmt::format("; did you mean \"{}\"?", *near);
            } else {
                msg += "; valid keys:";
                for (auto a : allowed) {
                    msg += ' ';
                    msg += a;
                }
            }
            fail(src_, path_ + "/" + key, msg);
        }
    }

    [[nodiscard]] bool has(const char* key) const { return obj_.contains(key); }
    [[nodiscard]] std::string at(const char* key) const { return path_ + "/" + key; }
    [[nodiscard]] const json& raw(const char* key) const { return obj_.at(key); }

    [[nodiscard]] const json& need(const char* key) const {
        if (!obj_.contains(key)) fail(src_, at(key), "required field is missing");
        return obj_.at(key);
    }

    [[nodiscard]] double number(const char* key) const { return as_number(need(key), at(key)); }

    [[nodiscard]] std::optional<double> maybe_number(const char* key) const {
        if (!has(key)) return std::nullopt;
        return as_number(obj_.at(key), at(key));
    }

    [[nodiscard]] double positive(const char* key) const {
        const double v = number(key);
        if (!(v > 0.0)) fail(src_, at(key), fmt::format("must be positive, got {}", v));
        return v;
    }

    [[nodiscard]] std::string string(const char* key, bool required) const {
        if (!has(key)) {
            if (required) fail(src_, at(key), "required field is missing");
            return {};
        }
        const json& v = obj_.at(key);
        if (!v.is_string()) fail(src_, at(key), "must be a string, got " + quote(v));
        return v.get<std::string>();
    }

    [[nodiscard]] Vec3 vector(const char* key) const {
        const json& v = need(key);
        if (!v.is_array() || v.size() != 3)
            fail(src_, at(key), "must be an array of 3 numbers, got " + quote(v));
        Vec3 out;
        for (int i = 0; i < 3; ++i)
            out[i] = as_number(v[static_cast<std::size_t>(i)], fmt::format("{}/{}", at(key), i));
        return out;
    }

    [[nodiscard]] Window window(const char* key) const {
        const json& v = need(key);
        if (!v.is_array() || v.size() != 2)
            fail(src_, at(key), "must be an array [lo, hi] of 2 numbers, got " + quote(v));
        Window w{as_number(v[0], at(key) + "/0"), as_number(v[1], at(key) + "/1")};
        if (!(w.hi > w.lo))
            fail(src_, at(key),
                 fmt::format("empty window: hi must exceed lo, got [{}, {}]", w.lo, w.hi));
        return w;
    }

    [[nodiscard]] double as_number(const json& v, const std::string& path) const {
        if (!v.is_number()) {
            std::string what = "must be a number, got " + quote(v);
            if (v.is_string()) what += " (a string; non-finite values are not accepted)";
            fail(src_, path, what);
        }
        const double d = v.get<double>();
        if (!std::isfinite(d)) fail(src_, path, "must be a finite number, got " + quote(v));
        return d;
    }

    [[nodiscard]] Reader child(const char* key, std::span<const std::string_view> allowed) const {
        return Reader(src_, need(key), at(key), allowed);
    }

    [[nodiscard]] const std::string& path() const { return path_; }

  private:
    const std::string& src_;
    const json& obj_;
    std::string path_;
};

constexpr std::array<std::string_view, 14> top_keys{
    "name", "description", "frame", "orbit", "epoch", "thrower", "catcher", "payload", "throw",
    "search", "errors", "truth", "epoch_utc", "campaign"};
constexpr std::array<std::string_view, 8> truth_keys{"gravity", "mu", "earth_radius", "j2", "rtol", "precision", "revs", "drag"};
constexpr std::array<std::string_view, 3> drag_keys{"thrower", "payload", "catcher"};
constexpr std::array<std::string_view, 2> drag_body_keys{"cd", "area"};
constexpr std::array<std::string_view, 8> error_keys{
    "capture_radius",         "throw_time_sigma",   "throw_velocity_sigma",
    "throw_velocity_covariance", "release_position_sigma", "catch_offset_sigma",
    "samples",                "seed"};
constexpr std::array<std::string_view, 7> orbit_keys{"mean_motion", "radius", "altitude", "mu", "inclination_deg",
                                                     "raan_deg", "arg_latitude_deg"};
constexpr std::array<std::string_view, 4> body_keys{"mass", "position", "velocity", "relative_orbit"};
constexpr std::array<std::string_view, 6> relative_orbit_keys{"drift_per_rev", "along_track_offset", "A",
                                                              "B", "phi_deg", "psi_deg"};
constexpr std::array<std::string_view, 1> payload_keys{"mass"};
constexpr std::array<std::string_view, 3> throw_keys{"t_e", "t_m", "dv"};
constexpr std::array<std::string_view, 5> search_keys{"t_e", "flight_time", "max_throw_speed",
                                                     "min_separation", "max_miss_sensitivity"};

json parse_json(std::string_view text, const std::string& source) {
    // Rejects duplicate keys and deep nesting while parsing, and keeps the path of the value being
    // read so that a number that overflows a double can be named.
    struct Level {
        bool object;
        std::set<std::string> keys;
        std::string key;
    };
    std::vector<Level> stack;
    auto path = [&] {
        std::string out;
        for (const auto& l : stack) out += "/" + (l.object ? l.key : std::string("#"));
        return out.empty() ? std::string("/") : out;
    };
    auto cb = [&](int depth, json::parse_event_t ev, json& parsed) {
        if (depth > max_depth)
            throw InputError(fmt::format("{}: {}: nesting deeper than {} levels is not a scenario",
                                         source, path(), max_depth));
        switch (ev) {
        case json::parse_event_t::object_start: stack.push_back({true, {}, ""}); break;
        case json::parse_event_t::array_start: stack.push_back({false, {}, ""}); break;
        case json::parse_event_t::object_end:
        case json::parse_event_t::array_end:
            if (!stack.empty()) stack.pop_back();
            break;
        case json::parse_event_t::key: {
            auto k = parsed.get<std::string>();
            if (!stack.empty()) {
                stack.back().key = k;
                if (!stack.back().keys.insert(k).second)
                    throw InputError(
                        fmt::format("{}: {}: duplicate key \"{}\"", source, path(), k));
            }
            break;
        }
        default: break;
        }
        return true;
    };
    try {
        return json::parse(text.begin(), text.end(), cb);
    } catch (const json::parse_error& e) {
        throw InputError(fmt::format("{}: malformed JSON: {}", source, e.what()));
    } catch (const json::out_of_range& e) {
        // the lexer reads the value before the callback sees it: the path is that of its key
        throw InputError(fmt::format("{}: {}: not a finite double ({})", source, path(), e.what()));
    } catch (const json::exception& e) {
        throw InputError(fmt::format("{}: invalid JSON: {}", source, e.what()));
    }
}

/// The JSON path of the field a ProblemError names: `omega_key` is the orbit key ω came from,
/// `frame` the scenario's (a state component is named in it, not in the paper's).
std::string problem_path(const ProblemError& e, Frame frame, std::string_view omega_key) {
    auto body_path = [&](std::string_view body) {
        const int c = e.component();
        if (c < 0) return fmt::format("/{}", body);
        // v_paper = R v_frame with R a signed permutation: paper axis c % 3 is frame axis j
        Eigen::Index j = 0;
        (void)frame_to_paper(frame).row(c % 3).cwiseAbs().maxCoeff(&j);
        return fmt::format("/{}/{}/{}", body, c < 3 ? "position" : "velocity", j);
    };
    switch (e.field()) {
    case ProblemField::omega: return fmt::format("/orbit/{}", omega_key);
    case ProblemField::epoch: return std::string("/epoch");
    case ProblemField::thrower_mass: return std::string("/thrower/mass");
    case ProblemField::thrower_state: return body_path("thrower");
    case ProblemField::catcher_mass: return std::string("/catcher/mass");
    case ProblemField::catcher_state: return body_path("catcher");
    case ProblemField::payload_mass: return std::string("/payload/mass");
    }
    return std::string("/");
}


constexpr std::array<std::string_view, 14> campaign_keys{
    "goal", "model", "target", "max_exchanges", "min_gap", "max_throw_speed", "flight_time",
    "horizon", "tolerance", "isp", "box", "duration", "drift_revs", "objective"};
constexpr std::array<std::string_view, 4> target_keys{"A", "B", "phi_deg", "psi_deg"};
constexpr std::array<std::string_view, 3> box_keys{"along_track", "cross_track", "radial"};

/// The keep goal's own keys (docs/campaign.md); the shared limits are read by read_campaign.
KeepOptions read_keep(const Reader& c, const Scenario& sc) {
    for (const char* k : {"target", "horizon", "tolerance"})
        if (c.has(k)) fail(sc.source, c.at(k), "is a key of the goal \"reshape\", not of \"keep\"");
    KeepOptions k;
    const Reader b = c.child("box", box_keys);
    for (const auto& [key, into] : {std::pair{"along_track", &k.box.along_track},
                                    std::pair{"cross_track", &k.box.cross_track},
                                    std::pair{"radial", &k.box.radial}}) {
        const json& v = b.need(key);
        if (v.is_number()) {
            const double l = b.positive(key);
            *into = {-l, l};
        } else {
            const Window w = b.window(key);
            *into = {w.lo, w.hi};
        }
        if (into->hi - into->lo > 2.0 * max_position)
            fail(sc.source, b.at(key), fmt::format("a box wider than {} m is not a formation", 2.0 * max_position));
    }
    k.duration = c.positive("duration");
    if (k.duration > max_keep_duration)
        fail(sc.source, c.at("duration"),
             fmt::format("{} s is {:.6g} days, beyond the {} days a keep simulates", k.duration, k.duration / seconds_per_day,
                         max_keep_duration / seconds_per_day));
    if (c.has("objective")) {
        const std::string ob = c.string("objective", true);
        if (ob != "min-dv" && ob != "closest")
            fail(sc.source, c.at("objective"),
                 fmt::format("unknown objective \"{}\" for keep (one of: min-dv, closest)", ob));
        k.objective = ob == "closest" ? Objective::closest : Objective::min_dv;
    }
    if (c.has("max_exchanges")) {
        const double v = c.number("max_exchanges");
        if (!(v >= 1 && v <= max_keep_exchanges) || std::floor(v) != v)
            fail(sc.source, c.at("max_exchanges"),
                 fmt::format("must be an integer in [1, {}], got {}", max_keep_exchanges, v));
        k.max_exchanges = static_cast<std::size_t>(v);
    }
    return k;
}

/// campaign.target of the goal reshape: sizes A, B and optional phases (deg, to rad).
ReshapeTarget read_target(const Reader& c, const Scenario& sc) {
    const Reader t = c.child("target", target_keys);
    ReshapeTarget target;
    for (const char* k : {"A", "B"}) {
        const double v = t.number(k);
        if (v < 0.0 || v > max_position)
            fail(sc.source, t.at(k), fmt::format("a size must be in [0, {}] m, got {}", max_position, v));
        (k[0] == 'A' ? target.A : target.B) = v;
    }
    auto phase = [&](const char* k, double size) -> std::optional<double> {
        if (!t.has(k)) return std::nullopt;
        const double v = t.number(k);
        if (std::abs(v) > 360.0) fail(sc.source, t.at(k), fmt::format("must be in [-360, 360] deg, got {}", v));
        if (size == 0.0) fail(sc.source, t.at(k), "a phase of a zero amplitude means nothing");
        return v * pi / 180.0;
    };
    target.phi = phase("phi_deg", target.A);
    target.psi = phase("psi_deg", target.B);
    return target;
}

/// campaign.goal and campaign.model, parsed once; drift_revs, which only the truth model has.
void read_goal_and_model(const Reader& c, const Scenario& sc, CampaignSpec& s) {
    if (c.has("goal")) {
        const std::string g = c.string("goal", true);
        if (g != to_string(CampaignGoal::reshape) && g != to_string(CampaignGoal::keep))
            fail(sc.source, c.at("goal"), fmt::format("unknown goal \"{}\" (one of: reshape, keep)", g));
        s.goal = g == to_string(CampaignGoal::keep) ? CampaignGoal::keep : CampaignGoal::reshape;
    }
    const bool keep = s.goal == CampaignGoal::keep;
    s.model = keep ? CampaignModel::truth : CampaignModel::cw;
    // the model as written, for the messages about one that is not this goal's
    std::string model(to_string(s.model));
    if (c.has("model")) {
        model = c.string("model", true);
        const bool known = model == to_string(CampaignModel::cw) || model == to_string(CampaignModel::truth);
        if (!keep && !known)
            fail(sc.source, c.at("model"), fmt::format("unknown model \"{}\" for reshape (one of: cw, truth)", model));
        if (known) s.model = model == to_string(CampaignModel::truth) ? CampaignModel::truth : CampaignModel::cw;
    }
    const bool truth = model == to_string(CampaignModel::truth);
    if (c.has("drift_revs")) {
        const double v = c.number("drift_revs");
        if (!(v >= 1 && v <= max_truth_revs) || std::floor(v) != v)
            fail(sc.source, c.at("drift_revs"), fmt::format("must be an integer in [1, {}], got {}", max_truth_revs, v));
        if (!truth) fail(sc.source, c.at("drift_revs"), "is a key of the truth model (\"model\": \"truth\")");
        s.drift_revs = static_cast<int>(v);
    }
    if (keep && !truth)
        fail(sc.source, c.at("model"),
             fmt::format("model \"{}\" for keep: a keep is flown in the truth model (one of: truth)", model));
    if (truth && !sc.orientation.inclination_deg)
        fail(sc.source, "/orbit/inclination_deg",
             fmt::format("required by the {} (it is flown in the truth model; the reference orbit's inclination, deg)",
                         keep ? "goal keep" : "model truth"));
}

/// The campaign block (docs/campaign.md), its defaults from the search block and the period.
CampaignSpec read_campaign(const Reader& top, const Scenario& sc, double per) {
    const Reader c = top.child("campaign", campaign_keys);
    CampaignSpec s;
    read_goal_and_model(c, sc, s);
    const bool keep = s.goal == CampaignGoal::keep;
    if (keep) {
        s.keep = read_keep(c, sc);
    } else {
        for (const char* k : {"box", "duration", "objective"})
            if (c.has(k)) fail(sc.source, c.at(k), "is a key of the goal \"keep\", not of \"reshape\"");
        s.target = read_target(c, sc);
        if (c.has("max_exchanges")) {
            const double v = c.number("max_exchanges");
            if (!(v >= 1 && v <= max_campaign_exchanges) || std::floor(v) != v)
                fail(sc.source, c.at("max_exchanges"),
                     fmt::format("must be an integer in [1, {}], got {}", max_campaign_exchanges, v));
            s.options.max_exchanges = static_cast<int>(v);
        }
    }
    CampaignLimits& l = s.limits;
    // a keep's exchanges lie in its duration; a reshape's in its horizon
    l.horizon = keep ? s.keep->duration : 2.0 * per;
    if (!keep && c.has("horizon")) {
        l.horizon = c.positive("horizon");
        if (l.horizon > max_campaign_horizon_periods * per * (1.0 + 1e-12)) // 20 periods, rounded
            fail(sc.source, c.at("horizon"),
                 fmt::format("{} s is {} periods, beyond the {} periods a reshape searches", l.horizon,
                             l.horizon / per, max_campaign_horizon_periods));
    }
    const char* span = keep ? "duration" : "horizon";
    if (c.has("min_gap")) {
        l.min_gap = c.number("min_gap");
        if (l.min_gap < 0.0 || l.min_gap >= l.horizon)
            fail(sc.source, c.at("min_gap"),
                 fmt::format("must be in [0, {} = {} s), got {}", span, l.horizon, l.min_gap));
    }
    const Window ft = c.has("flight_time") ? c.window("flight_time")
                                           : sc.search.flight_time.value_or(Window{0.0, per});
    if (ft.lo < 0.0 || ft.lo >= l.horizon)
        fail(sc.source, c.has("flight_time") ? c.at("flight_time") + "/0" : "/search/flight_time/0",
             fmt::format("a flight time must be in [0, {} = {} s), got {}", span, l.horizon, ft.lo));
    if (ft.hi - ft.lo > max_window_periods * per)
        fail(sc.source, c.has("flight_time") ? c.at("flight_time") : "/search/flight_time",
             fmt::format("window of {} periods is longer than the {} periods massx searches", (ft.hi - ft.lo) / per,
                         max_window_periods));
    l.flight_lo = ft.lo;
    l.flight_hi = ft.hi;
    if (c.has("max_throw_speed")) l.max_throw_speed = c.positive("max_throw_speed");
    else if (sc.search.max_throw_speed) l.max_throw_speed = *sc.search.max_throw_speed;
    if (c.has("tolerance")) {
        s.options.tolerance = c.positive("tolerance");
        if (s.options.tolerance > 1.0)
            fail(sc.source, c.at("tolerance"), fmt::format("must be in (0, 1] m, got {}", s.options.tolerance));
    }
    if (c.has("isp")) {
        s.isp = c.positive("isp");
        if (s.isp > 1e5) fail(sc.source, c.at("isp"), fmt::format("must be in (0, 1e5] s, got {}", s.isp));
    }
    if (keep) {
        KeepOptions& k = *s.keep;
        k.drift_revs = s.drift_revs;
        k.min_gap = l.min_gap;
        k.flight_lo = l.flight_lo;
        k.flight_hi = l.flight_hi;
        k.max_throw_speed = l.max_throw_speed;
    }
    return s;
}

/// The frame the scenario's vectors are given in (top-level "frame").
void read_frame(const Reader& top, Scenario& sc) {
    if (!top.has("frame")) return;
    const std::string f = top.string("frame", true);
    const auto fr = parse_frame(f);
    if (!fr) {
        std::string msg = fmt::format("unknown frame \"{}\"", f);
        std::string lower = f;
        for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        if (parse_frame(lower))
            msg += fmt::format("; did you mean \"{}\"? (frame names are lower case)", lower);
        else if (auto near = nearest_name(f, frame_names()))
            msg += fmt::format("; did you mean \"{}\"?", *near);
        msg += " (one of: paper, rsw, qsw, lvlh)";
        fail(sc.source, "/frame", msg);
    }
    sc.frame = *fr;
}

/// orbit.radius (with orbit.mu, else Earth's): the mean motion; refuses an Earth orbit below the
/// surface, with a hint when the radius looks like kilometres.
void read_orbit_radius(const Reader& orbit, Scenario& sc) {
    const double r = orbit.positive("radius");
    const bool earth = !orbit.has("mu");
    const double mu = earth ? mu_earth : orbit.positive("mu");
    if (earth && r < earth_equatorial_radius) {
        std::string msg = fmt::format("radius {} m is below the Earth's surface ({} m) with the default mu", r,
                                      earth_equatorial_radius);
        if (r >= min_altitude_hint && r + earth_equatorial_radius <= max_orbit_hint)
            msg += fmt::format("; {} looks like an altitude: radius = R_E + altitude = {} m, or give "
                               "orbit.altitude (m above R_E = {} m)",
                               r, r + earth_equatorial_radius, earth_equatorial_radius);
        else if (r * 1e3 >= earth_equatorial_radius && r * 1e3 <= max_orbit_hint)
            msg += fmt::format("; {} looks like kilometres ({} km = {} m): radius is in m", r, r, r * 1e3);
        else
            msg += ": radius is in m; give \"mu\" for another central body";
        fail(sc.source, "/orbit/radius", msg);
    }
    sc.problem.omega = std::sqrt(mu / r / r / r);
    sc.orbit_radius = r;
    sc.orbit_radius_source = "given";
}

/// The orbit block: ω (from mean_motion, or radius and mu) and the orientation the truth model
/// needs. Returns the key ω came from, for messages.
const char* read_orbit(const Reader& top, Scenario& sc) {
    const char* omega_key = "mean_motion";
    const Reader orbit = top.child("orbit", orbit_keys);
    if (orbit.has("mean_motion")) {
        if (orbit.has("radius") || orbit.has("mu"))
            fail(sc.source, "/orbit", "give either \"mean_motion\" or \"radius\" (with optional \"mu\"), not both");
        sc.problem.omega = orbit.positive("mean_motion");
    } else if (orbit.has("radius")) {
        if (orbit.has("altitude"))
            fail(sc.source, "/orbit", "give either \"radius\" or \"altitude\", not both");
        omega_key = "radius";
        read_orbit_radius(orbit, sc);
    } else if (orbit.has("altitude")) {
        if (orbit.has("mu"))
            fail(sc.source, "/orbit", "\"altitude\" is above the Earth (R_E = " +
                                          fmt::format("{} m", earth_equatorial_radius) +
                                          "); for another central body give \"radius\" with \"mu\"");
        const double h = orbit.number("altitude");
        if (!(h > 0.0 && h <= max_altitude))
            fail(sc.source, "/orbit/altitude",
                 fmt::format("must be in (0, {:g}] m above the Earth's equatorial radius, got {}", max_altitude, h));
        omega_key = "altitude";
        const double r = earth_equatorial_radius + h;
        sc.problem.omega = std::sqrt(mu_earth / r / r / r);
        sc.orbit_radius = r;
        sc.orbit_radius_source = "R_E + altitude";
    } else {
        fail(sc.source, "/orbit", "needs \"mean_motion\" (1/s), \"radius\" (m) or \"altitude\" (m)");
    }
    if (orbit.has("mu")) sc.orbit_mu = orbit.positive("mu");
    // the reference orbit's orientation, for the truth model
    if (orbit.has("inclination_deg")) {
        const double i = orbit.number("inclination_deg");
        if (!(i >= 0.0 && i <= 180.0))
            fail(sc.source, "/orbit/inclination_deg", fmt::format("{} deg is outside [0, 180] deg", i));
        sc.orientation.inclination_deg = i;
        if (i > 0.0 && i <= pi)
            sc.warnings.push_back({"inclination_deg", i, pi,
                                   fmt::format("orbit.inclination_deg = {} is in degrees: {}°; if that was "
                                               "radians, it is {:.4g}°",
                                               i, i, i * 180.0 / pi)});
    }
    for (const auto& [key, into] : {std::pair{"raan_deg", &sc.orientation.raan_deg},
                                    std::pair{"arg_latitude_deg", &sc.orientation.arg_latitude_deg}}) {
        if (!orbit.has(key)) continue;
        const double v = orbit.number(key);
        if (!(std::abs(v) <= 3600.0))
            fail(sc.source, fmt::format("/orbit/{}", key), fmt::format("{} deg is beyond 3600 deg", v));
        *into = v;
    }
    return omega_key;
}

/// truth.drag: per body, cd and area in [0, 1e4].
DragModel read_drag(const Reader& tr, const Scenario& sc) {
    const Reader dr = tr.child("drag", drag_keys);
    DragModel d;
    for (const auto& [key, into] :
         {std::pair{"thrower", &d.thrower}, std::pair{"payload", &d.payload}, std::pair{"catcher", &d.catcher}}) {
        if (!dr.has(key)) continue;
        const Reader b = dr.child(key, drag_body_keys);
        for (const auto& [k2, v2] : {std::pair{"cd", &into->cd}, std::pair{"area", &into->area}}) {
            if (!b.has(k2)) continue;
            const double v = b.number(k2);
            if (!(v >= 0.0 && v <= 1e4))
                fail(sc.source, fmt::format("/truth/drag/{}/{}", key, k2),
                     fmt::format("{} is outside [0, 1e4] ({})", v,
                                 k2 == std::string_view("cd") ? "drag coefficient" : "m^2"));
            *v2 = v;
        }
    }
    return d;
}

/// The truth block: the force model and how the drift is measured; gravity and precision
/// parsed here, once.
void read_truth(const Reader& top, Scenario& sc) {
    if (!top.has("truth")) return;
    const Reader tr = top.child("truth", truth_keys);
    TruthSpec& t = sc.truth;
    if (tr.has("gravity")) {
        const std::string g = tr.string("gravity", true);
        const std::optional<Gravity> gravity = parse_gravity(g);
        if (!gravity) fail(sc.source, "/truth/gravity", fmt::format("\"{}\" is not \"two-body\" or \"j2\"", g));
        t.gravity = *gravity;
    }
    if (tr.has("mu")) t.mu = tr.positive("mu");
    if (tr.has("earth_radius")) t.earth_radius = tr.positive("earth_radius");
    if (tr.has("j2")) {
        t.j2 = tr.number("j2");
        if (!(std::abs(t.j2) < 1.0)) fail(sc.source, "/truth/j2", fmt::format("{} is not a J2 (|J2| < 1)", t.j2));
    }
    if (tr.has("precision")) {
        const std::string pr = tr.string("precision", true);
        const std::optional<Precision> precision = parse_precision(pr);
        if (!precision)
            fail(sc.source, "/truth/precision", fmt::format("\"{}\" is not \"double\" or \"extended\"", pr));
        t.precision = *precision;
    }
    if (tr.has("rtol")) {
        t.rtol = tr.positive("rtol");
        const bool extended = t.precision == Precision::extended;
        const double lo = extended ? min_rtol_extended : min_rtol_double;
        if (t.rtol < lo || t.rtol > 1e-6)
            fail(sc.source, "/truth/rtol",
                 fmt::format("{} is outside [{:g}, 1e-6]{}", t.rtol, lo,
                             !extended && t.rtol >= min_rtol_extended && t.rtol < lo
                                 ? fmt::format(" (down to {:g} with \"precision\": \"extended\")", min_rtol_extended)
                                 : ""));
    }
    if (tr.has("drag")) t.drag = read_drag(tr, sc);
    if (tr.has("revs")) {
        const double r = tr.number("revs");
        if (!(r >= 1.0 && r <= max_truth_revs) || std::floor(r) != r)
            fail(sc.source, "/truth/revs",
                 fmt::format("{} is not a whole number of revolutions in [1, {}]", r, max_truth_revs));
        t.revs = static_cast<int>(r);
    }
}

/// A body's position and velocity, in the scenario's frame, to the paper's; zero when not
/// required and not given.
void read_state(const Reader& r, const Scenario& sc, State& s, bool required) {
    if (r.has("relative_orbit")) {
        // the quantities massx prints (propagate's "relative_orbit"): the constants of eq. (4)
        if (r.has("position") || r.has("velocity"))
            fail(sc.source, r.at("relative_orbit"), "give either \"relative_orbit\" or \"position\" and \"velocity\", not both");
        const Reader o = r.child("relative_orbit", relative_orbit_keys);
        auto value = [&](const char* key) { return o.has(key) ? o.number(key) : 0.0; };
        const double A = value("A"), B = value("B");
        if (A < 0.0) fail(sc.source, o.at("A"), fmt::format("an amplitude cannot be negative, got {} m", A));
        if (B < 0.0) fail(sc.source, o.at("B"), fmt::format("an amplitude cannot be negative, got {} m", B));
        // a mean motion out of its range is refused, by its path, with the other bodies' limits
        // (validate_fields): no state to compute from it
        if (!(sc.problem.omega > 0.0 && std::isfinite(sc.problem.omega))) return;
        const double phi = value("phi_deg") * pi / 180.0, psi = value("psi_deg") * pi / 180.0;
        Constants c;
        c << value("drift_per_rev") / (6.0 * pi), A * std::cos(phi), A * std::sin(phi),
            value("along_track_offset"), B * std::sin(psi), B * std::cos(psi);
        s = state_from_constants(c, sc.problem.epoch, sc.problem.omega);
        if (!s.allFinite())
            fail(sc.source, r.at("relative_orbit"), "gives a state that is not finite");
        return;
    }
    Vec3 pos = Vec3::Zero(), vel = Vec3::Zero();
    if (required || r.has("position")) pos = r.vector("position");
    if (required || r.has("velocity")) vel = r.vector("velocity");
    s << to_paper(pos, sc.frame), to_paper(vel, sc.frame);
}

/// The thrower, the catcher (default: at rest at the origin with the thrower's mass) and the
/// payload; their limits are the library's (validate_fields), named here by JSON path.
void read_bodies(const Reader& top, Scenario& sc, const char* omega_key) {
    ExchangeProblem& p = sc.problem;
    {
        const Reader t = top.child("thrower", body_keys);
        p.thrower.mass = t.number("mass");
        read_state(t, sc, p.thrower.state, true);
    }
    p.catcher.mass = p.thrower.mass;
    p.catcher.state.setZero();
    if (top.has("catcher")) {
        const Reader c = top.child("catcher", body_keys);
        if (c.has("mass")) p.catcher.mass = c.number("mass");
        read_state(c, sc, p.catcher.state, false);
    }
    p.payload_mass = top.child("payload", payload_keys).number("mass");
    try {
        validate_fields(p);
    } catch (const ProblemError& e) {
        std::string what = e.detail();
        const double w = p.omega;
        if (e.field() == ProblemField::omega && std::string_view(omega_key) == "mean_motion" &&
            w > max_mean_motion && w <= max_rev_per_day_hint)
            what += fmt::format("; {} looks like revolutions per day ({} rev/day = {:.6g} 1/s): "
                                "mean_motion is in rad/s",
                                w, w, w * 2.0 * pi / seconds_per_day);
        fail(sc.source, problem_path(e, sc.frame, omega_key), what);
    }
}

/// The orbit radius of a mean motion (Earth's μ), and a warning when no Earth orbit is that fast.
void radius_from_mean_motion(Scenario& sc) {
    const double w = sc.problem.omega;
    sc.orbit_radius = std::cbrt(mu_earth / (w * w));
    sc.orbit_radius_source = "from mean_motion with Earth's mu";
    if (sc.orbit_radius >= earth_equatorial_radius) return;
    // an Earth orbit cannot be this fast; deg/s would be (LEO is ~0.06 deg/s)
    const double rad = w * pi / 180.0;
    std::string msg = fmt::format("mean_motion {} 1/s would put an orbit about the Earth at {:.6g} m from its "
                                  "centre, below its surface",
                                  w, sc.orbit_radius);
    if (std::cbrt(mu_earth / (rad * rad)) >= earth_equatorial_radius)
        msg += fmt::format("; {} looks like degrees per second ({:.6g} rad/s): "
                           "mean_motion is in rad/s",
                           w, rad);
    sc.warnings.push_back({"mean_motion", w, std::sqrt(mu_earth / std::pow(earth_equatorial_radius, 3)),
                           msg + " (the CW results hold for any central body; the "
                                 "validity warnings assume the Earth)"});
}

/// The throw block. t_m > t_e is checked where both times are used (resolve_throw_times): a
/// command that takes only t_e (solve-drift-stop) accepts any t_m.
void read_throw(const Reader& top, Scenario& sc) {
    if (!top.has("throw")) return;
    const Reader th = top.child("throw", throw_keys);
    sc.throw_spec.t_e = th.maybe_number("t_e");
    sc.throw_spec.t_m = th.maybe_number("t_m");
    for (const auto& [v, where] :
         {std::pair{sc.throw_spec.t_e, "/throw/t_e"}, std::pair{sc.throw_spec.t_m, "/throw/t_m"}})
        if (v && std::abs(*v) > max_time) fail(sc.source, where, fmt::format("{} s is beyond {} s", *v, max_time));
    if (th.has("dv")) {
        const Vec3 dv = th.vector("dv");
        for (int i = 0; i < 3; ++i)
            if (std::abs(dv[i]) > max_velocity)
                fail(sc.source, "/throw/dv",
                     fmt::format("component {} = {} m/s is beyond {} m/s", i, dv[i], max_velocity));
        sc.throw_spec.dv = to_paper(dv, sc.frame);
    }
}

/// The search block: windows at most max_window_periods long, within max_time.
void read_search(const Reader& top, Scenario& sc, double per) {
    if (!top.has("search")) return;
    const Reader se = top.child("search", search_keys);
    auto bounded = [&](const char* key) {
        const Window win = se.window(key);
        if (win.hi - win.lo > max_window_periods * per)
            fail(sc.source, se.at(key),
                 fmt::format("window of {} periods is longer than the {} periods massx "
                             "searches",
                             (win.hi - win.lo) / per, max_window_periods));
        if (std::abs(win.lo) > max_time || std::abs(win.hi) > max_time)
            fail(sc.source, se.at(key), fmt::format("times beyond {} s", max_time));
        return win;
    };
    if (se.has("t_e")) sc.search.t_e = bounded("t_e");
    if (se.has("flight_time")) {
        sc.search.flight_time = bounded("flight_time");
        if (sc.search.flight_time->lo < 0.0)
            fail(sc.source, se.at("flight_time") + "/0",
                 fmt::format("flight time cannot be negative, got {}", sc.search.flight_time->lo));
    }
    if (se.has("max_throw_speed")) sc.search.max_throw_speed = se.positive("max_throw_speed");
    if (se.has("min_separation")) sc.search.min_separation = se.positive("min_separation");
    if (se.has("max_miss_sensitivity")) sc.search.max_miss_sensitivity = se.positive("max_miss_sensitivity");
}

/// errors.throw_velocity_covariance: a symmetric positive semi-definite 3x3 matrix, (m/s)², in
/// the scenario's frame.
Mat3 read_covariance(const Reader& er, const Scenario& sc) {
    const json& c = er.raw("throw_velocity_covariance");
    const std::string path = er.at("throw_velocity_covariance");
    if (!c.is_array() || c.size() != 3) fail(sc.source, path, "must be a 3x3 array of numbers, got " + quote(c));
    Mat3 cov;
    for (std::size_t i = 0; i < 3; ++i) {
        if (!c[i].is_array() || c[i].size() != 3)
            fail(sc.source, fmt::format("{}/{}", path, i), "must be an array of 3 numbers");
        for (std::size_t j = 0; j < 3; ++j)
            cov(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
                er.as_number(c[i][j], fmt::format("{}/{}/{}", path, i, j));
    }
    if (cov.cwiseAbs().maxCoeff() > max_velocity * max_velocity)
        fail(sc.source, path, fmt::format("entries beyond {} (m/s)^2", max_velocity * max_velocity));
    if ((cov - cov.transpose()).cwiseAbs().maxCoeff() > covariance_tolerance * cov.cwiseAbs().maxCoeff())
        fail(sc.source, path, "must be symmetric");
    Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
    if (es.eigenvalues().minCoeff() < -covariance_tolerance * es.eigenvalues().cwiseAbs().maxCoeff())
        fail(sc.source, path,
             fmt::format("must be positive semi-definite, has eigenvalue {}", es.eigenvalues().minCoeff()));
    return cov;
}

/// The errors block (error-budget), to the paper frame.
void read_errors(const Reader& top, Scenario& sc, double per) {
    if (!top.has("errors")) return;
    sc.has_errors = true;
    const Reader er = top.child("errors", error_keys);
    ErrorModel& m = sc.errors;
    if (er.has("capture_radius")) m.capture_radius = er.positive("capture_radius");
    if (er.has("throw_time_sigma")) {
        m.throw_time_sigma = er.number("throw_time_sigma");
        if (m.throw_time_sigma < 0.0 || m.throw_time_sigma > per)
            fail(sc.source, er.at("throw_time_sigma"),
                 fmt::format("must be in [0, one period = {} s], got {}", per, m.throw_time_sigma));
    }
    // standard deviations: not negative, and within the limits of positions and velocities
    auto sigmas = [&](const char* key, double limit) {
        Vec3 v = er.vector(key);
        for (int i = 0; i < 3; ++i)
            if (v[i] < 0.0 || v[i] > limit)
                fail(sc.source, fmt::format("{}/{}", er.at(key), i),
                     fmt::format("a standard deviation must be in [0, {}], got {}", limit, v[i]));
        return v;
    };
    const Mat3 rot = frame_to_paper(sc.frame);
    if (er.has("throw_velocity_sigma") && er.has("throw_velocity_covariance"))
        fail(sc.source, er.at("throw_velocity_covariance"),
             "give throw_velocity_sigma or throw_velocity_covariance, not both");
    if (er.has("throw_velocity_sigma")) {
        const Vec3 sv = sigmas("throw_velocity_sigma", max_velocity);
        m.velocity_covariance = rot * Mat3(sv.cwiseProduct(sv).asDiagonal()) * rot.transpose();
    }
    if (er.has("throw_velocity_covariance")) m.velocity_covariance = rot * read_covariance(er, sc) * rot.transpose();
    if (er.has("release_position_sigma"))
        m.release_position_sigma = (rot.cwiseAbs() * sigmas("release_position_sigma", max_position)).eval();
    if (er.has("catch_offset_sigma"))
        m.catch_offset_sigma = (rot.cwiseAbs() * sigmas("catch_offset_sigma", max_position)).eval();
    auto count = [&](const char* key, double lo, double hi) {
        const double v = er.number(key);
        if (!(v >= lo && v <= hi) || std::floor(v) != v)
            fail(sc.source, er.at(key), fmt::format("must be an integer in [{}, {}], got {}", lo, hi, v));
        return static_cast<std::uint64_t>(v);
    };
    if (er.has("samples")) m.samples = count("samples", 1, static_cast<double>(monte_carlo_max_samples));
    if (er.has("seed")) m.seed = count("seed", 0, max_seed);
}

} // namespace

std::string_view to_string(CampaignGoal g) { return g == CampaignGoal::keep ? "keep" : "reshape"; }

std::string_view to_string(CampaignModel m) { return m == CampaignModel::truth ? "truth" : "cw"; }

std::optional<std::string> nearest_name(std::string_view word,
                                        std::span<const std::string_view> candidates) {
    std::optional<std::string> best;
    std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
    for (auto c : candidates) {
        const std::size_t d = edit_distance(word, c);
        if (d < best_d) {
            best_d = d;
            best = std::string(c);
        }
    }
    return best;
}

Scenario parse_scenario(std::string_view text, std::string_view source_name) {
    Scenario sc;
    sc.source = std::string(source_name);
    const json doc = parse_json(text, sc.source);
    const Reader top(sc.source, doc, "", top_keys);
    sc.name = top.string("name", true);
    sc.description = top.string("description", false);
    read_frame(top, sc);
    // the problem: read here, checked against its limits by the library (validate_fields)
    const char* omega_key = read_orbit(top, sc);
    read_truth(top, sc);
    sc.problem.epoch = top.maybe_number("epoch").value_or(0.0);
    if (top.has("epoch_utc")) sc.epoch_utc = parse_utc(top.string("epoch_utc", true), sc.source + ": /epoch_utc");
    read_bodies(top, sc, omega_key);
    const double per = period(sc.problem.omega);
    if (std::string_view(omega_key) == "mean_motion") radius_from_mean_motion(sc);
    read_throw(top, sc);
    read_search(top, sc, per);
    read_errors(top, sc, per);
    if (top.has("campaign")) sc.campaign = read_campaign(top, sc, per);
    return sc;
}

Scenario load_scenario(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(fmt::format("{}: cannot open the scenario file", path));
    std::ostringstream buf;
    buf << in.rdbuf();
    if (in.bad()) throw InputError(fmt::format("{}: cannot read the scenario file", path));
    return parse_scenario(buf.str(), path);
}

ThrowTimes resolve_throw_times(const Scenario& s, std::optional<double> te,
                               std::optional<double> tm) {
    auto pick = [&](std::optional<double> cli, std::optional<double> file, const char* opt,
                    const char* field) {
        if (cli) {
            if (!std::isfinite(*cli) || std::abs(*cli) > max_time)
                throw InputError(fmt::format("{}: must be a finite time within {} s, got {}", opt,
                                             max_time, *cli));
            return *cli;
        }
        if (file) return *file;
        throw InputError(fmt::format("{}: {}: required (or give {})", s.source, field, opt));
    };
    ThrowTimes t{};
    t.t_e = pick(te, s.throw_spec.t_e.has_value() ? s.throw_spec.t_e
                                                 : std::optional<double>(s.problem.epoch),
                 "--te", "/throw/t_e");
    t.t_m = pick(tm, s.throw_spec.t_m, "--tm", "/throw/t_m");
    if (!(t.t_m > t.t_e))
        throw InputError(fmt::format("{}: the catch must come after the throw: t_m = {} s is not "
                                     "later than t_e = {} s",
                                     tm ? std::string("--tm") : s.source + ": /throw/t_m", t.t_m,
                                     t.t_e));
    return t;
}

double resolve_throw_time(const Scenario& s, std::optional<double> te) {
    if (te) {
        if (!std::isfinite(*te) || std::abs(*te) > max_time)
            throw InputError(
                fmt::format("--te: must be a finite time within {} s, got {}", max_time, *te));
        return *te;
    }
    return s.throw_spec.t_e.value_or(s.problem.epoch);
}

} // namespace massx
