// The goal keep (keep.hpp) against a replay that shares no code with it: the reported exchanges
// applied, in inertial space, to an integration of the test's own (RKF78 at 1e-13, its own
// two-body + J2 gravity, its own drag and two-band atmosphere, its own momentum bookkeeping and
// local frame), with the box checked at 200 samples per revolution.

#include "massx/commands.hpp"
#include "massx/keep.hpp"
#include "massx/scenario.hpp"

#include <boost/numeric/odeint.hpp>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

// GCC 12 warns, falsely, that odeint's RKF78 temporaries "may be used uninitialized".
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

using namespace massx;

namespace {

constexpr double MU = 3.986004418e14, RE = 6378136.3, J2 = 1.0826266835e-3, WE = 7.292115e-5;

/// Vallado's exponential atmosphere in the two bands a 500 km orbit crosses (table 8-4).
double density(double h) {
    const double km = h / 1000.0;
    if (km < 450.0 || km >= 600.0) throw std::runtime_error("keep_test: altitude outside the test's bands");
    return km < 500.0 ? 1.585e-12 * std::exp(-(km - 450.0) / 60.828) : 6.967e-13 * std::exp(-(km - 500.0) / 63.822);
}

/// Acceleration: −μ r/r³, J2 from its potential's gradient written out, cannonball drag.
Vec3 accel(const Vec3& r, const Vec3& v, double bc) {
    const double rn = r.norm(), z2 = r[2] * r[2] / (rn * rn);
    const double f = 1.5 * J2 * MU * RE * RE / std::pow(rn, 5);
    Vec3 a = -MU / std::pow(rn, 3) * r;
    a[0] += -f * r[0] * (1 - 5 * z2);
    a[1] += -f * r[1] * (1 - 5 * z2);
    a[2] += -f * r[2] * (3 - 5 * z2);
    if (bc == 0.0) return a;
    const Vec3 vr = v - Vec3(-WE * r[1], WE * r[0], 0.0);
    return a - 0.5 * density(rn - RE) * bc * vr.norm() * vr;
}

using Y = std::array<double, 18>; // satellite 0, satellite 1, payload

struct Replay {
    std::array<double, 3> bc{}; ///< c_d A / m per body (0: not flying)
    void operator()(const Y& y, Y& d, double) const {
        for (std::size_t b = 0; b < 3; ++b) {
            const std::size_t o = 6 * b;
            const Vec3 r(y[o], y[o + 1], y[o + 2]), v(y[o + 3], y[o + 4], y[o + 5]);
            const Vec3 a = r.norm() > 1.0 ? accel(r, v, bc[b]) : Vec3::Zero();
            for (std::size_t i = 0; i < 3; ++i) {
                d[o + i] = y[o + 3 + i];
                d[o + 3 + i] = a[static_cast<Eigen::Index>(i)];
            }
        }
    }
};

Vec3 pos(const Y& y, std::size_t b) { return {y[6 * b], y[6 * b + 1], y[6 * b + 2]}; }
Vec3 vel(const Y& y, std::size_t b) { return {y[6 * b + 3], y[6 * b + 4], y[6 * b + 5]}; }
void set_vel(Y& y, std::size_t b, const Vec3& v) {
    for (std::size_t i = 0; i < 3; ++i) y[6 * b + 3 + i] = v[static_cast<Eigen::Index>(i)];
}

/// Satellite 0 about satellite 1 in satellite 1's frame: along-track, cross-track, radial.
Vec3 local(const Y& y) {
    const Vec3 r1 = pos(y, 1), er = r1.normalized(), en = r1.cross(vel(y, 1)).normalized(), et = en.cross(er);
    const Vec3 rho = pos(y, 0) - r1;
    return {rho.dot(et), rho.dot(en), rho.dot(er)};
}

double excess(const KeepBox& b, const Vec3& x) {
    return std::max({b.along_track.lo - x[0], x[0] - b.along_track.hi, b.cross_track.lo - x[1],
                     x[1] - b.cross_track.hi, b.radial.lo - x[2], x[2] - b.radial.hi, 0.0});
}

struct ReplayResult {
    double worst_excess = 0.0; ///< m, over the test's samples (with a box)
    double worst_miss = 0.0;   ///< m, payload − catcher at each catch
    std::vector<double> misses;    ///< payload − catcher at each catch, m
    std::vector<Vec3> at_catch;    ///< the test's relative position just before each catch
    std::vector<State> after_catch; ///< the test's relative state just after each catch
    double worst_dv_to = 0.0;  ///< m/s, the catcher's velocity change against the library's
    double worst_dv_from = 0.0; ///< m/s, the thrower's recoil against −(m/M) δv
    std::size_t samples = 0;
};

/// One exchange to replay: who throws, when, and the throw in inertial axes; the library's
/// velocity changes of the two satellites, to compare.
struct Event {
    int from = 0;
    double t_e = 0.0, t_m = 0.0;
    Vec3 dv_inertial = Vec3::Zero(), dv_from = Vec3::Zero(), dv_to = Vec3::Zero();
    bool compare_dv = false;
};

/// Satellite 0 about 1 in 1's frame, rectilinear, with 1's rate |h|/r² (the test's own).
State relative(const Y& y) {
    const Vec3 r1 = pos(y, 1), v1 = vel(y, 1), h = r1.cross(v1);
    const Vec3 er = r1.normalized(), en = h.normalized(), et = en.cross(er);
    const Vec3 rho = pos(y, 0) - r1, w = vel(y, 0) - v1 - h.norm() / r1.squaredNorm() * en.cross(rho);
    State s;
    s << rho.dot(et), rho.dot(en), rho.dot(er), w.dot(et), w.dot(en), w.dot(er);
    return s;
}

/// Replays the events from the problem's initial inertial states to t_end.
ReplayResult replay(const Scenario& sc, const TruthModel& m, const std::vector<Event>& events, double t_end,
                    const KeepBox* box, const std::array<Inertial, 2>* start = nullptr, double t_start = 0.0,
                    int holder0 = 0, std::vector<std::pair<double, double>>* along = nullptr,
                    double sample_period = 0.0) {
    const ExchangeProblem& p = sc.problem;
    const std::array<double, 2> mass{p.thrower.mass, p.catcher.mass};
    std::array<double, 2> cda{};
    double cda_p = 0.0;
    if (m.drag) {
        cda = {m.drag->thrower.cd * m.drag->thrower.area, m.drag->catcher.cd * m.drag->catcher.area};
        cda_p = m.drag->payload.cd * m.drag->payload.area;
    }
    const double mp = p.payload_mass;
    Y y{};
    const Inertial x0 = start ? (*start)[0] : cw_to_inertial(m.reference, p.epoch, p.thrower.state);
    const Inertial x1 = start ? (*start)[1] : cw_to_inertial(m.reference, p.epoch, p.catcher.state);
    for (std::size_t i = 0; i < 6; ++i) {
        y[i] = x0[static_cast<Eigen::Index>(i)];
        y[6 + i] = x1[static_cast<Eigen::Index>(i)];
    }
    const double T = sample_period > 0.0 ? sample_period : 2 * pi * std::sqrt(std::pow(m.reference.radius, 3) / MU);
    const double step = T / 200;
    namespace odeint = boost::numeric::odeint;
    ReplayResult out;
    int holder = holder0;
    Replay sys;
    auto set_bc = [&](bool flying) {
        for (std::size_t s = 0; s < 2; ++s)
            sys.bc[s] = cda[s] / (mass[s] + (static_cast<int>(s) == holder && !flying ? mp : 0.0));
        sys.bc[2] = flying ? cda_p / mp : 0.0;
    };
    set_bc(false);
    double t = start ? t_start : p.epoch;
    // the along-track separation: the catcher's radius times the angle to satellite 0
    auto sample_along = [&] {
        const Vec3 rc = pos(y, 1), rt = pos(y, 0), n = rc.cross(vel(y, 1)).normalized();
        along->emplace_back(t, rc.norm() * std::atan2(rc.cross(rt).dot(n), rc.dot(rt)));
    };
    auto fly_to = [&](double t1) {
        while (t < t1) {
            const double tk = std::min(t1, t + step);
            auto st = odeint::make_controlled(1e-13 * 7e6, 1e-13, odeint::runge_kutta_fehlberg78<Y>());
            odeint::integrate_adaptive(st, sys, y, t, tk, tk - t);
            t = tk;
            if (box) out.worst_excess = std::max(out.worst_excess, excess(*box, local(y)));
            if (along) sample_along();
            ++out.samples;
        }
    };
    for (const Event& x : events) {
        EXPECT_EQ(x.from, holder) << "the holder of the payload throws it";
        fly_to(x.t_e);
        const auto h = static_cast<std::size_t>(holder), c = 1 - h;
        // the throw: the payload leaves with the holder's velocity plus δv, the holder recoils
        const Vec3 vh = vel(y, h);
        for (std::size_t i = 0; i < 6; ++i) y[12 + i] = y[6 * h + i];
        set_vel(y, 2, vh + x.dv_inertial);
        const Vec3 recoil = -(mp / mass[h]) * x.dv_inertial;
        if (x.compare_dv) out.worst_dv_from = std::max(out.worst_dv_from, (x.dv_from - recoil).norm());
        set_vel(y, h, vh + recoil);
        set_bc(true);
        fly_to(x.t_m);
        // the catch: inelastic, momentum conserved
        out.worst_miss = std::max(out.worst_miss, (pos(y, 2) - pos(y, c)).norm());
        out.misses.push_back((pos(y, 2) - pos(y, c)).norm());
        out.at_catch.push_back(local(y));
        const Vec3 vc = vel(y, c), vc1 = (mass[c] * vc + mp * vel(y, 2)) / (mass[c] + mp);
        if (x.compare_dv) out.worst_dv_to = std::max(out.worst_dv_to, (x.dv_to - (vc1 - vc)).norm());
        set_vel(y, c, vc1);
        for (std::size_t i = 12; i < 18; ++i) y[i] = 0.0;
        holder = 1 - holder;
        set_bc(false);
        out.after_catch.push_back(relative(y));
        if (along) { // only after the last catch, from the catch
            along->clear();
            sample_along();
        }
    }
    fly_to(t_end);
    return out;
}

std::vector<Event> events_of(const KeepResult& r) {
    std::vector<Event> ev;
    for (const KeepExchange& x : r.exchanges) ev.push_back({x.from, x.t_e, x.t_m, x.dv_inertial, x.dv_from, x.dv_to, true});
    return ev;
}

/// The library's relative position at a time it sampled.
Vec3 sample_at(const KeepResult& r, double when) {
    for (const KeepSample& s : r.samples)
        if (s.t == when) return s.rho;
    ADD_FAILURE() << "no library sample at " << when;
    return Vec3::Zero();
}

/// The drift after a catch at t0, fitted by the test: a + b τ + two harmonics of the period T, on
/// every fifth of the replay's 200 samples a revolution (the 40 of the definition, truth.hpp), over
/// revs revolutions; −b, m/rev.
double fitted_drift(const std::vector<std::pair<double, double>>& along, double t0, double T, int revs) {
    std::vector<std::pair<double, double>> every5;
    for (std::size_t k = 0; k < along.size(); k += 5) every5.push_back(along[k]);
    EXPECT_EQ(every5.size(), static_cast<std::size_t>(40 * revs + 1));
    Eigen::MatrixXd X(static_cast<Eigen::Index>(every5.size()), 6);
    Eigen::VectorXd a(X.rows());
    for (Eigen::Index k = 0; k < X.rows(); ++k) {
        const double tau = every5[static_cast<std::size_t>(k)].first - t0, w = 2 * pi / T;
        X.row(k) << 1, tau / T, std::cos(w * tau), std::sin(w * tau), std::cos(2 * w * tau), std::sin(2 * w * tau);
        a[k] = every5[static_cast<std::size_t>(k)].second;
    }
    return -X.colPivHouseholderQr().solve(a)[1];
}

Scenario bundled() { return load_scenario(std::string(MASSX_SOURCE_DIR) + "/configs/campaign-keep.json"); }

} // namespace

