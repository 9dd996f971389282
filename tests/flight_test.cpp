// massx::fly (flight.hpp) against a reference that shares no code with it: its own force model
// (two-body + J2, + the exponential atmosphere's drag, written out here), its own integrator
// (Boost.Odeint's Dormand–Prince 5(4) on long double states, each free body flown on its own),
// its own event loop and its own momentum bookkeeping. The throws are aimed by Newton
// iterations of that reference so that the catches happen.
//
// massx types and TruthModel only configure the code under test; the reference calls neither
// massx::gravity, nor massx::fly of truth_model.hpp, nor any massx integrator.

#include "massx/flight.hpp"

#include <boost/numeric/odeint.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

// GCC 12 warns, falsely, that odeint's temporaries "may be used uninitialized".
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

using namespace massx;

namespace {

namespace odeint = boost::numeric::odeint;

using LD = long double;
using Y6 = std::array<LD, 6>;
using V3L = Eigen::Matrix<LD, 3, 1>;

constexpr double MU = 3.986004418e14, RE = 6378136.3, J2 = 1.0826266835e-3, OMEGA_E = 7.292115e-5;
constexpr double R0 = 6.9e6; // the reference orbit's radius, m (altitude 522 km)
const double INC = 51.6 * pi / 180, RAAN = 0.3, U0 = 1.1;
const double T0 = 2 * pi * std::sqrt(R0 * R0 * R0 / MU); // its period, 5704 s

/// The code under test's model: LEO, J2 (TruthModel's default), rtol 1e-15 unless told (the
/// rtol test below: at 1e-14 the code's own integration error reaches 1.2e-6 m in one revolution).
TruthModel model(double rtol = 1e-15, bool drag = false, bool extended = false) {
    TruthModel m;
    m.reference.radius = R0;
    m.reference.mu = MU;
    m.reference.inclination = INC;
    m.reference.raan = RAAN;
    m.reference.arg_latitude = U0;
    m.earth_radius = RE;
    m.j2_coefficient = J2;
    m.rtol = rtol;
    m.extended = extended;
    if (drag) {
        DragModel d;
        d.rotation_rate = OMEGA_E;
        m.drag = d;
    }
    return m;
}

// ---- the reference ---------------------------------------------------------------------------

/// Its force model and tolerance.
struct Ref {
    bool j2 = true;
    bool drag = false;
    LD tol = 1e-17L; ///< relative; absolute tol · R0 (7e-11 m) per step
};

/// Vallado's exponential atmosphere in its 500–600 km band (table 8-4: h0 = 500 km,
/// ρ0 = 6.967e-13 kg/m³, H = 63.822 km), the only band these orbits visit.
LD density(LD altitude) {
    if (!(altitude >= 500e3L && altitude < 600e3L)) throw std::logic_error("reference: altitude outside 500-600 km");
    return 6.967e-13L * std::exp(-(altitude / 1000 - 500) / 63.822L);
}

/// The potential U (the negative of the potential energy per unit mass) of two-body + J2:
/// U = μ/r − μ J2 Re² (3 z² − r²) / (2 r⁵). Its gradient, worked out by hand:
///   ∂U/∂x = −μ x/r³ − (3/2) J2 μ Re² x/r⁵ (1 − 5 z²/r²), the same for y, and
///   ∂U/∂z = −μ z/r³ − (3/2) J2 μ Re² z/r⁵ (3 − 5 z²/r²),
/// i.e. a = −μ r/r³ + k (x (1 − 5z²/r²), y (1 − 5z²/r²), z (3 − 5z²/r²)), k = −1.5 J2 μ Re²/r⁵
/// (checked against a finite difference of U below).
LD potential(const V3L& r) {
    const LD rn = r.norm();
    return LD(MU) / rn - LD(MU) * LD(J2) * LD(RE) * LD(RE) * (3 * r[2] * r[2] - rn * rn) / (2 * std::pow(rn, 5));
}

/// d/dt of one body; bc = c_d A / mass (m²/kg), 0: no drag.
struct Rhs {
    const Ref* rf;
    LD bc;
    void operator()(const Y6& y, Y6& d, LD /*t*/) const {
        const LD x = y[0], yy = y[1], z = y[2];
        const LD r2 = x * x + yy * yy + z * z, r = std::sqrt(r2), r3 = r2 * r;
        LD ax = -LD(MU) * x / r3, ay = -LD(MU) * yy / r3, az = -LD(MU) * z / r3;
        if (rf->j2) {
            const LD k = -1.5L * LD(J2) * LD(MU) * LD(RE) * LD(RE) / (r3 * r2), q = z * z / r2;
            ax += k * x * (1 - 5 * q);
            ay += k * yy * (1 - 5 * q);
            az += k * z * (3 - 5 * q);
        }
        if (rf->drag && bc > 0) {
            // the air co-rotates with the Earth about +z: v_r = v − ω_E ẑ × r, ẑ × r = (−y, x, 0)
            const LD vx = y[3] + LD(OMEGA_E) * yy, vy = y[4] - LD(OMEGA_E) * x, vz = y[5];
            const LD vr = std::sqrt(vx * vx + vy * vy + vz * vz);
            const LD f = -0.5L * density(r - LD(RE)) * bc * vr;
            ax += f * vx;
            ay += f * vy;
            az += f * vz;
        }
        d = {y[3], y[4], y[5], ax, ay, az};
    }
};

/// One body from ta to tb, Dormand–Prince 5(4), controlled.
void fly_body(const Ref& rf, Y6& y, LD bc, double ta, double tb) {
    if (!(tb > ta)) return;
    auto st = odeint::make_controlled(rf.tol * LD(R0), rf.tol, odeint::runge_kutta_dopri5<Y6, LD, Y6, LD>());
    odeint::integrate_adaptive(st, Rhs{&rf, bc}, y, LD(ta), LD(tb), LD(std::min(5.0, tb - ta)));
}

struct RBody {
    LD mass = 0;
    LD cda = 0;      ///< c_d A, m²
    int aboard = -1; ///< its holder, −1 free
    Y6 x{};
};
struct RState {
    double t = 0;
    std::vector<RBody> b;
};

/// A body's mass with everything aboard it (and aboard that, should it come to that).
LD group_mass(const RState& s, std::size_t k) {
    LD m = s.b[k].mass;
    for (std::size_t j = 0; j < s.b.size(); ++j)
        if (s.b[j].aboard == static_cast<int>(k)) m += group_mass(s, j);
    return m;
}

/// Every body aboard another takes the state of the free body at the bottom of its chain.
void sync(RState& s) {
    for (RBody& b : s.b) {
        int r = b.aboard;
        if (r < 0) continue;
        while (s.b[static_cast<std::size_t>(r)].aboard >= 0) r = s.b[static_cast<std::size_t>(r)].aboard;
        b.x = s.b[static_cast<std::size_t>(r)].x;
    }
}

/// The free bodies from s.t to tb, each on its own, with its ballistic coefficient
/// c_d A / (its mass and what it holds).
void ref_phase(const Ref& rf, RState& s, double tb) {
    for (std::size_t k = 0; k < s.b.size(); ++k) {
        if (s.b[k].aboard >= 0) continue;
        const LD bc = rf.drag && s.b[k].cda > 0 ? s.b[k].cda / group_mass(s, k) : 0.0L;
        fly_body(rf, s.b[k].x, bc, s.t, tb);
    }
    s.t = tb;
    sync(s);
}

V3L pos(const Y6& x) { return V3L(x[0], x[1], x[2]); }
V3L vel(const Y6& x) { return V3L(x[3], x[4], x[5]); }
void set_vel(Y6& x, const V3L& v) { x[3] = v[0], x[4] = v[1], x[5] = v[2]; }

struct RRecord {
    bool happened = false;
    Vec3 miss = Vec3::Zero();
    RState before, after;
};

/// One event by momentum: the payload's group leaves the holder's group (or joins the catcher's)
/// and the total momentum of the two is what it was.
RRecord ref_apply(RState& s, const FlightEvent& e) {
    RRecord rec;
    rec.before = s;
    const std::size_t p = e.payload, b = e.body;
    if (e.kind == EventKind::throw_payload) {
        if (s.b[p].aboard == static_cast<int>(b)) {
            const LD mp = group_mass(s, p);
            const V3L momentum = group_mass(s, b) * vel(s.b[b].x); // the holder with all it holds
            const V3L vp = vel(s.b[b].x) + e.dv.cast<LD>();
            s.b[p].aboard = -1;
            s.b[p].x = s.b[b].x;
            set_vel(s.b[p].x, vp);
            set_vel(s.b[b].x, (momentum - mp * vp) / group_mass(s, b)); // what stays aboard recoils
            rec.happened = true;
        }
    } else {
        const V3L miss = pos(s.b[p].x) - pos(s.b[b].x);
        rec.miss = miss.cast<double>();
        if (s.b[p].aboard < 0 && miss.norm() <= LD(e.capture_radius)) {
            const LD mp = group_mass(s, p), mc = group_mass(s, b);
            const V3L momentum = mc * vel(s.b[b].x) + mp * vel(s.b[p].x);
            set_vel(s.b[b].x, momentum / (mc + mp));
            s.b[p].aboard = static_cast<int>(b);
            rec.happened = true;
        }
    }
    sync(s);
    rec.after = s;
    return rec;
}

struct RRun {
    RState end;
    std::vector<RRecord> records;
    std::vector<RState> samples; ///< at the requested times (after the events at them)
};

/// From s through `events` (the ones at s.t and later) to t_end, stopping at each sample time.
RRun ref_run(const Ref& rf, RState s, const std::vector<FlightEvent>& events, double t_end,
             const std::vector<double>& times = {}) {
    RRun out;
    sync(s);
    std::size_t i = 0, j = 0;
    while (true) {
        for (; i < events.size() && events[i].t <= s.t; ++i) out.records.push_back(ref_apply(s, events[i]));
        for (; j < times.size() && times[j] <= s.t; ++j) out.samples.push_back(s);
        double next = t_end;
        if (i < events.size()) next = std::min(next, events[i].t);
        if (j < times.size()) next = std::min(next, times[j]);
        if (next > s.t) {
            ref_phase(rf, s, next);
            continue;
        }
        break;
    }
    out.end = s;
    return out;
}

// ---- scenarios -------------------------------------------------------------------------------

/// The unit vectors of the orbit plane (inclination INC, node RAAN).
Vec3 plane_p() { return Vec3(std::cos(RAAN), std::sin(RAAN), 0); }
Vec3 plane_q() { return Vec3(-std::sin(RAAN) * std::cos(INC), std::cos(RAAN) * std::cos(INC), std::sin(INC)); }
Vec3 plane_n() { return plane_p().cross(plane_q()); }

/// On the circle of radius R0 at argument of latitude u (plus `along` metres along it), at the
/// circular speed, with optional radial and normal position offsets.
Inertial circular(double along, double radial = 0.0, double normal = 0.0) {
    const double u = U0 + along / R0;
    const Vec3 er = std::cos(u) * plane_p() + std::sin(u) * plane_q();
    const Vec3 et = -std::sin(u) * plane_p() + std::cos(u) * plane_q();
    Inertial x;
    x << (R0 + radial) * er + normal * plane_n(), std::sqrt(MU / R0) * et;
    return x;
}

FlightBody body(const std::string& name, double mass, double cd, double area, const Inertial& x, int aboard = -1) {
    FlightBody b;
    b.name = name;
    b.mass = mass;
    b.drag = {cd, area};
    b.state = x;
    b.aboard = aboard;
    return b;
}
FlightBody payload(const std::string& name, double mass, int aboard, double area = 0.05) {
    // the state of a body aboard is ignored: NaN says so
    return body(name, mass, 2.2, area, Inertial::Constant(std::numeric_limits<double>::quiet_NaN()), aboard);
}

struct Scenario {
    std::vector<FlightBody> bodies;
    std::vector<FlightEvent> events;
    double t0 = 0.0, t_end = 0.0;
    bool drag = false;
};

RState initial(const Scenario& sc) {
    RState s;
    s.t = sc.t0;
    for (const FlightBody& fb : sc.bodies) {
        RBody b;
        b.mass = fb.mass;
        b.cda = LD(fb.drag.cd) * LD(fb.drag.area);
        b.aboard = fb.aboard;
        if (fb.aboard < 0)
            for (std::size_t i = 0; i < 6; ++i) b.x[i] = fb.state[static_cast<Eigen::Index>(i)];
        s.b.push_back(b);
    }
    return s;
}

void add_events(Scenario& sc, std::initializer_list<FlightEvent> ev) {
    for (const FlightEvent& e : ev) sc.events.push_back(e);
    std::stable_sort(sc.events.begin(), sc.events.end(), [](const FlightEvent& a, const FlightEvent& b) { return a.t < b.t; });
}

/// A throw's free parameters u → its δv and the catch's time, given the reference's state at
/// the throw.
struct Shot {
    Vec3 dv;
    double tm;
};
using Param = std::function<Shot(const Vec3& u, const RState& at_throw)>;

/// Aims a throw: Newton iterations (Jacobian by forward differences of reference flights) on u
/// until the payload, thrown by `from` at te, is at `to`'s position plus `offset` at the catch's
/// time; then adds the throw and the catch (capture radius R) to the scenario. Reference
/// flights at 1e-14 (the aim needs no more), from the state at te.
void aim(Scenario& sc, std::size_t from, std::size_t p, double te, std::size_t to, const Param& param, Vec3 u,
         const Vec3& h, const Vec3& offset, double R) {
    Ref rf;
    rf.drag = sc.drag;
    rf.tol = 1e-14L;
    for (const FlightEvent& e : sc.events)
        if (e.t == te) throw std::logic_error("aim: another event at the throw's time");
    const RState at = ref_run(rf, initial(sc), sc.events, te).end;
    std::vector<FlightEvent> later;
    for (const FlightEvent& e : sc.events)
        if (e.t > te) later.push_back(e);
    auto F = [&](const Vec3& uu) {
        const Shot s = param(uu, at);
        std::vector<FlightEvent> ev{throw_event(from, p, te, s.dv)};
        ev.insert(ev.end(), later.begin(), later.end());
        const RRun r = ref_run(rf, at, ev, s.tm);
        return Vec3((pos(r.end.b[p].x) - pos(r.end.b[to].x)).cast<double>() - offset);
    };
    Vec3 f = F(u);
    Mat3 J;
    for (int it = 0; it < 10 && f.norm() > 1e-7; ++it) {
        if (it < 2)
            for (int c = 0; c < 3; ++c) {
                Vec3 du = Vec3::Zero();
                du[c] = h[c];
                J.col(c) = (F(u + du) - f) / h[c];
            }
        u -= J.fullPivLu().solve(f);
        f = F(u);
    }
    if (!(f.norm() < 1e-5)) throw std::logic_error("aim: Newton did not converge, |F| = " + std::to_string(f.norm()));
    const Shot s = param(u, at);
    add_events(sc, {throw_event(from, p, te, s.dv), catch_event(p, to, s.tm, R)});
}

/// A throw at te to be caught at tm: u is δv itself.
Param at_time(double tm) {
    return [tm](const Vec3& u, const RState&) { return Shot{u, tm}; };
}
void aim_at(Scenario& sc, std::size_t from, std::size_t p, double te, std::size_t to, double tm, const Vec3& offset,
            double R = 1.0) {
    aim(sc, from, p, te, to, at_time(tm), Vec3::Zero(), Vec3::Constant(1e-3), offset, R);
}

/// A throw to be caught back by the thrower itself: in linear theory a payload thrown off its
/// holder only meets it again after half a revolution, and only if thrown along the orbit
/// normal. So the normal component vn is given, and u = (δv along-track, δv radial, the flight
/// time), from (0, 0, half a period).
void aim_back(Scenario& sc, std::size_t from, std::size_t p, double te, double vn, const Vec3& offset,
              double R = 1.0) {
    Param param = [from, te, vn](const Vec3& u, const RState& at) {
        const Y6& x = at.b[from].x;
        const Vec3 r = pos(x).cast<double>(), v = vel(x).cast<double>();
        const Vec3 er = r.normalized(), en = r.cross(v).normalized(), et = en.cross(er);
        return Shot{u[0] * et + u[1] * er + vn * en, te + u[2]};
    };
    aim(sc, from, p, te, from, param, Vec3(0, 0, T0 / 2), Vec3(1e-3, 1e-3, 1.0), offset, R);
}

// ---- comparisons -----------------------------------------------------------------------------

/// The worst differences of the code's states from the reference's.
struct Worst {
    double pos = 0, vel = 0, miss = 0;
    void add(const Inertial& code, const Y6& ref) {
        Eigen::Matrix<LD, 6, 1> d;
        for (std::size_t i = 0; i < 6; ++i) d[static_cast<Eigen::Index>(i)] = LD(code[static_cast<Eigen::Index>(i)]) - ref[i];
        pos = std::max(pos, static_cast<double>(d.head<3>().norm()));
        vel = std::max(vel, static_cast<double>(d.tail<3>().norm()));
    }
    void merge(const Worst& o) {
        pos = std::max(pos, o.pos);
        vel = std::max(vel, o.vel);
        miss = std::max(miss, o.miss);
    }
};

constexpr double POS_TOL = 1e-6, VEL_TOL = 1e-9; // m, m/s

void compare_states(const FlightState& code, const RState& ref, const std::string& what, Worst& w) {
    ASSERT_EQ(code.x.size(), ref.b.size());
    for (std::size_t k = 0; k < ref.b.size(); ++k) {
        Worst one;
        one.add(code.x[k], ref.b[k].x);
        EXPECT_LT(one.pos, POS_TOL) << what << ", body " << k;
        EXPECT_LT(one.vel, VEL_TOL) << what << ", body " << k;
        EXPECT_EQ(code.aboard[k], ref.b[k].aboard) << what << ", body " << k;
        w.merge(one);
    }
}

/// Every event's before and after, and the end, against the reference.
Worst compare_flight(const FlightResult& code, const RRun& ref) {
    Worst w;
    EXPECT_EQ(code.events.size(), ref.records.size());
    for (std::size_t i = 0; i < std::min(code.events.size(), ref.records.size()); ++i) {
        const EventRecord& c = code.events[i];
        const RRecord& r = ref.records[i];
        const std::string what = "event " + std::to_string(i) + " at t = " + std::to_string(c.event.t);
        EXPECT_EQ(c.happened, r.happened) << what;
        compare_states(c.before, r.before, what + ", before", w);
        compare_states(c.after, r.after, what + ", after", w);
        if (c.event.kind == EventKind::catch_payload) {
            const double dm = (c.miss - r.miss).norm();
            EXPECT_LT(dm, POS_TOL) << what << ", the miss";
            EXPECT_NEAR(c.miss_norm, c.miss.norm(), 1e-15 * (1 + c.miss.norm())) << what;
            w.miss = std::max(w.miss, dm);
        }
    }
    compare_states(code.end, ref.end, "the end", w);
    return w;
}

void report(const std::string& name, const Worst& w) {
    std::printf("%s: worst |dr| %.3g m, |dv| %.3g m/s, miss %.3g m (tolerances %.0e m, %.0e m/s)\n", name.c_str(), w.pos,
                w.vel, w.miss, POS_TOL, VEL_TOL);
    char buf[128];
    std::snprintf(buf, sizeof buf, "%.3e m, %.3e m/s, miss %.3e m", w.pos, w.vel, w.miss);
    ::testing::Test::RecordProperty("worst_difference", buf);
}

/// Σ m_k v_k over every body (a body aboard: its own mass, its holder's velocity).
V3L momentum(const std::vector<FlightBody>& bodies, const FlightState& s) {
    V3L p = V3L::Zero();
    for (std::size_t k = 0; k < bodies.size(); ++k) p += LD(bodies[k].mass) * s.x[k].tail<3>().cast<LD>();
    return p;
}

/// A scenario, flown by the code and by the reference (at its full tolerance).
struct Case {
    std::string name;
    Scenario sc;
    TruthModel m;
    FlightResult code;
    RRun ref;
    double code_seconds = 0, ref_seconds = 0;
};

Case run_case(const std::string& name, Scenario sc, const TruthModel& m) {
    Case c;
    c.name = name;
    c.sc = std::move(sc);
    c.m = m;
    auto t0 = std::chrono::steady_clock::now();
    c.code = fly(c.m, c.sc.bodies, c.sc.events, c.sc.t0, c.sc.t_end);
    auto t1 = std::chrono::steady_clock::now();
    Ref rf;
    rf.drag = c.sc.drag;
    c.ref = ref_run(rf, initial(c.sc), c.sc.events, c.sc.t_end);
    auto t2 = std::chrono::steady_clock::now();
    c.code_seconds = std::chrono::duration<double>(t1 - t0).count();
    c.ref_seconds = std::chrono::duration<double>(t2 - t1).count();
    return c;
}

const Vec3 OFFSET_1(0.02, -0.03, 0.01), OFFSET_2(-0.015, 0.01, 0.025), OFFSET_3(0.03, 0.02, -0.02),
    OFFSET_4(-0.01, -0.04, 0.0);

/// N = 2: a satellite throws its payload out of its orbit plane and catches it back half a
/// revolution later, twice.
Scenario two_bodies() {
    Scenario sc;
    sc.bodies = {body("A", 40, 2.2, 1.0, circular(0)), payload("P", 3, 0)};
    aim_back(sc, 0, 1, 200, 0.12, OFFSET_1);
    const double t1 = sc.events.back().t;
    aim_back(sc, 0, 1, t1 + 300, -0.08, OFFSET_2);
    sc.t_end = sc.events.back().t + 200;
    return sc;
}

/// N = 3: A throws P to B, B throws it back to A.
Scenario three_bodies(bool drag = false) {
    Scenario sc;
    sc.drag = drag;
    sc.bodies = {body("A", 50, 2.2, 2.0, circular(0)), payload("P", 2, 0, 0.1), body("B", 60, 2.2, 1.5, circular(250, 0, 20))};
    aim_at(sc, 0, 1, 150, 2, 1950, OFFSET_1);
    aim_at(sc, 2, 1, 2200, 0, 3900, OFFSET_2);
    sc.t_end = 4300;
    return sc;
}

/// N = 4: A holds two payloads and throws both to B (the first throw with the second aboard);
/// B, holding both, throws them back one by one (again keeping the other), two in flight at
/// a time.
Scenario four_bodies() {
    Scenario sc;
    sc.bodies = {body("A", 50, 2.2, 1.0, circular(0)), payload("P", 2, 0), payload("Q", 3, 0),
                 body("B", 60, 2.2, 1.0, circular(-220, 10, 15))};
    aim_at(sc, 0, 1, 100, 3, 1900, OFFSET_1);
    aim_at(sc, 0, 2, 500, 3, 2300, OFFSET_2);
    aim_at(sc, 3, 2, 2600, 0, 4300, OFFSET_3);
    aim_at(sc, 3, 1, 2900, 0, 4700, OFFSET_4);
    sc.t_end = 5000;
    return sc;
}

/// N = 5: three satellites, two payloads; five bodies in flight at once for a while.
Scenario five_bodies() {
    Scenario sc;
    sc.bodies = {body("A", 50, 2.2, 1.0, circular(0)), body("B", 45, 2.2, 1.0, circular(200, -5)),
                 body("C", 55, 2.2, 1.0, circular(-180, 0, -25)), payload("P", 2, 0), payload("Q", 1.5, 2)};
    aim_at(sc, 0, 3, 100, 1, 1800, OFFSET_1);
    aim_at(sc, 2, 4, 300, 0, 2000, OFFSET_2);
    aim_at(sc, 1, 3, 2200, 2, 3900, OFFSET_3);
    sc.t_end = 4100;
    return sc;
}

// the scenarios are aimed and flown once, for all the tests that use them
const Case& case2() {
    static const Case c = run_case("N = 2", two_bodies(), model());
    return c;
}
const Case& case3() {
    static const Case c = run_case("N = 3", three_bodies(), model());
    return c;
}
const Case& case4() {
    static const Case c = run_case("N = 4", four_bodies(), model());
    return c;
}
const Case& case5() {
    static const Case c = run_case("N = 5", five_bodies(), model());
    return c;
}

/// The missed catch: A throws P past B, 4 m off; the catch (capture radius 1 m) misses; B's
/// later throw of P does not happen; A finally catches P with the default (infinite) radius.
constexpr double MISS_TM = 1950, MISS_LATE_THROW = 2300, MISS_LAST_CATCH = 3100;
const Vec3 MISS_OFFSET(3.0, -2.0, 1.5);
Scenario missed_catch() {
    Scenario sc;
    sc.bodies = {body("A", 50, 2.2, 1.0, circular(0)), payload("P", 2, 0), body("B", 60, 2.2, 1.0, circular(250, 0, 20))};
    aim_at(sc, 0, 1, 150, 2, MISS_TM, MISS_OFFSET, 1.0);
    add_events(sc, {throw_event(2, 1, MISS_LATE_THROW, Vec3(0.1, 0, 0)), catch_event(1, 0, MISS_LAST_CATCH)});
    sc.t_end = 3500;
    return sc;
}
const Case& case_missed() {
    static const Case c = run_case("missed catch", missed_catch(), model());
    return c;
}

Worst check_case(const Case& c, bool all_happen = true) {
    std::printf("%s: %zu events, code %.3f s, reference %.3f s\n", c.name.c_str(), c.sc.events.size(), c.code_seconds,
                c.ref_seconds);
    if (all_happen)
        for (const RRecord& r : c.ref.records)
            if (!r.happened) ADD_FAILURE() << c.name << ": an aimed event did not happen in the reference";
    const Worst w = compare_flight(c.code, c.ref);
    report(c.name, w);
    return w;
}

} // namespace

