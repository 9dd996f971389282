#include "massx/truth.hpp"

#include "massx/roots.hpp"

#include <fmt/format.h>

#include <Eigen/QR>

#include <array>
#include <cmath>
#include <stdexcept>

namespace massx {

Vec3 to_inertial(const ReferenceOrbit& ref, double t, const Vec3& v) {
    const Mat3 e = reference_axes(ref, t);
    return v[2] * e.col(0) + v[0] * e.col(1) + v[1] * e.col(2);
}

Vec3 to_reference_axes(const ReferenceOrbit& ref, double t, const Vec3& v) {
    const Mat3 e = reference_axes(ref, t);
    return {v.dot(e.col(1)), v.dot(e.col(2)), v.dot(e.col(0))};
}

std::vector<FlightBody> plan_bodies(const TruthModel& m, const ExchangeProblem& p) {
    const ReferenceOrbit& ref = m.reference;
    std::vector<FlightBody> b(3);
    b[plan_thrower] = {"thrower", p.thrower.mass, m.drag ? m.drag->thrower : DragBody{},
                       cw_to_inertial(ref, p.epoch, p.thrower.state), -1};
    b[plan_catcher] = {"catcher", p.catcher.mass, m.drag ? m.drag->catcher : DragBody{},
                       cw_to_inertial(ref, p.epoch, p.catcher.state), -1};
    b[plan_payload] = {"payload", p.payload_mass, m.drag ? m.drag->payload : DragBody{}, Inertial::Zero(),
                       static_cast<int>(plan_thrower)};
    return b;
}

std::vector<FlightEvent> plan_events(const TruthModel& m, const ExchangeProblem& p, const TruthPlan& plan) {
    if (!(plan.t_e >= p.epoch))
        throw std::invalid_argument(fmt::format("truth: the throw t_e = {} s is before the epoch {} s", plan.t_e, p.epoch));
    if (!(plan.t_m > plan.t_e)) throw std::invalid_argument("truth: t_m must be later than t_e");
    if (!plan.dv.allFinite()) throw std::invalid_argument("truth: the throw velocity dv is not finite");
    return {throw_event(plan_thrower, plan_payload, plan.t_e, to_inertial(m.reference, plan.t_e, plan.dv)),
            catch_event(plan_payload, plan_catcher, plan.t_m, plan.capture_radius)};
}

namespace {

/// The least-squares fit of the header: a + b τ + the first two harmonics of the period;
/// drift_per_rev = −b.
double fit_drift(const std::vector<double>& t, const std::vector<double>& along, double t0, double T) {
    const auto ns = static_cast<Eigen::Index>(t.size());
    Eigen::MatrixXd X(ns, 6);
    Eigen::VectorXd yv(ns);
    const double w = 2.0 * pi / T;
    for (Eigen::Index k = 0; k < ns; ++k) {
        const double tau = t[static_cast<std::size_t>(k)] - t0;
        X.row(k) << 1.0, tau / T, std::cos(w * tau), std::sin(w * tau), std::cos(2 * w * tau),
            std::sin(2 * w * tau);
        yv[k] = along[static_cast<std::size_t>(k)];
    }
    const Eigen::VectorXd c = X.colPivHouseholderQr().solve(yv);
    return -c[1]; // slope per revolution
}

std::vector<double> drift_times(double t0, double T, int revs) {
    const int n = 40 * revs;
    std::vector<double> times(static_cast<std::size_t>(n) + 1);
    for (int k = 0; k <= n; ++k) times[static_cast<std::size_t>(k)] = t0 + T * k / 40.0;
    return times;
}

void check_revs(int revs, int lo) {
    if (revs < lo || revs > max_truth_revs)
        throw std::invalid_argument(fmt::format("truth: revs = {} is outside [{}, {}]", revs, lo, max_truth_revs));
}

} // namespace

double drift_rate_per_day(const std::vector<double>& t, const std::vector<double>& along, double t0, double T) {
    if (t.size() != along.size() || t.size() < 10 || !(T > 0.0))
        throw std::invalid_argument(fmt::format("drift_rate_per_day: needs at least 10 samples (got {} and {}) and a "
                                                "positive period (got {})", t.size(), along.size(), T));
    const auto ns = static_cast<Eigen::Index>(t.size());
    Eigen::MatrixXd X(ns, 9);
    Eigen::VectorXd yv(ns);
    for (Eigen::Index k = 0; k < ns; ++k) {
        const double tau = (t[static_cast<std::size_t>(k)] - t0) / T, u = 2.0 * pi * tau;
        X.row(k) << 1.0, tau, tau * tau, std::cos(u), std::sin(u), std::cos(2.0 * u), std::sin(2.0 * u),
            tau * std::cos(u), tau * std::sin(u);
        yv[k] = along[static_cast<std::size_t>(k)];
    }
    const Eigen::VectorXd c = X.colPivHouseholderQr().solve(yv);
    return -2.0 * c[2] * 86400.0 / T;
}

TruthDrift truth_drift(const TruthModel& m, const std::vector<FlightBody>& bodies, std::size_t a, std::size_t b,
                       double t0, int revs) {
    check_revs(revs, 1);
    const double T = period(m.reference.omega());
    AlongTrackRecorder along(a, b, drift_times(t0, T, revs));
    (void)fly(m, bodies, {}, t0, along.times().back(), {&along});
    return {fit_drift(along.times(), along.along(), t0, T), drift_rate_per_day(along.times(), along.along(), t0, T),
            along.times(), along.along()};
}

TruthFlight fly_plan(const TruthModel& m, const ExchangeProblem& p, const TruthPlan& plan,
                     const TruthOutputs& want) {
    check_revs(want.revs, 0);
    const double T = period(m.reference.omega());
    if (want.safety_revs != 0.0) {
        if (!(want.safety_revs > 0.0) || !(want.safety_revs <= max_safety_revs))
            throw std::invalid_argument(fmt::format("truth: the safety horizon must be in (0, {}] revolutions, got {}",
                                         max_safety_revs, want.safety_revs));
        if (plan.t_m - plan.t_e > max_safety_revs * T)
            throw std::invalid_argument(fmt::format("truth: the flight t_m - t_e = {} s is more than the {:g} revolutions the "
                                         "safety block searches", plan.t_m - plan.t_e, max_safety_revs));
    }
    const std::vector<FlightBody> bodies = plan_bodies(m, p);
    const std::vector<FlightEvent> events = plan_events(m, p, plan);
    double t_end = plan.t_m + want.revs * T;
    std::vector<FlightObserver*> obs;
    std::optional<AlongTrackRecorder> along;
    if (want.revs > 0) {
        along.emplace(plan_thrower, plan_catcher, drift_times(plan.t_m, T, want.revs));
        obs.push_back(&*along);
        t_end = along->times().back(); // t_m + T·40·revs/40, which may be an ulp past t_m + revs·T
    }
    std::optional<ClosestApproach> closest;
    if (want.safety_revs > 0.0) {
        // the thrower–catcher distance from the throw, sampled every T/200
        const double t1 = plan.t_m + want.safety_revs * T;
        closest.emplace(plan_thrower, plan_catcher, plan.t_e, t1, T / 200.0);
        obs.push_back(&*closest);
        t_end = std::max(t_end, t1);
    }
    std::optional<TrajectoryRecorder> trajectory;
    if (want.trajectory_step > 0.0) {
        if (!(want.trajectory_end > plan.t_m) || (want.trajectory_end - p.epoch) / want.trajectory_step > 2e6)
            throw std::invalid_argument("fly_plan: a trajectory needs an end after t_m and at most 2e6 samples");
        trajectory.emplace(p.epoch, want.trajectory_end, want.trajectory_step, bodies.size(),
                           std::vector<std::pair<std::size_t, std::size_t>>{{plan_thrower, plan_catcher}});
        obs.push_back(&*trajectory);
        t_end = std::max(t_end, want.trajectory_end);
    }
    const FlightResult r = fly(m, bodies, events, p.epoch, t_end, obs);
    const EventRecord& thrown = r.events[0];
    const EventRecord& caught = r.events[1];
    TruthFlight f;
    f.throw_event = thrown;
    f.catch_event = caught;
    f.captured = caught.happened;
    f.payload_release = thrown.after.x[plan_payload];
    f.miss = to_reference_axes(m.reference, plan.t_m, caught.miss);
    f.miss_norm = caught.miss_norm;
    f.thrower_after = caught.after.x[plan_thrower];
    f.catcher_before = caught.before.x[plan_catcher];
    f.catcher_after = caught.after.x[plan_catcher];
    const Shape sh = shape(constants_from_state(relative_state(f.thrower_after, f.catcher_after), 0.0, p.omega));
    f.A = sh.A;
    f.B = sh.B;
    if (want.with_stm) {
        const FlightBody& pl = bodies[plan_payload];
        const double bc = m.drag ? pl.drag.cd * pl.drag.area / pl.mass : 0.0;
        f.miss_from_dv = fly_with_stm(m, f.payload_release, plan.t_e, plan.t_m, bc).stm.topRightCorner<3, 3>();
    }
    if (along) {
        f.sample_t = along->times();
        f.sample_along = along->along();
        f.drift_per_rev = fit_drift(f.sample_t, f.sample_along, plan.t_m, T);
        f.drift_rate_per_day = drift_rate_per_day(f.sample_t, f.sample_along, plan.t_m, T);
    }
    if (closest) f.closest = Approach{closest->t(), closest->distance()};
    if (trajectory) f.trajectory = trajectory->rows();
    if (trajectory) f.trajectory_relative = trajectory->relative_rows();
    return f;
}

TruthFlight fly_plan(const TruthModel& m, const ExchangeProblem& p, double t_e, double t_m, const Vec3& dv, int revs,
                     bool with_stm) {
    TruthOutputs want;
    want.revs = revs;
    want.with_stm = with_stm;
    return fly_plan(m, p, TruthPlan{t_e, t_m, dv}, want);
}

std::vector<TruthSample> trajectory_samples(const std::vector<std::vector<TrajectoryRecorder::Row>>& rows) {
    static constexpr std::array<const char*, 3> names{"thrower", "catcher", "payload"};
    if (rows.size() != names.size()) throw std::invalid_argument("trajectory_samples: a plan has three bodies");
    std::vector<TruthSample> out;
    for (std::size_t k = 0; k < rows.size(); ++k)
        for (const TrajectoryRecorder::Row& r : rows[k]) out.push_back({r.t, names[k], r.state});
    return out;
}

Approach truth_min_distance(const TruthModel& m, const ExchangeProblem& p, double t_e, double t_m, const Vec3& dv,
                            double revs) {
    if (!(revs > 0.0))
        throw std::invalid_argument(fmt::format("truth: the safety horizon must be in (0, {}] revolutions, got {}",
                                     max_safety_revs, revs));
    TruthOutputs want;
    want.safety_revs = revs;
    return *fly_plan(m, p, TruthPlan{t_e, t_m, dv}, want).closest;
}

std::string_view to_string(RetargetStatus s) {
    switch (s) {
    case RetargetStatus::ok: return "ok";
    case RetargetStatus::no_convergence_hit: return "no_convergence_hit";
    case RetargetStatus::no_convergence_drift: return "no_convergence_drift";
    }
    return "?";
}

Retarget retarget(const TruthModel& m, const ExchangeProblem& p, double t_e, double t_m,
                  const Vec3& dv0, int revs) {
    Retarget out;
    out.t_e = t_e;
    // Newton on δv: miss(δv + Δ) ≈ miss + Φ_rv Δ (inertial)
    auto hit = [&](double tm, Vec3& dv, double& miss) {
        for (int k = 0; k < 20; ++k) {
            TruthFlight f;
            try {
                f = fly_plan(m, p, t_e, tm, dv, 0, true);
            } catch (const InputError& e) { // a Newton step that takes the payload out of the model
                if (k == 0) throw;          // the plan itself: the caller's
                out.reason = e.what();
                return false;
            }
            ++out.iterations;
            miss = f.miss_norm;
            if (miss < retarget_miss_tol) return true;
            const Vec3 step = f.miss_from_dv.colPivHouseholderQr().solve(-f.catch_event.miss);
            if (!step.allFinite()) return false;
            dv = to_reference_axes(m.reference, t_e, to_inertial(m.reference, t_e, dv) + step);
        }
        return false;
    };
    // why a failure is likely: the plan's own conditioning (CW, over the plan's flight)
    auto fail = [&](RetargetStatus st, std::string reason) {
        out.status = st;
        out.reason = std::move(reason);
        if (!(t_m > t_e)) return out;
        const ThrowConditioning k = throw_conditioning(t_m - t_e, p.omega, dv0);
        if (!k.ill_conditioned()) return out;
        out.ill_conditioned = true;
        out.reason += fmt::format("; the cause is likely the conditioning of the plan: {} (choose another flight "
                                  "time: search.flight_time)",
                                  ill_conditioned_message(k));
        return out;
    };
    Vec3 dv = dv0;
    double miss = 0.0;
    auto drift_at = [&](double tm, Vec3& d, bool& ok) {
        ok = hit(tm, d, miss);
        return ok ? fly_plan(m, p, t_e, tm, d, revs).drift_per_rev : 0.0;
    };
    bool ok = false;
    double t0 = t_m, d0 = drift_at(t0, dv, ok);
    if (!ok)
        return fail(RetargetStatus::no_convergence_hit,
                    fmt::format("Newton on dv did not bring the miss below {} m in 20 steps (miss {} m){}",
                                retarget_miss_tol, miss, out.reason.empty() ? "" : ": " + out.reason));
    Vec3 dv_best = dv;
    double t_best = t0, d_best = d0, miss_best = miss;
    if (std::abs(d0) >= retarget_drift_tol) {
        const double T = period(m.reference.omega());
        double t1 = t0 + 1e-3 * T;
        Vec3 dv1 = dv;
        double d1 = drift_at(t1, dv1, ok);
        for (int k = 0; k < 40 && ok; ++k) {
            ++out.drift_iterations;
            if (std::abs(d1) < std::abs(d_best)) {
                t_best = t1;
                d_best = d1;
                dv_best = dv1;
                miss_best = miss;
            }
            if (std::abs(d1) < retarget_drift_tol || d1 == d0) break;
            double t2 = t1 - d1 * (t1 - t0) / (d1 - d0);
            // keep the step within a tenth of a period of the plan: the CW root is close
            t2 = std::clamp(t2, t1 - 0.1 * T, t1 + 0.1 * T);
            if (!(t2 > t_e)) t2 = 0.5 * (t_e + t1);
            t0 = t1;
            d0 = d1;
            t1 = t2;
            d1 = drift_at(t1, dv1, ok);
        }
    }
    out.t_m = t_best;
    out.dv = dv_best;
    out.miss_norm = miss_best;
    out.drift_per_rev = d_best;
    if (!(std::abs(d_best) < retarget_drift_tol))
        return fail(RetargetStatus::no_convergence_drift,
                    fmt::format("the drift after the catch stays at {} m/rev (tolerance {} m/rev)", d_best,
                                retarget_drift_tol));
    return out;
}

} // namespace massx