TEST(keep, thirty_days_replayed_in_an_independent_truth_propagation) {
    const Scenario sc = bundled();
    const TruthModel m = truth_model(sc);
    ASSERT_TRUE(sc.campaign && sc.campaign->keep);
    const KeepResult r = keep(m, sc.problem, *sc.campaign->keep);
    EXPECT_TRUE(r.held) << r.reason;
    EXPECT_TRUE(r.violations.empty());
    ASSERT_GE(r.exchanges.size(), 5u) << "30 days of differential drag need exchanges";
    const ReplayResult rp = replay(sc, m, events_of(r), sc.problem.epoch + sc.campaign->keep->duration,
                                   &sc.campaign->keep->box);
    double worst_at_catch = 0.0;
    for (std::size_t i = 0; i < r.exchanges.size(); ++i)
        worst_at_catch = std::max(worst_at_catch, (rp.at_catch[i] - sample_at(r, r.exchanges[i].t_m)).norm());
    // the box: the test's 200 samples per revolution against the library's 80 (a peak between
    // two of them is at most 7.7e-4 A = 0.04 m higher for A = 50 m)
    EXPECT_LE(rp.worst_excess, 0.0) << rp.worst_excess << " m outside, " << rp.samples << " samples";
    // Two double-precision integrations of the same formation drift apart: the relative
    // position, a difference of two 6.9e6 m vectors, differs by 3e-7 m after one revolution
    // and 1e-5 m after 15 (the first day of this keep, no exchange yet, measured with this
    // replay), and the differences grow to 2e-3 m by the last catch (day 28.4; the replay's
    // own tolerance, 1e-13 or 1e-14, and the library's, 1e-12 to 1e-14, change no digit of
    // it: rounding, and the band edge of the atmosphere at 500 km that the orbit crosses twice
    // a revolution, placed differently by the two step sequences). 1e-6 m over 30 days is
    // below that floor; the capture radius is 1 m.
    EXPECT_LT(rp.worst_miss, 5e-3) << "the retargeted throws hit in the replay too";
    EXPECT_LT(worst_at_catch, 5e-3) << "the relative position at each catch";
    EXPECT_LT(rp.worst_dv_from, 1e-12) << "the thrower recoils by -(m/M) dv";
    EXPECT_LT(rp.worst_dv_to, 1e-6) << "the catcher's velocity change conserves momentum";
    std::cout << "keep: " << r.exchanges.size() << " exchanges, total throw speed " << r.total_dv
              << " m/s; replay: worst excess " << rp.worst_excess << " m, miss " << rp.worst_miss
              << " m, at the catches " << worst_at_catch << " m, dv_to " << rp.worst_dv_to << " m/s\n";
}