// ---- the reference itself --------------------------------------------------------------------

TEST(flight_reference, j2_acceleration_is_the_gradient_of_the_potential) {
    Ref rf;
    double worst = 0;
    for (int k = 0; k < 50; ++k) {
        const double a = 0.37 * k, b = 0.11 * k - 2.0;
        const V3L r = V3L(std::cos(a) * std::cos(b), std::sin(a) * std::cos(b), std::sin(b)) * (6.7e6L + 2e4L * k);
        Y6 y{r[0], r[1], r[2], 0, 0, 0}, d{};
        Rhs{&rf, 0}(y, d, 0);
        V3L grad;
        for (int i = 0; i < 3; ++i) {
            V3L e = V3L::Zero();
            e[i] = 10;
            grad[i] = (-potential(r + 2 * e) + 8 * potential(r + e) - 8 * potential(r - e) + potential(r - 2 * e)) / 120;
        }
        worst = std::max(worst, static_cast<double>((V3L(d[3], d[4], d[5]) - grad).norm() / grad.norm()));
    }
    std::printf("reference: J2 acceleration against the potential's gradient: worst relative %.3g\n", worst);
    EXPECT_LT(worst, 1e-11);
}

TEST(flight_reference, two_body_circular_orbit_in_closed_form) {
    // two-body: the circle of radius R0 at the circular speed, one revolution and a quarter
    Ref rf;
    rf.j2 = false;
    const Inertial x0 = circular(0);
    Y6 y;
    for (std::size_t i = 0; i < 6; ++i) y[i] = x0[static_cast<Eigen::Index>(i)];
    const double t = 1.25 * T0;
    fly_body(rf, y, 0, 0, t);
    using std::cos, std::sin;
    const LD n = std::sqrt(LD(MU) / (LD(R0) * R0 * R0)), u = LD(U0) + n * LD(t);
    const V3L P = plane_p().cast<LD>(), Q = plane_q().cast<LD>();
    const V3L want = LD(R0) * (cos(u) * P + sin(u) * Q), want_v = std::sqrt(LD(MU) / LD(R0)) * (-sin(u) * P + cos(u) * Q);
    const double dr = static_cast<double>((pos(y) - want).norm()), dv = static_cast<double>((vel(y) - want_v).norm());
    std::printf("reference: two-body circle after 1.25 revolutions: |dr| %.3g m, |dv| %.3g m/s\n", dr, dv);
    // far below the 1e-6 m the code is held to (the start rounded to double: ~1e-9 m)
    EXPECT_LT(dr, 2e-8);
    EXPECT_LT(dv, 2e-11);
}

