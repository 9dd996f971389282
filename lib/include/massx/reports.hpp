#pragma once
/// The commands' results as values, complete: every number a report shows is computed here,
/// once, so that the renderers (report.hpp) only format it. The command line, the sweep and
/// Python read the same values (e.g. the safety block of an exchange without rendering it).
/// Frame: the paper's, as the library's (cw.hpp); the renderers convert to the scenario's.

#include "massx/optimize.hpp"
#include "massx/safety.hpp"
#include "massx/scenario.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace massx {

/// safety() of an exchange of the scenario: u0 from orbit.arg_latitude_deg (0 when absent).
[[nodiscard]] Safety scenario_safety(const Scenario& sc, const ExchangeResult& r, double revs);

/// The scenario's own warnings and the validity warnings (validity.hpp) of one exchange;
/// `label` prefixes each message of the latter.
[[nodiscard]] std::vector<Warning> exchange_warnings(const Scenario& sc, const ExchangeResult& r,
                                                     const std::string& label = "");

/// A drift-stop search as the command line asks it: the scenario's search block (flight-time
/// bounds, max_throw_speed) and --window over its upper bound, with where each came from
/// ("search.flight_time", "--window", "search.max_throw_speed", "search.max_miss_sensitivity";
/// empty: the default).
struct DriftStopRequest {
    DriftStopOptions options;
    std::string lo_source, hi_source, speed_source, sensitivity_source;
};

/// Throws std::invalid_argument when `window` is not a positive finite number of seconds, ends
/// before the scenario's flight-time window starts, or makes it longer than max_window_periods
/// (the command line refuses such a --window first: commands/drift_stop.cpp).
[[nodiscard]] DriftStopRequest drift_stop_request(const Scenario& sc, std::size_t roots,
                                                  std::optional<double> window);

/// The search window of a scenario: its `search` block over the defaults of default_window.
[[nodiscard]] SearchWindow scenario_window(const Scenario& sc);

/// A trajectory, as a --trajectory file writes it and Python receives it: one row per sample,
/// in the order written, each with its time, its body and its values in the scenario's frame
/// (x, y, z, vx, vy, vz; a keep's rows: along-track, cross-track, radial, no body).
struct TrajectoryTable {
    struct Row {
        double t = 0.0;
        const char* body = nullptr; ///< nullptr: the table has no body column (a keep)
        State values = State::Zero();
    };
    std::vector<Row> rows;
    int width = 6; ///< values per row
};

/// An exchange's or a reshape's rows (exchange_trajectory, campaign_trajectory) in the scenario's frame.
[[nodiscard]] TrajectoryTable cw_trajectory_table(const Scenario& sc, const std::vector<BodySample>& rows);

/// One exchange and what its report shows.
struct ExchangeReport {
    ExchangeResult exchange;
    std::optional<Safety> safety;  ///< when exchange.ok(), over safety_revs after the catch
    std::vector<Warning> warnings; ///< exchange_warnings
};

/// The report of an exchange of the scenario: its safety (when a throw reaches the catcher) and
/// its warnings.
[[nodiscard]] ExchangeReport exchange_report(const Scenario& sc, const ExchangeResult& r,
                                             double safety_revs = default_safety_revs);

/// A drift-stop search (solve-drift-stop) and what its report shows.
struct DriftStopReport {
    DriftStopResult result;
    DriftStopRequest request;
    bool both_closed = false;
    std::vector<Safety> safety;    ///< one per result.solutions, over safety_revs
    std::vector<Warning> warnings; ///< the scenario's, then each root's validity ("root i: ")
};

/// Solves the drift stop (both_closed: paper 2.2, else 2.1) thrown at t_e, with each root's
/// safety and warnings.
[[nodiscard]] DriftStopReport drift_stop_report(const Scenario& sc, double t_e,
                                                const DriftStopRequest& q, bool both_closed,
                                                double safety_revs = default_safety_revs);

/// The same from a result already at hand.
[[nodiscard]] DriftStopReport drift_stop_report(const Scenario& sc, DriftStopResult r,
                                                const DriftStopRequest& q, bool both_closed,
                                                double safety_revs = default_safety_revs);

/// An optimize search and what its report shows.
struct OptimizeReport {
    OptimizeResult result;
    std::string window_source;     ///< "scenario" or "default"
    std::vector<Safety> safety;    ///< one per result.optima, over safety_revs
    std::vector<Warning> warnings; ///< exchange_warnings of the best, else the scenario's
};

/// The report of an optimize result: each optimum's safety, the best one's warnings.
[[nodiscard]] OptimizeReport optimize_report(const Scenario& sc, OptimizeResult r,
                                             std::string window_source,
                                             double safety_revs = default_safety_revs);