TEST(keep, each_exchange_replayed_on_its_own_to_a_micrometre) {
    // every exchange of the bundled month flown again by the test's own integration from the
    // library's states at its planning time: the relative state after the catch agrees to
    // 1e-6 m (position) and 1e-9 m/s, the miss is the one reported (the whole month from the
    // epoch is limited by the floor of two integrations over days, above)
    const Scenario sc = bundled();
    const TruthModel m = truth_model(sc);
    const KeepResult r = keep(m, sc.problem, *sc.campaign->keep);
    ASSERT_GE(r.exchanges.size(), 5u);
    double worst_r = 0.0, worst_v = 0.0, worst_miss = 0.0, worst_drift = 0.0;
    const int revs = sc.campaign->keep->drift_revs;
    for (const KeepExchange& x : r.exchanges) {
        const std::vector<Event> ev{{x.from, x.t_e, x.t_m, x.dv_inertial, x.dv_from, x.dv_to, true}};
        // the drift's period is the exchange's own reference orbit's: the circle through the
        // catching satellite at the planning time (keep.hpp)
        const double rc = x.states_planned[static_cast<std::size_t>(x.to)].head<3>().norm();
        const double T = 2 * pi * std::sqrt(rc * rc * rc / MU);
        std::vector<std::pair<double, double>> along;
        const ReplayResult rp =
            replay(sc, m, ev, x.t_m + revs * T, nullptr, &x.states_planned, x.planned_at, x.from, &along, T);
        const double drift = fitted_drift(along, x.t_m, T, revs);
        worst_drift = std::max(worst_drift, std::abs(drift));
        // the reported drift is of the thrower about the catcher of the exchange; the test's of
        // satellite 0 about satellite 1: the sign flips when satellite 0 catches
        EXPECT_NEAR(drift, x.to == 1 ? x.drift_per_rev : -x.drift_per_rev, 1e-4)
            << "the reported truth drift after the catch at " << x.t_m;
        Y y{};
        for (std::size_t b = 0; b < 2; ++b)
            for (std::size_t i = 0; i < 6; ++i) y[6 * b + i] = x.states_after[b][static_cast<Eigen::Index>(i)];
        const State lib = relative(y);
        worst_r = std::max(worst_r, (rp.after_catch[0].head<3>() - lib.head<3>()).norm());
        worst_v = std::max(worst_v, (rp.after_catch[0].tail<3>() - lib.tail<3>()).norm());
        worst_miss = std::max(worst_miss, std::abs(rp.misses[0] - x.miss_norm));
        EXPECT_LT(rp.worst_dv_from, 1e-12);
        EXPECT_LT(rp.worst_dv_to, 1e-9);
    }
    EXPECT_LT(worst_r, 1e-6);
    EXPECT_LT(worst_v, 1e-9);
    EXPECT_LT(worst_miss, 1e-6);
    EXPECT_LT(worst_drift, retarget_drift_tol) << "every exchange stops the drift, by the test's own fit";
    std::cout << "each exchange on its own: relative position " << worst_r << " m, velocity " << worst_v
              << " m/s, miss " << worst_miss << " m; drift after the catch (the test's fit) up to " << worst_drift
              << " m/rev\n";
}