TEST(flight_reference, j2_orbit_by_two_steppers) {
    // with J2, against Cash–Karp 5(4) at a tenth of the tolerance: the reference's own error
    Ref rf;
    const Inertial x0 = circular(0, 300, -50);
    Y6 y, z;
    for (std::size_t i = 0; i < 6; ++i) y[i] = z[i] = x0[static_cast<Eigen::Index>(i)];
    const double t = 1.25 * T0;
    fly_body(rf, y, 0, 0, t);
    auto st = odeint::make_controlled(1e-18L * LD(R0), 1e-18L, odeint::runge_kutta_cash_karp54<Y6, LD, Y6, LD>());
    odeint::integrate_adaptive(st, Rhs{&rf, 0}, z, 0.0L, LD(t), 1.0L);
    const double dr = static_cast<double>((pos(y) - pos(z)).norm()), dv = static_cast<double>((vel(y) - vel(z)).norm());
    std::printf("reference: J2 orbit, Dormand-Prince 1e-17 against Cash-Karp 1e-18: |dr| %.3g m, |dv| %.3g m/s\n", dr, dv);
    EXPECT_LT(dr, 1e-8);
    EXPECT_LT(dv, 1e-11);
}

// ---- required 1: N = 2, 3, 4 (and 5) bodies through throws and catches ------------------------

