#pragma once
/// Rendering results for people (text) and programs (JSON, CSV). JSON numbers are printed with
/// 17 significant digits, so they read back to the same doubles. Vectors are given in the
/// scenario's frame; constants C1..C6 are always those of eq. (4) in the paper's frame.

#include "massx/optimize.hpp"
#include "massx/safety.hpp"
#include "massx/scenario.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace massx {

enum class Format { text, json, csv };

// Every render_* function returns the report as text (Format::text, csv) or as indented JSON;
// with Format::json and `out` given, it stores the JSON object in *out instead and returns "".

[[nodiscard]] std::string render_propagate(const Scenario& sc, std::string_view body,
                                           const Constants& c, const std::vector<Sample>& states,
                                           Format f,
                                          nlohmann::ordered_json* out = nullptr);

/// The scenario's own warnings and the validity warnings (validity.hpp) of one exchange;
/// `label` prefixes each message of the latter.
[[nodiscard]] std::vector<Warning> exchange_warnings(const Scenario& sc, const ExchangeResult& r,
                                                     const std::string& label = "");

/// "warning: MESSAGE" lines, one per warning, for standard error.
[[nodiscard]] std::string warning_lines(const std::vector<Warning>& ws);

/// A drift-stop search as the command line asks it: the scenario's search block (flight-time
/// bounds, max_throw_speed) and --window over its upper bound, with where each came from
/// ("search.flight_time", "--window", "search.max_throw_speed"; empty: the default).
struct DriftStopRequest {
    DriftStopOptions options;
    std::string lo_source, hi_source, speed_source;
};

/// Throws InputError naming --window when it is not a positive finite number of seconds, ends
/// before the scenario's flight-time window starts, or makes it longer than max_window_periods.
[[nodiscard]] DriftStopRequest drift_stop_request(const Scenario& sc, std::size_t roots,
                                                  std::optional<double> window);

/// safety() of an exchange of the scenario: u0 from orbit.arg_latitude_deg (0 when absent).
[[nodiscard]] Safety scenario_safety(const Scenario& sc, const ExchangeResult& r, double revs);

/// The "safety" JSON object of an exchange and its text lines (times in s, distances in m, the
/// e/i vectors as in safety.hpp).
[[nodiscard]] nlohmann::ordered_json safety_json(const Safety& s);
[[nodiscard]] std::string safety_text(const Scenario& sc, const Safety& s);

// Every JSON report has a "warnings" array (empty when there is none), after the header. Every
// exchange reported (exchange, each drift-stop root, each optimum) has each satellite's velocity
// change and a "safety" block over `safety_revs` revolutions after the catch.

[[nodiscard]] std::string render_exchange(const Scenario& sc, const ExchangeResult& r,
                                          const std::vector<Warning>& warnings, Format f,
                                          nlohmann::ordered_json* out = nullptr,
                                          double safety_revs = default_safety_revs);

[[nodiscard]] std::string render_drift_stop(const Scenario& sc, const DriftStopResult& r,
                                            const DriftStopRequest& q, bool both_closed,
                                            const std::vector<Warning>& warnings, Format f,
                                            nlohmann::ordered_json* out = nullptr,
                                            double safety_revs = default_safety_revs);

/// `window_source` says where the window came from ("scenario" or "default").
[[nodiscard]] std::string render_optimize(const Scenario& sc, const OptimizeResult& r,
                                          std::string_view window_source,
                                          const std::vector<Warning>& warnings, Format f,
                                          nlohmann::ordered_json* out = nullptr,
                                          double safety_revs = default_safety_revs);

/// `plan` names where (t_e, t_m) came from ("scenario", "options", "drift-stop", "min-dv", ...).
[[nodiscard]] std::string render_error_budget(const Scenario& sc, const ErrorBudget& b,
                                              std::string_view plan,
                                              const std::vector<Warning>& warnings, Format f,
                                          nlohmann::ordered_json* out = nullptr);

/// A trajectory file: CSV with columns t, body, x, y, z, vx, vy, vz in the scenario's frame and
/// a header comment naming the scenario, frame, units and events.
[[nodiscard]] std::string render_trajectory(const Scenario& sc, const ExchangeResult& r,
                                            const std::vector<BodySample>& rows);

/// Fails early (InputError naming the path) when `path` cannot be written: creates and removes
/// a temporary file beside it.
void check_writable(const std::string& path);

/// Writes `content` to a temporary file beside `path` and renames it into place, so that an
/// interrupted run leaves either the old file or the new one. Throws InputError on failure.
void write_file_atomically(const std::string& path, const std::string& content);

/// The search window of a scenario: its `search` block over the defaults of default_window.
[[nodiscard]] SearchWindow scenario_window(const Scenario& sc);

} // namespace massx