TEST(keep, every_exchange_stops_the_truth_drift_and_respects_the_limits) {
    const Scenario sc = bundled();
    const KeepOptions& k = *sc.campaign->keep;
    const KeepResult r = keep(truth_model(sc), sc.problem, k);
    double last_catch = -1e300;
    for (const KeepExchange& x : r.exchanges) {
        EXPECT_EQ(x.retarget_status, RetargetStatus::ok);
        EXPECT_LT(std::abs(x.drift_per_rev), retarget_drift_tol);
        EXPECT_LT(x.miss_norm, retarget_miss_tol);
        EXPECT_GE(x.t_e, last_catch + k.min_gap - 1e-9);
        EXPECT_GE(x.t_m - x.t_e, k.flight_lo - 1e-9);
        EXPECT_LE(x.t_m - x.t_e, k.flight_hi + 1e-9);
        EXPECT_LE(x.dv.norm(), k.max_throw_speed * (1 + 1e-9));
        EXPECT_GE(x.t_e, x.planned_at);
        EXPECT_NEAR(x.dv.norm(), x.dv_inertial.norm(), 1e-12);
        last_catch = x.t_m;
    }
    double sum = 0.0;
    for (const KeepExchange& x : r.exchanges) sum += x.dv.norm();
    EXPECT_NEAR(r.total_dv, sum, 1e-12);
    // the keep ends at its duration (or at a catch planned before it and made after it)
    ASSERT_FALSE(r.exchanges.empty());
    EXPECT_GE(r.end, sc.problem.epoch + k.duration);
    EXPECT_EQ(r.end, std::max(sc.problem.epoch + k.duration, r.exchanges.back().t_m));
    EXPECT_EQ(r.samples.back().t, r.end);
}