TEST(flight, two_bodies_thrown_and_caught_back_twice) {
    const Case& c = case2();
    ASSERT_EQ(c.code.events.size(), 4u);
    for (const EventRecord& e : c.code.events) EXPECT_TRUE(e.happened);
    check_case(c);
}

TEST(flight, three_bodies_a_payload_thrown_there_and_back) {
    const Case& c = case3();
    ASSERT_EQ(c.code.events.size(), 4u);
    for (const EventRecord& e : c.code.events) EXPECT_TRUE(e.happened);
    // caught a few cm off, as aimed: the merge is at the catcher's position
    for (const EventRecord& e : c.code.events)
        if (e.event.kind == EventKind::catch_payload) {
            EXPECT_GT(e.miss_norm, 0.01);
            EXPECT_LT(e.miss_norm, 0.1);
            EXPECT_EQ(e.after.x[1], e.after.x[e.event.body]);
            EXPECT_EQ(e.after.x[e.event.body].head<3>(), e.before.x[e.event.body].head<3>());
        }
    check_case(c);
}

TEST(flight, four_bodies_a_satellite_with_two_payloads) {
    const Case& c = case4();
    ASSERT_EQ(c.code.events.size(), 8u);
    for (const EventRecord& e : c.code.events) EXPECT_TRUE(e.happened);
    check_case(c);
}

