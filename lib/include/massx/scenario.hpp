#pragma once
/// Scenario files (JSON): reading and validation. Every message names the JSON path and value.
///
/// Format (SI units everywhere; vectors in the scenario's `frame`):
///   name         string, required
///   description  string
///   frame        "paper" (default) | "rsw" (alias "qsw") | "lvlh"
///   orbit        {"mean_motion": ω [1/s]}  or  {"radius": ρ [m], "mu": μ [m³/s², default Earth]}
///   epoch        s, absolute time at which the states hold (default 0)
///   thrower      {"mass" [kg, without payload], "position" [m] ×3, "velocity" [m/s] ×3}
///   catcher      same keys, each optional: defaults to rest at the origin, thrower's mass
///   payload      {"mass" [kg]}
///   throw        {"t_e" [s], "t_m" [s], "dv" [m/s] ×3}, all optional (dv: the throw flown as
///                given, the payload's velocity relative to the thrower, instead of aiming it)
///   search       {"t_e": [lo, hi] s, "flight_time": [lo, hi] s, "max_throw_speed": m/s,
///                 "min_separation": m (optimize only), "max_miss_sensitivity": m per m/s}
///   errors       {"capture_radius" m (default 1), "throw_time_sigma" s,
///                 "throw_velocity_sigma" [3] m/s or "throw_velocity_covariance" [[3]×3] (m/s)²,
///                 "release_position_sigma" [3] m, "catch_offset_sigma" [3] m, "samples",
///                 "seed"} (error-budget)
///   campaign     {"goal": "reshape", "model": "cw", "target": {"A", "B" m, "phi_deg",
///                 "psi_deg"}, "max_exchanges", "min_gap" s, "max_throw_speed" m/s,
///                 "flight_time": [lo, hi] s, "horizon" s, "tolerance" m, "isp" s}, or
///                 {"goal": "keep", "model": "truth", "box": {"along_track", "cross_track",
///                 "radial": L or [lo, hi] m}, "duration" s, "objective", "drift_revs",
///                 "max_exchanges", "min_gap", "max_throw_speed", "flight_time", "isp"}
///                 (campaign; docs/campaign.md)

#include "massx/keep.hpp"
#include "massx/error_budget.hpp"
#include "massx/frames.hpp"
#include "massx/truth.hpp"
#include "massx/validity.hpp"

#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace massx {

// InputError (errors.hpp): bad input, a scenario field, a file, or a command-line value.

struct Window {
    double lo = 0.0, hi = 0.0; ///< s
};

struct SearchSpec {
    std::optional<Window> t_e;          ///< throw-time window, absolute s
    std::optional<Window> flight_time;  ///< t_m − t_e window, s
    std::optional<double> max_throw_speed; ///< |δv| bound, m/s
    std::optional<double> min_separation;  ///< optimize: thrower–catcher distance bound, m
    /// σ_max(Φ_rv) bound (throw.hpp's ThrowConditioning::miss_per_dv), m per m/s
    std::optional<double> max_miss_sensitivity;
};

struct ThrowSpec {
    std::optional<double> t_e, t_m; ///< absolute s
    std::optional<Vec3> dv; ///< the payload's velocity relative to the thrower, paper frame, m/s: flown as given
};

/// The reference orbit's orientation (degrees), for the truth model; the inclination is needed
/// there and has no default.
struct OrbitOrientation {
    std::optional<double> inclination_deg;
    double raan_deg = 0.0, arg_latitude_deg = 0.0;
};

/// The scenario's `campaign` block, with its defaults filled in: flight_time from
/// search.flight_time, else [0, one period]; max_throw_speed from search.max_throw_speed, else
/// none; horizon two periods.
/// campaign.goal (docs/campaign.md).
enum class CampaignGoal { reshape, keep };
/// campaign.model: what a reshape is planned in (a keep is flown in the truth model).
enum class CampaignModel { cw, truth };

/// "reshape" | "keep", and "cw" | "truth": the scenario's and the reports' names.
[[nodiscard]] std::string_view to_string(CampaignGoal g);
[[nodiscard]] std::string_view to_string(CampaignModel m);

struct CampaignSpec {
    CampaignGoal goal = CampaignGoal::reshape;
    CampaignModel model = CampaignModel::cw; ///< keep: always truth
    ReshapeTarget target;
    CampaignLimits limits;
    ReshapeOptions options;
    std::optional<KeepOptions> keep; ///< the goal keep's box, duration and limits
    int drift_revs = 10; ///< truth: revolutions of the drift measured after a (the last) catch
    double isp = 220.0; ///< s, of the thrusters the propellant equivalent assumes
};

/// The scenario's `truth` block: the force model and how the drift is measured.
struct TruthSpec {
    Gravity gravity = Gravity::j2;
    std::optional<double> mu;   ///< m³/s², default: the orbit's mu, else Earth's
    double earth_radius = earth_equatorial_radius;
    double j2 = earth_j2;
    double rtol = 1e-12;
    Precision precision = Precision::double_precision; ///< TruthModel::extended
    int revs = 10;
    std::optional<DragModel> drag; ///< none: no atmosphere
};

struct Scenario {
    std::string source; ///< file name, for messages
    std::string name, description;
    Frame frame = Frame::paper;
    ExchangeProblem problem; ///< states in the paper's frame
    ThrowSpec throw_spec;
    SearchSpec search;
    ErrorModel errors; ///< paper frame; defaults: R = 1 m, no errors, 1e5 samples, seed 1
    bool has_errors = false;
    double orbit_radius = 0.0;       ///< reference orbit radius, m (given, or from ω and Earth's μ)
    std::string orbit_radius_source; ///< "given" or "from mean_motion with Earth's mu"
    std::vector<Warning> warnings;   ///< about the scenario itself (e.g. a suspicious unit)
    std::optional<double> orbit_mu;  ///< the orbit block's mu, when given
    OrbitOrientation orientation;
    TruthSpec truth;
    std::optional<CampaignSpec> campaign;
    std::optional<double> epoch_utc; ///< the UTC of `epoch`, s since 2000-01-01T00:00:00 (OEM files)
    /// Text reports: every time also in revolutions after the epoch, every angle also in
    /// degrees (the command line's --show-revs; not read from the file).
    bool show_revs = false;
};

/// Parses and validates scenario text; `source` names it in messages. Throws InputError.
[[nodiscard]] Scenario parse_scenario(std::string_view text, std::string_view source);

/// Reads and validates a scenario file. Throws InputError.
[[nodiscard]] Scenario load_scenario(const std::string& path);

/// The nearest of `candidates` to `word` by edit distance, if close enough to suggest.
[[nodiscard]] std::optional<std::string> nearest_name(std::string_view word,
                                                      std::span<const std::string_view> candidates);

/// Throw and catch times: the command-line values when given, else the scenario's; checks that
/// both exist, are finite and t_m > t_e. Throws InputError naming the option or field.
struct ThrowTimes {
    double t_e, t_m;
};
[[nodiscard]] ThrowTimes resolve_throw_times(const Scenario& s, std::optional<double> te,
                                             std::optional<double> tm);

/// The throw time: the command-line value, else the scenario's, else the epoch.
[[nodiscard]] double resolve_throw_time(const Scenario& s, std::optional<double> te);

} // namespace massx