TEST(keep, a_box_no_exchange_can_hold_is_an_answer) {
    Scenario sc = bundled();
    KeepOptions k = *sc.campaign->keep;
    k.duration = 3 * 86400.0;
    k.box.along_track = {-105.0, 105.0}; // the ellipse alone spans ±100 m along-track
    const KeepResult r = keep(truth_model(sc), sc.problem, k);
    EXPECT_FALSE(r.held);
    // the limits hold even for exchanges made in a hurry (the retargeting moves t_m)
    for (const KeepExchange& x : r.exchanges) {
        EXPECT_GE(x.t_m - x.t_e, k.flight_lo - 1e-9);
        EXPECT_LE(x.t_m - x.t_e, k.flight_hi + 1e-9);
        EXPECT_LE(x.dv.norm(), k.max_throw_speed);
    }
    EXPECT_FALSE(r.reason.empty());
    ASSERT_FALSE(r.violations.empty());
    for (const KeepViolation& v : r.violations) {
        EXPECT_GT(v.worst, 0.0);
        EXPECT_LE(v.t_start, v.t_end);
    }
}

TEST(keep, without_drag_or_exits_nothing_is_thrown) {
    Scenario sc = bundled();
    TruthModel m = truth_model(sc);
    m.drag.reset();
    KeepOptions k = *sc.campaign->keep;
    k.duration = 86400.0;
    k.box.along_track = {-5000.0, 5000.0};
    const KeepResult r = keep(m, sc.problem, k);
    EXPECT_TRUE(r.held) << r.reason;
    EXPECT_TRUE(r.exchanges.empty());
    EXPECT_EQ(r.total_dv, 0.0);
    // a sample every 1/80 revolution from the epoch to the end
    const double T = period(m.reference.omega());
    EXPECT_NEAR(static_cast<double>(r.samples.size()), std::ceil(86400.0 / T * keep_samples_per_rev) + 1, 2.0);
}