TEST(flight, five_bodies_all_in_flight_at_once) {
    const Case& c = case5();
    ASSERT_EQ(c.code.events.size(), 6u);
    for (const EventRecord& e : c.code.events) EXPECT_TRUE(e.happened);
    check_case(c);
}

TEST(flight, three_bodies_in_extended_precision) {
    const Case c = run_case("N = 3, extended", case3().sc, model(1e-15, false, true));
    check_case(c);
}

TEST(flight, three_bodies_with_drag_on_the_holders_whole_mass) {
    // drag's ballistic coefficient c_d A / (own mass + what is aboard): A with P aboard before
    // the throw, B with it after the catch (a 4 % change here, ~1e-3 m over the phases)
    const Case c = run_case("N = 3, drag", three_bodies(true), model(1e-15, true));
    check_case(c);
    // and the drag matters far beyond the tolerance: the same flight without it
    Ref rf;
    const RRun no_drag = ref_run(rf, initial(c.sc), c.sc.events, c.sc.t_end);
    Worst w;
    w.add(c.code.end.x[0], no_drag.end.b[0].x);
    std::printf("drag moved A by %.3g m over the flight\n", w.pos);
    EXPECT_GT(w.pos, 1e3 * POS_TOL);
}

TEST(flight, the_differences_are_the_codes_integration_error) {
    // the same flight at falling rtol: the differences from the reference fall with it, so they
    // are the code's integration error (not its bookkeeping), and 1e-15 is needed for 1e-6 m
    const Case& base = case3();
    double last = std::numeric_limits<double>::infinity();
    for (double rtol : {1e-12, 1e-13, 1e-14, 1e-15}) {
        TruthModel m = model(rtol);
        const FlightResult r = fly(m, base.sc.bodies, base.sc.events, base.sc.t0, base.sc.t_end);
        Worst w;
        for (std::size_t k = 0; k < r.end.x.size(); ++k) w.add(r.end.x[k], base.ref.end.b[k].x);
        std::printf("N = 3 at rtol %.0e: worst |dr| %.3g m, |dv| %.3g m/s at the end\n", rtol, w.pos, w.vel);
        EXPECT_LT(w.pos, last);
        last = w.pos;
    }
    EXPECT_LT(last, POS_TOL);
}

