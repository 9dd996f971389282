// The commands' results, complete (reports.hpp): every number their reports show, computed once.
#include "massx/reports.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <utility>

namespace massx {

Safety scenario_safety(const Scenario& sc, const ExchangeResult& r, double revs) {
    return safety(sc.problem, r, revs, sc.orientation.arg_latitude_deg * pi / 180.0);
}

std::vector<Warning> exchange_warnings(const Scenario& sc, const ExchangeResult& r,
                                       const std::string& label) {
    std::vector<Warning> out = sc.warnings;
    for (Warning& w : cw_validity(sc.problem, r, sc.orbit_radius, label)) out.push_back(std::move(w));
    return out;
}

DriftStopRequest drift_stop_request(const Scenario& sc, std::size_t roots,
                                    std::optional<double> window) {
    DriftStopRequest q;
    q.options.max_roots = roots;
    const double per = period(sc.problem.omega);
    if (sc.search.flight_time) {
        q.options.flight_lo = sc.search.flight_time->lo;
        q.lo_source = "search.flight_time";
    }
    if (window) {
        if (!std::isfinite(*window) || !(*window > 0.0))
            throw std::invalid_argument("--window: must be a positive number of seconds, got " +
                             fmt::format("{}", *window));
        if (*window < q.options.flight_lo)
            throw std::invalid_argument(fmt::format("--window: {} s ends before the scenario's "
                                         "search.flight_time starts ({} s)",
                                         *window, q.options.flight_lo));
        if (*window - q.options.flight_lo > max_window_periods * per)
            throw std::invalid_argument(fmt::format("--window: {} s is longer than {} periods", *window,
                                         max_window_periods));
        q.options.flight_hi = *window;
        q.hi_source = "--window";
    } else if (sc.search.flight_time) {
        q.options.flight_hi = sc.search.flight_time->hi;
        q.hi_source = "search.flight_time";
    }
    if (sc.search.max_throw_speed) {
        q.options.max_throw_speed = sc.search.max_throw_speed;
        q.speed_source = "search.max_throw_speed";
    }
    if (sc.search.max_miss_sensitivity) {
        q.options.max_miss_sensitivity = sc.search.max_miss_sensitivity;
        q.sensitivity_source = "search.max_miss_sensitivity";
    }
    return q;
}

SearchWindow scenario_window(const Scenario& sc) {
    SearchWindow w = default_window(sc.problem);
    if (sc.search.t_e) {
        w.te_lo = sc.search.t_e->lo;
        w.te_hi = sc.search.t_e->hi;
    }
    if (sc.search.flight_time) {
        w.flight_lo = sc.search.flight_time->lo;
        w.flight_hi = sc.search.flight_time->hi;
    }
    w.max_throw_speed = sc.search.max_throw_speed;
    w.min_separation = sc.search.min_separation;
    w.max_miss_sensitivity = sc.search.max_miss_sensitivity;
    return w;
}

ExchangeReport exchange_report(const Scenario& sc, const ExchangeResult& r, double safety_revs) {
    ExchangeReport out;
    out.exchange = r;
    if (r.ok()) out.safety = scenario_safety(sc, r, safety_revs);
    out.warnings = exchange_warnings(sc, r);
    return out;
}

DriftStopReport drift_stop_report(const Scenario& sc, double t_e, const DriftStopRequest& q,
                                  bool both_closed, double safety_revs) {
    return drift_stop_report(sc,
                             both_closed ? solve_both_closed(sc.problem, t_e, q.options)
                                         : solve_drift_stop(sc.problem, t_e, q.options),
                             q, both_closed, safety_revs);
}

DriftStopReport drift_stop_report(const Scenario& sc, DriftStopResult r, const DriftStopRequest& q,
                                  bool both_closed, double safety_revs) {
    DriftStopReport out;
    out.result = std::move(r);
    out.request = q;
    out.both_closed = both_closed;
    out.warnings = sc.warnings;
    for (std::size_t i = 0; i < out.result.solutions.size(); ++i) {
        const ExchangeResult& s = out.result.solutions[i];
        for (Warning& w : cw_validity(sc.problem, s, sc.orbit_radius, "root " + std::to_string(i + 1) + ": "))
            out.warnings.push_back(std::move(w));
        out.safety.push_back(scenario_safety(sc, s, safety_revs));
    }
    return out;
}

OptimizeReport optimize_report(const Scenario& sc, OptimizeResult r, std::string window_source,
                               double safety_revs) {
    OptimizeReport out;
    out.result = std::move(r);
    out.window_source = std::move(window_source);
    for (const Optimum& o : out.result.optima) out.safety.push_back(scenario_safety(sc, o.exchange, safety_revs));
    out.warnings = out.result.optima.empty() ? sc.warnings : exchange_warnings(sc, out.result.optima.front().exchange);
    return out;
}

ErrorBudgetReport error_budget_report(const Scenario& sc, ErrorBudget b, std::string plan,
                                      std::vector<Warning> warnings) {
    ErrorBudgetReport out;
    if (sc.errors.velocity_covariance.squaredNorm() > 0.0)
        out.miss_ellipsoid = miss_ellipsoid(b.velocity.position_from_velocity, sc.errors.velocity_covariance);
    out.budget = std::move(b);
    out.plan = std::move(plan);
    out.warnings = std::move(warnings);
    return out;
}

Propellant propellant_equivalent(const ExchangeProblem& p, double isp, std::array<double, 2> dv) {
    Propellant out;
    out.isp = isp;
    out.dv = dv;
    out.mass = {p.thrower.mass + p.payload_mass, p.catcher.mass};
    for (std::size_t i = 0; i < 2; ++i) out.propellant[i] = propellant_mass(out.mass[i], dv[i], isp);
    out.total = out.propellant[0] + out.propellant[1];
    return out;
}

namespace {

/// The first limit `c` (check_exchange of the exchange t_e, t_m, speed) says is broken, in words.
std::string broken_limit(const CampaignCheck& c, const CampaignLimits& l, double t_e, double t_m,
                         double speed, double epoch) {
    if (c.speed_excess > 0.0)
        return fmt::format("its throw speed {:.6f} m/s exceeds max_throw_speed = {} m/s", speed,
                           l.max_throw_speed);
    if (c.flight_out > campaign_time_slack)
        return fmt::format("its flight time {:.3f} s leaves [{}, {}] s", t_m - t_e, l.flight_lo, l.flight_hi);
    if (c.horizon_out > campaign_time_slack)
        return t_e < epoch ? fmt::format("its throw at {:.3f} s is before the epoch", t_e)
                           : fmt::format("its catch at {:.3f} s is beyond the horizon", t_m);
    if (c.gap_short > campaign_time_slack)
        return fmt::format("its throw at {:.3f} s is less than min_gap = {} s after the previous catch", t_e,
                           l.min_gap);
    return {};
}

} // namespace

void check_truth_limits(TruthCampaign& tc, const ExchangeProblem& p, const CampaignLimits& lim) {
    std::optional<double> prev_catch;
    for (std::size_t i = 0; i < tc.steps.size() && tc.ok; ++i) {
        const TruthCampaignStep& x = tc.steps[i];
        const double speed = x.dv.norm();
        const CampaignCheck c = check_exchange(p.epoch, lim, prev_catch, x.t_e, x.t_m, speed);
        if (!c.meets(INFINITY, campaign_time_slack)) {
            tc.ok = false;
            tc.reason = fmt::format("exchange {} retargeted in truth breaks a limit: {}", i + 1,
                                    broken_limit(c, lim, x.t_e, x.t_m, speed, p.epoch));
        }
        prev_catch = x.t_m;
    }
}

KeepReport keep_report(const Scenario& sc, const KeepOptions& k, KeepResult r, const TruthModel& m,
                       double isp) {
    KeepReport out;
    out.options = k;
    out.model = m;
    out.propellant = propellant_equivalent(sc.problem, isp, {r.satellite_dv[0], r.satellite_dv[1]});
    out.final_relative = relative_state(r.final0, r.final1);
    out.final_constants = constants_from_state(out.final_relative, 0.0, m.reference.omega());
    out.result = std::move(r);
    out.warnings = sc.warnings;
    return out;
}

TrajectoryTable cw_trajectory_table(const Scenario& sc, const std::vector<BodySample>& rows) {
    TrajectoryTable t;
    t.rows.reserve(rows.size());
    for (const BodySample& b : rows) t.rows.push_back({b.t, b.body, from_paper(b.state, sc.frame)});
    return t;
}

TrajectoryTable truth_trajectory_table(const Scenario& sc, const TruthModel& m, const TruthFlight& f, double t_m) {
    TrajectoryTable t;
    auto line = [&](double time, const char* body, const State& s) {
        t.rows.push_back({time, body, from_paper(s, sc.frame)});
    };
    static constexpr std::array<std::size_t, 3> order{plan_thrower, plan_payload, plan_catcher};
    static constexpr std::array<const char*, 3> names{"thrower", "catcher", "payload"};
    for (std::size_t k : order) {
        std::vector<TrajectoryRecorder::Row> rows;
        for (const TrajectoryRecorder::Row& r : f.trajectory[k]) {
            if (k == plan_payload && !r.free) continue;
            if (!rows.empty() && r.t - rows.back().t < 1e-6) rows.back() = r; // after the event
            else rows.push_back(r);
        }
        for (const TrajectoryRecorder::Row& r : rows) line(r.t, names[k], inertial_to_cw(m.reference, r.t, r.state));
    }
    for (const TrajectoryRecorder::PairRow& r : f.trajectory_relative)
        if (r.t >= t_m) line(r.t, "relative", relative_state(Inertial(r.b_state + r.separation), r.b_state));
    return t;
}

TrajectoryTable keep_trajectory_table(const KeepReport& r) {
    TrajectoryTable t;
    t.width = 3;
    t.rows.reserve(r.result.samples.size());
    for (const KeepSample& s : r.result.samples) {
        State v = State::Zero();
        v.head<3>() = s.rho;
        t.rows.push_back({s.t, nullptr, v});
    }
    return t;
}

} // namespace massx