TEST(keep, invalid_options_name_the_field) {
    const Scenario sc = bundled();
    KeepOptions k = *sc.campaign->keep;
    auto throws = [&](KeepOptions o, const std::string& field) {
        try {
            (void)keep(truth_model(sc), sc.problem, o);
            ADD_FAILURE() << field << ": no exception";
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
        }
    };
    KeepOptions o = k;
    o.box.radial = {5.0, -5.0};
    throws(o, "box.radial");
    o = k;
    o.duration = max_keep_duration * 2;
    throws(o, "duration");
    o = k;
    o.min_gap = -1.0;
    throws(o, "min_gap");
    o = k;
    o.flight_hi = o.flight_lo;
    throws(o, "flight_time");
    o = k;
    o.box.along_track = {-400.0, 50.0}; // the initial along-track position is 100 m
    throws(o, "outside the box (along_track)");
    // a precondition (std::invalid_argument, exit 3), never a user's error with a JSON path:
    // the command refuses the user's box first, from initial_relative_position
    try {
        (void)keep(truth_model(sc), sc.problem, o);
    } catch (const InputError& e) {
        ADD_FAILURE() << "an InputError from inside keep(): " << e.what();
    } catch (const std::invalid_argument& e) {
        EXPECT_EQ(std::string(e.what()).find("/campaign"), std::string::npos) << e.what();
    }
    const Vec3 rho0 = initial_relative_position(truth_model(sc), sc.problem);
    EXPECT_NEAR(rho0[0], 100.0, 1e-6);
    EXPECT_NEAR(rho0[1], 50.0, 1e-6);
    EXPECT_NEAR(rho0[2], 0.0, 1e-6);
}