// ---- required 2: momentum ------------------------------------------------------------------

TEST(flight, momentum_is_conserved_at_every_event) {
    double worst = 0;
    int events = 0;
    for (const Case* c : {&case2(), &case3(), &case4(), &case5(), &case_missed()}) {
        for (const EventRecord& e : c->code.events) {
            const V3L before = momentum(c->sc.bodies, e.before), after = momentum(c->sc.bodies, e.after);
            const double rel = static_cast<double>((after - before).norm() / before.norm());
            EXPECT_LT(rel, 1e-12) << c->name << ", event at t = " << e.event.t;
            worst = std::max(worst, rel);
            ++events;
        }
    }
    std::printf("momentum over %d events: worst relative change %.3g\n", events, worst);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3e", worst);
    RecordProperty("worst_relative_momentum_change", buf);
}

TEST(flight, a_holder_is_never_caught_or_thrown) {
    // found by this test: a free body that held another could be caught and thrown, and the
    // bookkeeping then used its own mass without its load (momentum changed by 0.39 kg m/s at
    // the catch below and 0.57 kg m/s at the throw). flight.cpp now rejects it (a payload is a
    // leaf); carrying the load (the reference: group masses) would pass this test too.
    Scenario sc;
    sc.bodies = {body("A", 50, 2.2, 1.0, circular(0)), body("B", 20, 2.2, 1.0, circular(100, 0, 10)),
                 payload("Q", 5, 1)};
    add_events(sc, {catch_event(1, 0, 300), throw_event(0, 1, 900, Vec3(0.1, -0.05, 0.02))}); // any distance
    sc.t_end = 1500;
    FlightResult r;
    try {
        r = fly(model(), sc.bodies, sc.events, sc.t0, sc.t_end);
    } catch (const std::invalid_argument& e) {
        std::printf("a holder caught and thrown: rejected (%s)\n", e.what());
        return;
    }
    for (const EventRecord& e : r.events) {
        const V3L before = momentum(sc.bodies, e.before), after = momentum(sc.bodies, e.after);
        std::printf("a holder caught and thrown: event at t = %g: momentum changes by %.3g kg m/s\n", e.event.t,
                    static_cast<double>((after - before).norm()));
        EXPECT_LT(static_cast<double>((after - before).norm() / before.norm()), 1e-12) << "t = " << e.event.t;
    }
    Ref rf;
    const Worst w = compare_flight(r, ref_run(rf, initial(sc), sc.events, sc.t_end));
    report("a holder caught and thrown", w);
}

// ---- required 3: a missed catch ----------------------------------------------------------------

