#pragma once
/// Rendering results for people (text) and programs (JSON, CSV). JSON numbers are printed with
/// 17 significant digits, so they read back to the same doubles. Vectors are given in the
/// scenario's frame; constants C1..C6 are always those of eq. (4) in the paper's frame.
/// The renderers format the result values of reports.hpp and compute nothing of their own: no
/// root finder, integrator or optimizer runs here (tests/lint checks report.cpp and render*.cpp).

#include "massx/reports.hpp"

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

/// "warning: MESSAGE" lines, one per warning, for standard error.
[[nodiscard]] std::string warning_lines(const std::vector<Warning>& ws);

/// The "safety" JSON object of an exchange and its text lines (times in s, distances in m, the
/// e/i vectors as in safety.hpp).
[[nodiscard]] nlohmann::ordered_json safety_json(const Safety& s);
[[nodiscard]] std::string safety_text(const Scenario& sc, const Safety& s);

/// The "conditioning" JSON object of a throw (throw.hpp's ThrowConditioning: miss_per_dv m per
/// m/s, miss_per_throw_time m/s in the scenario's frame and its norm, dv_per_miss m/s per m,
/// condition_number, ill_conditioned) and its text line.
[[nodiscard]] nlohmann::ordered_json conditioning_json(const Scenario& sc, const ThrowConditioning& k);
[[nodiscard]] std::string conditioning_text(const ThrowConditioning& k);

// Every JSON report has a "warnings" array (empty when there is none), after the header. Every
// exchange reported (exchange, each drift-stop root, each optimum) has each satellite's velocity
// change and a "safety" block (the report's, reports.hpp).

[[nodiscard]] std::string render_exchange(const Scenario& sc, const ExchangeReport& r, Format f,
                                          nlohmann::ordered_json* out = nullptr);

[[nodiscard]] std::string render_drift_stop(const Scenario& sc, const DriftStopReport& r, Format f,
                                            nlohmann::ordered_json* out = nullptr);

[[nodiscard]] std::string render_optimize(const Scenario& sc, const OptimizeReport& r, Format f,
                                          nlohmann::ordered_json* out = nullptr);

[[nodiscard]] std::string render_error_budget(const Scenario& sc, const ErrorBudgetReport& r,
                                              Format f, nlohmann::ordered_json* out = nullptr);

/// truth: the CW plan, its flight in the truth model and the re-targeted plan when asked.
[[nodiscard]] std::string render_truth(const Scenario& sc, const TruthReport& r, Format f,
                                       nlohmann::ordered_json* out = nullptr);

/// truth's trajectory file: each body in CW coordinates of the scenario's frame about the
/// (Keplerian) reference point while it flies on its own (the payload between its throw and its
/// catch, or to the end when it is lost), and from the catch t_m the relative motion (the
/// thrower about the catcher, in the catcher's own frame). At an event, the state after it.
[[nodiscard]] std::string render_truth_trajectory(const Scenario& sc, const TruthModel& m,
                                                  const TruthFlight& f, double t_e, double t_m,
                                                  const TrajectoryTable& rows);

/// campaign, the goal reshape (the scenario's campaign block, which must be there).
[[nodiscard]] std::string render_campaign(const Scenario& sc, const ReshapeReport& r, Format f,
                                          nlohmann::ordered_json* out = nullptr);

/// campaign, the goal keep.
[[nodiscard]] std::string render_keep(const Scenario& sc, const KeepReport& r, Format f,
                                      nlohmann::ordered_json* out = nullptr);

/// A reshape's trajectory file (rows: cw_trajectory_table of campaign_trajectory), as render_trajectory's.
[[nodiscard]] std::string render_campaign_trajectory(const Scenario& sc, const CampaignFlight& f,
                                                     const TrajectoryTable& rows);

/// A keep's trajectory file (rows: keep_trajectory_table).
[[nodiscard]] std::string render_keep_trajectory(const Scenario& sc, const KeepReport& r,
                                                 const TrajectoryTable& rows);

/// A trajectory file: CSV with columns t, body, x, y, z, vx, vy, vz in the scenario's frame and
/// a header comment naming the scenario, frame, units and events.
[[nodiscard]] std::string render_trajectory(const Scenario& sc, const ExchangeResult& r,
                                            const TrajectoryTable& rows);

/// A text report without negative zeros: every "-0.000…" (a number that prints as zero,
/// followed by no further digit) loses its sign; after a space the sign becomes a space, so that
/// table columns stay aligned.
[[nodiscard]] std::string without_negative_zeros(std::string text);

/// Fails early (InputError naming the path) when `path` cannot be written: creates and removes
/// a temporary file beside it.
void check_writable(const std::string& path);

/// Writes `content` to a temporary file beside `path` and renames it into place, so that an
/// interrupted run leaves either the old file or the new one. Throws InputError on failure.
void write_file_atomically(const std::string& path, const std::string& content);

} // namespace massx