TEST(keep, a_reshape_flown_in_truth_replays_to_a_micrometre) {
    // configs/campaign-reshape-iss.json: the two-exchange reshape of paper-3, flown in two-body
    // + J2 at i = 51.6 deg, each throw retargeted (the last also to stop the drift)
    const Scenario sc = load_scenario(std::string(MASSX_SOURCE_DIR) + "/configs/campaign-reshape-iss.json");
    const CampaignSpec& cs = *sc.campaign;
    ASSERT_EQ(cs.model, CampaignModel::truth);
    const ReshapeResult rs = reshape(sc.problem, cs.target, cs.limits, cs.options);
    ASSERT_TRUE(rs.found) << rs.reason;
    const TruthModel m = truth_model(sc);
    const TruthCampaign tc = fly_campaign_in_truth(m, sc.problem, rs.best.flight, cs.drift_revs);
    ASSERT_TRUE(tc.ok) << tc.reason;
    ASSERT_EQ(tc.steps.size(), 2u);
    std::vector<Event> ev;
    for (const TruthCampaignStep& x : tc.steps) ev.push_back({x.from, x.t_e, x.t_m, x.dv_inertial, {}, {}, false});
    const ReplayResult rp = replay(sc, m, ev, tc.steps.back().t_m, nullptr);
    for (std::size_t i = 0; i < tc.steps.size(); ++i) {
        const TruthCampaignStep& x = tc.steps[i];
        // the throw misses by what the library says it misses by (below 1e-4 m, the retargeting's aim)
        EXPECT_NEAR(rp.misses[i], x.retarget.miss_norm, 1e-7) << "exchange " << i + 1;
        EXPECT_LT((rp.after_catch[i].head<3>() - x.relative_after.head<3>()).norm(), 1e-6) << "exchange " << i + 1;
        EXPECT_LT((rp.after_catch[i].tail<3>() - x.relative_after.tail<3>()).norm(), 1e-9) << "exchange " << i + 1;
        EXPECT_LT(x.retarget.miss_norm, retarget_miss_tol);
        // the earlier catches keep the plan's time; the last one moves to stop the drift
        if (i + 1 < tc.steps.size()) {
            EXPECT_EQ(x.t_m, x.t_m_cw);
        }
        EXPECT_EQ(x.t_e, rs.best.flight.steps[i].result.t_e);
    }
    EXPECT_LT(std::abs(tc.steps.back().drift_per_rev), retarget_drift_tol);
    // the truth orbit is near the CW target, not on it: CW's own error at this size and height
    EXPECT_NEAR(tc.steps.back().A, cs.target.A, 3.0);
    EXPECT_NEAR(tc.steps.back().B, cs.target.B, 3.0);
    std::cout << "reshape in truth: miss " << rp.worst_miss << " m; after the catches: "
              << (rp.after_catch[0].head<3>() - tc.steps[0].relative_after.head<3>()).norm() << ", "
              << (rp.after_catch[1].head<3>() - tc.steps[1].relative_after.head<3>()).norm() << " m; final A "
              << tc.steps.back().A << " m, B " << tc.steps.back().B << " m\n";
}

TEST(keep, a_reshape_in_truth_ends_at_its_target_by_the_tests_own_integration) {
    // issue 25: configs/campaign-reshape-iss.json through the campaign command, the throws of its
    // JSON report flown again from the epoch by the test's own integration; just after the last
    // catch, A and B from the test's relative state by eq. (5) written out here, and the drift
    // over drift_revs revolutions after it by the test's own fit: the target A = B = 100 m to
    // 1 cm, no drift to 1e-3 m/rev (the CW sequence retargeted in truth ended 1.4 and 1.9 m off)
    const std::string path = std::string(MASSX_SOURCE_DIR) + "/configs/campaign-reshape-iss.json";
    const Scenario sc = load_scenario(path);
    CampaignOptions o;
    o.common.scenario = path;
    o.common.json = true;
    const Outcome out = run_campaign(o, sc);
    ASSERT_TRUE(out.answered) << out.reason;
    std::vector<Event> ev;
    for (const auto& x : out.json.at("sequence")) {
        const auto& d = x.at("dv_inertial");
        ev.push_back({x.at("from") == "thrower" ? 0 : 1, x.at("t_e").get<double>(), x.at("t_m").get<double>(),
                      Vec3(d[0].get<double>(), d[1].get<double>(), d[2].get<double>()), {}, {}, false});
    }
    ASSERT_EQ(ev.size(), 2u);
    const TruthModel m = truth_model(sc);
    const int revs = sc.campaign->drift_revs;
    const double T = 2 * pi * std::sqrt(std::pow(m.reference.radius, 3) / MU), w = 2 * pi / T;
    std::vector<std::pair<double, double>> along;
    const ReplayResult rp = replay(sc, m, ev, ev.back().t_m + revs * T, nullptr, nullptr, 0.0, 0, &along);
    EXPECT_LT(rp.worst_miss, retarget_miss_tol) << "every reported throw hits in the test's flight";
    // along-track, cross-track, radial: z = 2 C1 + A sin(φ + θ), y = B sin(ψ + θ) (eqs. (5)-(7))
    const State& s = rp.after_catch.back();
    const double A = std::hypot(s[5] / w, 2 * s[3] / w + 3 * s[2]), B = std::hypot(s[1], s[4] / w);
    const double drift = fitted_drift(along, ev.back().t_m, T, revs);
    EXPECT_NEAR(A, sc.campaign->target.A, 0.01);
    EXPECT_NEAR(B, sc.campaign->target.B, 0.01);
    EXPECT_LT(std::abs(drift), 1e-3);
    // and the report says what the test measured
    EXPECT_NEAR(out.json.at("final").at("A").get<double>(), A, 1e-5);
    EXPECT_NEAR(out.json.at("final").at("B").get<double>(), B, 1e-5);
    std::cout << "reshape in truth, the test's own flight: A - target = " << A - sc.campaign->target.A
              << " m, B - target = " << B - sc.campaign->target.B << " m, drift " << drift
              << " m/rev, miss " << rp.worst_miss << " m\n";
}