TEST(flight, a_missed_catch_leaves_the_payload_flying_on_its_own) {
    const Case& c = case_missed();
    ASSERT_EQ(c.code.events.size(), 4u);
    const EventRecord &thrown = c.code.events[0], &missed = c.code.events[1], &late = c.code.events[2],
                      &last = c.code.events[3];
    EXPECT_TRUE(thrown.happened);
    // the catch: missed, by what was aimed
    EXPECT_EQ(missed.event.kind, EventKind::catch_payload);
    EXPECT_FALSE(missed.happened);
    EXPECT_LT((missed.miss - MISS_OFFSET).norm(), 1e-5);
    EXPECT_NEAR(missed.miss_norm, MISS_OFFSET.norm(), 1e-5);
    EXPECT_TRUE(missed.after.free(1));
    // nothing changed: the catcher's velocity (and everyone's state) is what it was
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(missed.after.x[k], missed.before.x[k]) << "body " << k;
    EXPECT_EQ(missed.after.aboard, missed.before.aboard);
    // B's later throw of P, which it does not hold: recorded, not happened, nothing changed
    EXPECT_EQ(late.event.kind, EventKind::throw_payload);
    EXPECT_FALSE(late.happened);
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(late.after.x[k], late.before.x[k]) << "body " << k;
    EXPECT_TRUE(late.after.free(1));
    // the default capture radius is infinite: A's catch merges P wherever it is
    EXPECT_TRUE(last.happened);
    EXPECT_GT(last.miss_norm, 10.0);
    // P flew on by itself from the throw: the reference flying it alone
    Ref rf;
    Y6 p;
    const Inertial x_thrown = thrown.after.x[1];
    for (std::size_t i = 0; i < 6; ++i) p[i] = x_thrown[static_cast<Eigen::Index>(i)];
    Worst alone;
    double t = thrown.event.t;
    for (const EventRecord* e : {&missed, &late, &last}) {
        fly_body(rf, p, 0, t, e->event.t);
        t = e->event.t;
        alone.add(e->before.x[1], p);
    }
    EXPECT_LT(alone.pos, POS_TOL);
    EXPECT_LT(alone.vel, VEL_TOL);
    report("missed catch: P alone after its throw", alone);
    check_case(c, false);
}

// ---- required 4: samples -----------------------------------------------------------------------

TEST(flight, trajectory_and_along_track_samples_between_the_events) {
    const Case& c = case3();
    const Scenario& sc = c.sc;
    TrajectoryRecorder traj(sc.t0, sc.t_end, 97.0, 3, {{1, 2}, {0, 2}});
    std::vector<double> along_times;
    for (double t = 7.0; t < sc.t_end; t += 131.0) along_times.push_back(t);
    AlongTrackRecorder along(0, 2, along_times);
    const FlightResult r = fly(c.m, sc.bodies, sc.events, sc.t0, sc.t_end, {&traj, &along});
    // the observers do not change the steps
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(r.end.x[k], c.code.end.x[k]);

    auto is_event_time = [&](double t) {
        return std::any_of(sc.events.begin(), sc.events.end(), [t](const FlightEvent& e) { return e.t == t; });
    };
    // the reference stopped at the grid times and the along-track times
    std::vector<double> grid;
    for (const TrajectoryRecorder::Row& row : traj.rows()[0])
        if (!is_event_time(row.t)) grid.push_back(row.t);
    std::vector<double> times = grid;
    times.insert(times.end(), along_times.begin(), along_times.end());
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end()), times.end());
    Ref rf;
    const RRun ref = ref_run(rf, initial(sc), sc.events, sc.t_end, times);
    ASSERT_EQ(ref.samples.size(), times.size());
    auto at = [&](double t) -> const RState& {
        const auto i = static_cast<std::size_t>(std::lower_bound(times.begin(), times.end(), t) - times.begin());
        return ref.samples.at(i);
    };
    EXPECT_GE(grid.size(), 40u);
    // every body's rows at the grid times (not at the events)
    Worst rows;
    std::size_t compared = 0;
    for (std::size_t k = 0; k < 3; ++k)
        for (const TrajectoryRecorder::Row& row : traj.rows()[k]) {
            if (is_event_time(row.t)) continue;
            const RState& s = at(row.t);
            ASSERT_EQ(s.t, row.t);
            Worst one;
            one.add(row.state, s.b[k].x);
            EXPECT_LT(one.pos, POS_TOL) << "body " << k << " at t = " << row.t;
            EXPECT_LT(one.vel, VEL_TOL) << "body " << k << " at t = " << row.t;
            EXPECT_EQ(row.free, s.b[k].aboard < 0) << "body " << k << " at t = " << row.t;
            rows.merge(one);
            ++compared;
        }
    EXPECT_EQ(compared, 3 * grid.size());
    report("trajectory rows", rows);
    // the pairs' separations
    Worst pairs;
    for (const TrajectoryRecorder::PairRow& row : traj.relative_rows()) {
        if (is_event_time(row.t)) continue;
        const RState& s = at(row.t);
        Y6 sep;
        for (std::size_t i = 0; i < 6; ++i) sep[i] = s.b[row.a].x[i] - s.b[row.b].x[i];
        Worst one;
        one.add(row.separation, sep);
        EXPECT_LT(one.pos, POS_TOL) << row.a << " - " << row.b << " at t = " << row.t;
        EXPECT_LT(one.vel, VEL_TOL) << row.a << " - " << row.b << " at t = " << row.t;
        one.add(row.b_state, s.b[row.b].x);
        pairs.merge(one);
    }
    report("trajectory separations", pairs);
    // the along-track separation: B's radius times the signed angle from B to A about B's normal
    ASSERT_EQ(along.along().size(), along_times.size());
    double worst_along = 0;
    for (std::size_t i = 0; i < along_times.size(); ++i) {
        const RState& s = at(along_times[i]);
        const V3L ra = pos(s.b[0].x), rb = pos(s.b[2].x), n = rb.cross(vel(s.b[2].x)).normalized();
        const LD want = rb.norm() * std::atan2(rb.cross(ra).dot(n), rb.dot(ra));
        const double d = std::abs(static_cast<double>(LD(along.along()[i]) - want));
        EXPECT_LT(d, POS_TOL) << "t = " << along_times[i];
        worst_along = std::max(worst_along, d);
    }
    std::printf("along-track samples: worst %.3g m\n", worst_along);
}