/// An error budget and what its report shows.
struct ErrorBudgetReport {
    ErrorBudget budget;
    std::string plan; ///< where (t_e, t_m) came from ("scenario", "options", "drift-stop", ...)
    /// The 1-sigma miss ellipsoid of errors.velocity_covariance, when that is not zero.
    std::optional<MissEllipsoid> miss_ellipsoid;
    std::vector<Warning> warnings;
};

/// The report of an error budget of the scenario (its errors block gives the covariance).
[[nodiscard]] ErrorBudgetReport error_budget_report(const Scenario& sc, ErrorBudget b,
                                                    std::string plan,
                                                    std::vector<Warning> warnings);

/// A truth run (the truth subcommand): the CW plan, flown in the truth model, and optionally
/// re-targeted there (truth.hpp).
struct TruthReport {
    TruthModel model;
    int revs = 0;       ///< revolutions flown after the catch to measure the drift
    std::string source; ///< where (t_e, t_m) came from (as ErrorBudgetReport::plan)
    ThrowTimes times{};
    ExchangeResult exchange; ///< the CW plan
    Safety safety;           ///< of the CW plan
    TruthFlight flight;      ///< the CW plan flown in truth (flight.closest over the same horizon)
    double capture_radius = 0.0;
    std::optional<Retarget> retarget; ///< --retarget
    /// The flight the "flight" block and the files show: the plan, or the re-targeted plan
    /// (flown once more) when the re-targeting succeeded.
    TruthPlan flown;
    std::optional<TruthFlight> retargeted;
    bool files = false; ///< --trajectory or --oem were written
    std::vector<Warning> warnings;
    [[nodiscard]] const TruthFlight& written() const { return retargeted ? *retargeted : flight; }
};

/// The propellant a rocket would burn for each satellite's own velocity changes (campaign.hpp's
/// propellant_mass): satellite 0 (the thrower, with the payload) and 1.
struct Propellant {
    double isp = 0.0;                  ///< s
    std::array<double, 2> dv{};        ///< Σ|Δv| of each satellite, m/s
    std::array<double, 2> mass{};      ///< kg
    std::array<double, 2> propellant{}; ///< kg
    double total = 0.0;                ///< kg
};
[[nodiscard]] Propellant propellant_equivalent(const ExchangeProblem& p, double isp,
                                               std::array<double, 2> dv);

/// The limits checked again on a campaign re-targeted in truth (the re-targeting moves every δv
/// and the last catch, and the limits hold for what is flown): check_exchange (campaign.hpp) of
/// every step, in order. On the first step that breaks one, tc.ok becomes false and tc.reason
/// says which ("exchange i retargeted in truth breaks a limit: ...").
void check_truth_limits(TruthCampaign& tc, const ExchangeProblem& p, const CampaignLimits& lim);

/// A campaign reshape (the campaign subcommand without keep).
struct ReshapeReport {
    ReshapeResult result;
    Propellant propellant; ///< of the CW sequence
    /// "model": "truth": the model, and the CW sequence flown in it (check_truth_limits applied).
    std::optional<TruthModel> model;
    std::optional<TruthCampaign> truth;
    std::string oem_error; ///< --oem not written: why
    std::vector<Warning> warnings;
};

/// A campaign keep: the formation held in its box in truth (keep.hpp).
struct KeepReport {
    KeepOptions options;
    KeepResult result;
    TruthModel model;
    Propellant propellant;
    State final_relative = State::Zero();         ///< thrower − catcher at the end (catcher's frame)
    Constants final_constants = Constants::Zero(); ///< CW constants of final_relative
    std::string oem_error;
    std::vector<Warning> warnings;
};

/// The keep report of a keep result: its propellant and final relative orbit.
[[nodiscard]] KeepReport keep_report(const Scenario& sc, const KeepOptions& k, KeepResult r,
                                     const TruthModel& m, double isp);

/// A truth flight's rows: thrower, payload (while it flies on its own: between its throw and its
/// catch, or to the end when it is lost) and catcher as CW coordinates about the (Keplerian)
/// reference point, then from the catch t_m the relative motion (the thrower about the catcher,
/// in the catcher's own frame). At an event, the state after it.
[[nodiscard]] TrajectoryTable truth_trajectory_table(const Scenario& sc, const TruthModel& m,
                                                     const TruthFlight& f, double t_m);

/// A keep's rows: the thrower's position about the catcher in the catcher's frame.
[[nodiscard]] TrajectoryTable keep_trajectory_table(const KeepReport& r);

} // namespace massx