TEST(keep, closest_keeps_the_size_that_min_dv_erodes) {
    // the bundled month: each min-dv drift stop shrinks the in-plane ellipse (A from 50 m to
    // about 10 m), closest keeps it (and the box); measured, docs/campaign.md
    Scenario sc = bundled();
    const TruthModel m = truth_model(sc);
    KeepOptions k = *sc.campaign->keep;
    const KeepResult dv = keep(m, sc.problem, k);
    k.objective = Objective::closest;
    const KeepResult cl = keep(m, sc.problem, k);
    ASSERT_TRUE(dv.held && cl.held) << dv.reason << " / " << cl.reason;
    ASSERT_FALSE(dv.exchanges.empty() || cl.exchanges.empty());
    EXPECT_LT(dv.exchanges.back().A, 25.0);
    for (const KeepExchange& x : cl.exchanges) {
        EXPECT_NEAR(x.A, 50.0, 5.0) << "at " << x.t_m / 86400 << " d";
        EXPECT_LT(std::abs(x.drift_per_rev), retarget_drift_tol);
    }
    const ReplayResult rp = replay(sc, m, events_of(cl), sc.problem.epoch + k.duration, &k.box);
    EXPECT_LE(rp.worst_excess, 0.0);
}

TEST(keep, a_long_reload_is_waited_for_and_the_first_failure_is_the_reason) {
    // min_gap of 4 days: the box is left while the mechanism reloads; an exchange is planned only
    // within two revolutions of its throw (a CW plan made days ahead would not hold), and the
    // reason is the first thing that went wrong
    Scenario sc = bundled();
    KeepOptions k = *sc.campaign->keep;
    k.duration = 12 * 86400.0;
    k.min_gap = 4 * 86400.0;
    const TruthModel m = truth_model(sc);
    const KeepResult r = keep(m, sc.problem, k);
    EXPECT_FALSE(r.held);
    ASSERT_FALSE(r.violations.empty());
    char first[64];
    std::snprintf(first, sizeof first, "leaves the box at t = %.1f s", r.violations.front().t_start);
    EXPECT_NE(r.reason.find(first), std::string::npos) << r.reason;
    const double T = period(m.reference.omega());
    double last = -1e300;
    for (const KeepExchange& x : r.exchanges) {
        // the throw window: one revolution from the reload, which is at most one revolution ahead
        EXPECT_LE(x.t_e - x.planned_at, 2 * T * (1 + 1e-12));
        EXPECT_GE(x.t_e, last + k.min_gap - 1e-9);
        last = x.t_m;
    }
}