TEST(flight, closest_approach_against_a_dense_scan) {
    // the missed catch's fly-by of P past B (4 m off), over [0, 2800] s
    const Case& c = case_missed();
    const Scenario& sc = c.sc;
    const double t1 = 2800;
    // the reference every second, then golden section about the least
    std::vector<double> scan;
    for (double t = sc.t0; t <= t1; t += 1.0) scan.push_back(t);
    Ref rf;
    const RRun dense = ref_run(rf, initial(sc), sc.events, t1, scan);
    ASSERT_EQ(dense.samples.size(), scan.size());
    auto dist = [](const RState& s) { return (pos(s.b[1].x) - pos(s.b[2].x)).norm(); };
    std::size_t best = 0;
    for (std::size_t i = 0; i < scan.size(); ++i)
        if (dist(dense.samples[i]) < dist(dense.samples[best])) best = i;
    ASSERT_GT(best, 0u);
    ASSERT_LT(best + 1, scan.size());
    const RState& from = dense.samples[best - 1];
    std::vector<FlightEvent> later;
    for (const FlightEvent& e : sc.events)
        if (e.t > from.t) later.push_back(e);
    auto d_at = [&](double t) { return static_cast<double>(dist(ref_run(rf, from, later, t).end)); };
    double a = scan[best - 1], b = scan[best + 1];
    const double g = (std::sqrt(5.0) - 1) / 2;
    double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = d_at(x1), f2 = d_at(x2);
    while (b - a > 1e-7) {
        if (f1 < f2) {
            b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = d_at(x1);
        } else {
            a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = d_at(x2);
        }
    }
    const double t_ref = 0.5 * (a + b), d_ref = d_at(t_ref);
    EXPECT_GT(d_ref, 1.0); // a miss, not a catch
    // the code's, sampled every 60 s and every 10 s (its cubic Hermite of the separation between
    // the samples: the difference at 60 s is mostly that interpolation's)
    for (double step : {60.0, 10.0}) {
        ClosestApproach ca(1, 2, sc.t0, t1, step);
        (void)fly(c.m, sc.bodies, sc.events, sc.t0, sc.t_end, {&ca});
        std::printf("closest approach, step %g s: code %.9f m at %.6f s, reference %.9f m at %.6f s: |dd| %.3g m, "
                    "|dt| %.3g s\n",
                    step, ca.distance(), ca.t(), d_ref, t_ref, std::abs(ca.distance() - d_ref), std::abs(ca.t() - t_ref));
        char buf[96];
        std::snprintf(buf, sizeof buf, "%.3e m, %.3e s", std::abs(ca.distance() - d_ref), std::abs(ca.t() - t_ref));
        RecordProperty("closest_approach_difference_step_" + std::to_string(static_cast<int>(step)), buf);
        EXPECT_NEAR(ca.distance(), d_ref, POS_TOL) << "step " << step;
        EXPECT_NEAR(ca.t(), t_ref, 1e-3) << "step " << step;
    }
}

// ---- required 5: bad input ---------------------------------------------------------------------

TEST(flight, bad_input_is_rejected) {
    const TruthModel m = model(1e-12);
    const std::vector<FlightBody> bodies = {body("A", 50, 2.2, 1.0, circular(0)), payload("P", 2, 0),
                                            body("B", 60, 2.2, 1.0, circular(250))};
    const Vec3 dv(0.1, 0, 0);
    auto rejects = [&](const std::vector<FlightBody>& b, const std::vector<FlightEvent>& ev, double t0 = 0,
                       double t1 = 1000) {
        EXPECT_THROW((void)fly(m, b, ev, t0, t1), std::invalid_argument);
    };
    // a valid flight to start from
    EXPECT_NO_THROW((void)fly(m, bodies, {throw_event(0, 1, 100, dv), catch_event(1, 2, 200, 1.0)}, 0, 300));
    // events out of order, or outside [t0, t_end]
    rejects(bodies, {throw_event(0, 1, 200, dv), catch_event(1, 2, 100, 1.0)});
    rejects(bodies, {throw_event(0, 1, -1, dv)});
    rejects(bodies, {throw_event(0, 1, 1001, dv)});
    rejects(bodies, {}, 100, 50);
    // a throw of a payload its thrower does not hold
    rejects(bodies, {throw_event(2, 1, 100, dv)});
    rejects(bodies, {throw_event(0, 2, 100, dv)});                              // B is free
    rejects(bodies, {throw_event(0, 1, 100, dv), throw_event(0, 1, 200, dv)}); // already thrown
    // a catch of a payload aboard someone
    rejects(bodies, {catch_event(1, 2, 100, 1.0)});
    // a non-positive (or non-finite) mass
    for (double mass : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
        for (std::size_t k = 0; k < 3; ++k) {
            std::vector<FlightBody> b = bodies;
            b[k].mass = mass;
            rejects(b, {throw_event(0, 1, 100, dv)});
        }
    }
    // an index out of range
    rejects(bodies, {throw_event(0, 3, 100, dv)});
    rejects(bodies, {throw_event(7, 1, 100, dv)});
    rejects(bodies, {throw_event(0, 1, 100, dv), catch_event(1, 3, 200, 1.0)});
    rejects(bodies, {throw_event(0, 1, 100, dv), catch_event(9, 2, 200, 1.0)});
    {
        std::vector<FlightBody> b = bodies;
        b[1].aboard = 3;
        rejects(b, {});
        b[1].aboard = -2;
        rejects(b, {});
    }
    // and the rest the header names: a free body's state not finite, a thrower or catcher aboard
    {
        std::vector<FlightBody> b = bodies;
        b[2].state[4] = std::numeric_limits<double>::infinity();
        rejects(b, {});
    }
    rejects(bodies, {throw_event(1, 0, 100, dv)});
    rejects(bodies, {throw_event(0, 1, 100, Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0))});
}
