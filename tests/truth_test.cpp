// The truth model against checks that share no code with it: Kepler's equation, conserved
// quantities, a finite-difference gradient of the J2 potential, the secular J2 rates of
// Curtis' example, the CW limit, and an integration of its own for the re-targeted plan.

#include "massx/truth.hpp"

#include "test_util.hpp"

#include <boost/numeric/odeint.hpp>
#include <gtest/gtest.h>

#include <array>
#include <cmath>

// GCC 12 warns, falsely, that odeint's RKF78 temporaries "may be used uninitialized".
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

using namespace massx;

namespace {

constexpr double MU = 3.986004418e14, RE = 6378136.3, J2 = 1.0826266835e-3;

TruthModel model(bool j2, double rtol = 1e-12) {
    TruthModel m;
    m.reference.radius = 6906385.3;
    m.reference.inclination = 51.6 * pi / 180;
    m.reference.raan = 0.3;
    m.reference.arg_latitude = 1.1;
    m.j2 = j2;
    m.rtol = rtol;
    return m;
}

/// Cannonball drag with c_d = 2.2 on 0.04 m² satellites and a 0.01 m² payload (docs/truth.md's
/// case: the differential drag is the payload's).
DragModel payload_drag() {
    DragModel d;
    d.thrower = d.catcher = {2.2, 0.04};
    d.payload = {2.2, 0.01};
    return d;
}

/// The J2 potential (negative of the potential energy per unit mass), as in Vallado eq. 8-...:
/// U = μ/r · [1 − J2 (R/r)² (3 sin²φ − 1)/2].
double potential(const Vec3& r, bool j2) {
    const double rn = r.norm(), s = r[2] / rn;
    return MU / rn * (1.0 - (j2 ? J2 * (RE / rn) * (RE / rn) * (3 * s * s - 1) / 2 : 0.0));
}

/// Kepler's problem in closed form: position and velocity at time t of the orbit
/// (a, e, i, Ω, ω, mean anomaly M0 at t = 0), from Kepler's equation solved by Newton, in the
/// arithmetic of Real (double, or long double for the extended-precision check).
template <class Real = double>
Eigen::Matrix<Real, 6, 1> kepler_state(Real a, Real e, Real inc, Real raan, Real argp, Real m0, Real t) {
    using V = Eigen::Matrix<Real, 3, 1>;
    const Real n = std::sqrt(MU / (a * a * a));
    const Real M = m0 + n * t;
    Real E = M;
    for (int k = 0; k < 50; ++k) E -= (E - e * std::sin(E) - M) / (1 - e * std::cos(E));
    const Real b = a * std::sqrt(1 - e * e), d = 1 - e * std::cos(E);
    const Real x = a * (std::cos(E) - e), y = b * std::sin(E);
    const Real vx = -a * n * std::sin(E) / d, vy = b * n * std::cos(E) / d;
    const V P(std::cos(raan) * std::cos(argp) - std::sin(raan) * std::sin(argp) * std::cos(inc),
                 std::sin(raan) * std::cos(argp) + std::cos(raan) * std::sin(argp) * std::cos(inc),
                 std::sin(argp) * std::sin(inc));
    const V Q(-std::cos(raan) * std::sin(argp) - std::sin(raan) * std::cos(argp) * std::cos(inc),
                 -std::sin(raan) * std::sin(argp) + std::cos(raan) * std::cos(argp) * std::cos(inc),
                 std::cos(argp) * std::sin(inc));
    Eigen::Matrix<Real, 6, 1> s;
    s << x * P + y * Q, vx * P + vy * Q;
    return s;
}

/// Two-body + J2 acceleration, written out (Vallado eq. 8-30).
Vec3 j2_acceleration(const Vec3& r) {
    const double rn = r.norm(), z2 = r[2] * r[2] / (rn * rn);
    const double k = 1.5 * J2 * MU * RE * RE / std::pow(rn, 5);
    return Vec3(-MU * r / std::pow(rn, 3) -
                k * Vec3(r[0] * (1 - 5 * z2), r[1] * (1 - 5 * z2), r[2] * (3 - 5 * z2)));
}

} // namespace

TEST(truth, cw_to_inertial_round_trip) {
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    const TruthModel m = model(true);
    for (int k = 0; k < 500; ++k) {
        State s;
        for (int i = 0; i < 3; ++i) s[i] = 1000 * uni(rng), s[i + 3] = uni(rng);
        const double t = 1e4 * uni(rng);
        const State back = inertial_to_cw(m.reference, t, cw_to_inertial(m.reference, t, s));
        EXPECT_LT((back - s).head<3>().norm(), 1e-8);
        EXPECT_LT((back - s).tail<3>().norm(), 1e-11);
    }
    // the reference point itself: on its circle at its speed, the origin of CW
    const Inertial x0 = cw_to_inertial(m.reference, 500.0, State::Zero());
    EXPECT_NEAR(x0.head<3>().norm(), m.reference.radius, 1e-6);
    EXPECT_NEAR(x0.tail<3>().norm(), std::sqrt(MU / m.reference.radius), 1e-9);
    EXPECT_NEAR(x0.head<3>().dot(x0.tail<3>()), 0.0, 1e-3);
}

TEST(truth, two_body_against_keplers_equation) {
    const double a = 7.2e6, e = 0.05, inc = 0.9, raan = 0.4, argp = 1.3;
    const double T = 2 * pi * std::sqrt(a * a * a / MU);
    const Inertial x0 = kepler_state(a, e, inc, raan, argp, 0.2, 0.0);
    const Inertial want = kepler_state(a, e, inc, raan, argp, 0.2, 10 * T);
    // the error after 10 revolutions falls with the tolerance (rtol 1e-12: 4.4e-3 m, 1e-13:
    // 3.6e-4, 1e-14: 3.2e-5, 3e-15: 7.2e-6, 1e-15: 1.9e-6) and stops at 1.5e-6 m (3e-16): the
    // rounding floor of double-precision positions of 7e6 m (ulp 1e-9 m) and velocities over the
    // steps, which the along-track error integrates. The 1e-6 m that issue 12 asks is below it.
    // Exact time steps (t + h representable) do not help in double: 2.1e-6 m at 1e-15 (a
    // scratch program). Long double states (TruthModel::extended) do: the next test.
    TruthModel fine = model(false, 1e-15);
    const double err_fine = (fly(fine, {x0}, 0.0, 10 * T)[0].head<3>() - want.head<3>()).norm();
    EXPECT_LT(err_fine, 5e-6) << err_fine;
    // at the default 1e-12 the absolute position drifts by millimetres, but differences of
    // nearby bodies flown together (what the truth model reports) are far better: see below
    const TruthModel m = model(false);
    const double err = (fly(m, {x0}, 0.0, 10 * T)[0].head<3>() - want.head<3>()).norm();
    EXPECT_LT(err, 1e-2) << err;
    // two bodies 100 m apart, flown together: their separation against Kepler's
    const Inertial y0 = kepler_state(a, e + 1e-5, inc, raan, argp, 0.2 + 1e-5, 0.0);
    const Inertial ywant = kepler_state(a, e + 1e-5, inc, raan, argp, 0.2 + 1e-5, 10 * T);
    const auto both = fly(m, {x0, y0}, 0.0, 10 * T);
    const Vec3 sep = both[1].head<3>() - both[0].head<3>(), sep_want = ywant.head<3>() - want.head<3>();
    EXPECT_LT((sep - sep_want).norm(), 1e-4) << (sep - sep_want).norm() << " of " << sep_want.norm();
}

TEST(truth, extended_precision_is_within_a_micrometre_of_keplers_equation_after_10_revolutions) {
    // issue 12's 1e-6 m after 10 revolutions, which double precision cannot reach (above). The
    // expected position is Kepler's equation solved in long double (it differs from the double
    // solution by 1.6e-8 m here). Measured error, two-body, fly of one body over 10 T
    // (x86-64, long double = 80-bit x87):
    //   rtol     double     extended
    //   1e-12    4.4e-3     4.4e-3
    //   1e-14    3.2e-5     3.0e-5
    //   1e-15    1.9e-6     2.6e-6
    //   3e-16    1.5e-6     7.9e-7
    //   1e-16    4.5e-6     3.2e-7
    //   3e-17    1.6e-6     1.6e-7
    //   1e-17    4.0e-6     1.2e-7
    // Double stops at ~1.5e-6 m whatever the tolerance; extended goes on falling with it. Its
    // floor of ~1e-7 m is the start itself: x0 rounded to double (3e-10 m, 9e-13 m/s) is a
    // slightly different orbit (a scratch RKF78 in long double gives the same 3.2e-7 m at 1e-16
    // from this x0, and 2.2e-7 / 2.1e-8 m at 1e-16 / 1e-17 from the unrounded long double one;
    // with a double time instead of long double, 2e-8 … 1.1e-6 m, scattered).
    const double a = 7.2e6, e = 0.05, inc = 0.9, raan = 0.4, argp = 1.3;
    const double T = 2 * pi * std::sqrt(a * a * a / MU);
    const Inertial x0 = kepler_state(a, e, inc, raan, argp, 0.2, 0.0);
    using L = long double;
    const Eigen::Matrix<L, 3, 1> want = kepler_state<L>(a, e, inc, raan, argp, 0.2, 10 * T).head<3>();
    auto error = [&](bool extended, double rtol) {
        TruthModel m = model(false, rtol);
        m.extended = extended;
        const Inertial x1 = fly(m, {x0}, 0.0, 10 * T)[0];
        return static_cast<double>((x1.head<3>().cast<L>() - want).norm());
    };
    const double extended = error(true, 1e-16);
    EXPECT_LT(extended, 1e-6) << extended;
    // the 1e-6 m decides: double at the same tolerance does not meet it
    const double plain = error(false, 1e-16);
    EXPECT_GT(plain, 1e-6) << plain;
}

TEST(truth, j2_conserves_energy_and_polar_angular_momentum) {
    const TruthModel m = model(true);
    const Inertial x0 = cw_to_inertial(m.reference, 0.0, (State() << 100, 50, -30, 0.1, -0.05, 0.02).finished());
    const double T = period(m.reference.omega());
    auto energy = [](const Inertial& x) { return 0.5 * x.tail<3>().squaredNorm() - potential(x.head<3>(), true); };
    auto hz = [](const Inertial& x) { return x[0] * x[4] - x[1] * x[3]; };
    const auto x1 = fly(m, {x0}, 0.0, 10 * T);
    EXPECT_LT(std::abs(energy(x1[0]) / energy(x0) - 1), 1e-10);
    EXPECT_LT(std::abs(hz(x1[0]) / hz(x0) - 1), 1e-10);
}

TEST(truth, j2_acceleration_is_the_gradient_of_its_potential) {
    std::mt19937 rng(test::seed + 1);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    const TruthModel m = model(true);
    for (int k = 0; k < 200; ++k) {
        const Vec3 r = Vec3(uni(rng), uni(rng), uni(rng)).normalized() * (6.7e6 + 3e6 * std::abs(uni(rng)));
        Vec3 grad;
        for (int i = 0; i < 3; ++i) {
            const double h = 10.0;
            Vec3 d = Vec3::Zero();
            d[i] = h;
            // 4th-order central difference of U
            grad[i] = (-potential(r + 2 * d, true) + 8 * potential(r + d, true) - 8 * potential(r - d, true) +
                       potential(r - 2 * d, true)) / (12 * h);
        }
        EXPECT_LT((gravity(m, r) - grad).norm() / grad.norm(), 1e-9);
    }
}

TEST(truth, secular_j2_rates_of_curtis_example) {
    // Curtis, Orbital Mechanics for Engineering Students, the J2 example: perigee 300 km,
    // apogee 3062 km altitude, i = 28°: dΩ/dt = −0.172 °/h, dω/dt = +0.282 °/h.
    TruthModel m = model(true);
    const double rp = 6378e3 + 300e3, ra = 6378e3 + 3062e3, a = 0.5 * (rp + ra), e = (ra - rp) / (ra + rp);
    const Inertial x0 = kepler_state(a, e, 28 * pi / 180, 0.0, 0.5, 0.0, 0.0);
    auto elements = [](const Inertial& x) {
        const Vec3 r = x.head<3>(), v = x.tail<3>(), h = r.cross(v);
        const Vec3 n = Vec3(0, 0, 1).cross(h);
        const Vec3 ev = v.cross(h) / MU - r.normalized();
        const double raan = std::atan2(n[1], n[0]);
        double argp = std::acos(n.normalized().dot(ev.normalized()));
        if (ev[2] < 0) argp = 2 * pi - argp;
        return std::pair{raan, argp};
    };
    // sample 48 h hourly, unwrap and fit a line
    std::vector<double> ts, raans, argps;
    Inertial x = x0;
    for (int k = 0; k <= 48; ++k) {
        if (k > 0) x = fly(m, {x}, (k - 1) * 3600.0, k * 3600.0)[0];
        const auto [O, w] = elements(x);
        ts.push_back(k);
        raans.push_back(O);
        argps.push_back(w);
    }
    auto slope = [&](std::vector<double> y) {
        for (std::size_t i = 1; i < y.size(); ++i)
            while (y[i] - y[i - 1] > pi) y[i] -= 2 * pi;
        for (std::size_t i = 1; i < y.size(); ++i)
            while (y[i] - y[i - 1] < -pi) y[i] += 2 * pi;
        double st = 0, sy = 0, stt = 0, sty = 0;
        const double n = static_cast<double>(y.size());
        for (std::size_t i = 0; i < y.size(); ++i) st += ts[i], sy += y[i], stt += ts[i] * ts[i], sty += ts[i] * y[i];
        return (n * sty - st * sy) / (n * stt - st * st) * 180 / pi;
    };
    EXPECT_NEAR(slope(raans), -0.172, 0.002);
    EXPECT_NEAR(slope(argps), 0.282, 0.003);
}

TEST(truth, the_cw_limit_miss_falls_as_the_square_of_the_size) {
    // two-body: the CW plan's miss is the nonlinear remainder, O(ρ²/r)
    const TruthModel m = model(false);
    ExchangeProblem p = test::paper21();
    p.omega = m.reference.omega();
    double prev = 0.0;
    for (const double s : {1.0, 0.5, 0.25, 0.125}) {
        ExchangeProblem q = p;
        q.thrower.state *= s;
        const ExchangeResult ex = exchange(q, 0.0, 5000.0);
        ASSERT_TRUE(ex.ok());
        const double miss = fly_plan(m, q, 0.0, 5000.0, ex.thrown.dv, 0).miss_norm;
        if (prev > 0) {
            EXPECT_NEAR(prev / miss, 4.0, 0.1) << "s = " << s;
        }
        prev = miss;
    }
}

TEST(truth, retargeted_plan_hits_and_stops_the_drift_in_an_integration_of_its_own) {
    const TruthModel m = model(true);
    ExchangeProblem p = test::paper21();
    p.omega = m.reference.omega();
    const ExchangeResult ex = exchange(p, 0.0, 8070.0);
    ASSERT_TRUE(ex.ok());
    const TruthFlight cw_plan = fly_plan(m, p, 0.0, 8070.0, ex.thrown.dv, 10);
    EXPECT_GT(cw_plan.miss_norm, 1.0); // the CW plan misses the 1 m capture radius in truth
    const Retarget r = retarget(m, p, 0.0, 8070.0, ex.thrown.dv, 10);
    ASSERT_TRUE(r.ok()) << r.reason;
    EXPECT_LT(r.miss_norm, retarget_miss_tol);
    EXPECT_LT(std::abs(r.drift_per_rev), retarget_drift_tol);
    // own integration: own map from CW, own J2, own RKF78 at 1e-13
    using Y = std::array<double, 18>;
    const double w = m.reference.omega(), R = m.reference.radius;
    const double ci = std::cos(m.reference.inclination), si = std::sin(m.reference.inclination);
    const Vec3 P(std::cos(m.reference.raan), std::sin(m.reference.raan), 0);
    const Vec3 Q(-std::sin(m.reference.raan) * ci, std::cos(m.reference.raan) * ci, si), N = P.cross(Q);
    auto axes = [&](double t) {
        const double u = m.reference.arg_latitude + w * t;
        return std::array<Vec3, 3>{std::cos(u) * P + std::sin(u) * Q, -std::sin(u) * P + std::cos(u) * Q, N};
    };
    auto to_in = [&](const State& s, double t) {
        const auto e = axes(t);
        const Vec3 rho = s[2] * e[0] + s[0] * e[1] + s[1] * e[2];
        Inertial x;
        x << R * e[0] + rho, R * w * e[1] + s[5] * e[0] + s[3] * e[1] + s[4] * e[2] + w * N.cross(rho);
        return x;
    };
    const auto acc = j2_acceleration;
    auto rhs = [&](const Y& y, Y& d, double) {
        for (int b = 0; b < 3; ++b) {
            const Vec3 a = acc(Vec3(y[6 * b], y[6 * b + 1], y[6 * b + 2]));
            for (int i = 0; i < 3; ++i) d[6 * b + i] = y[6 * b + 3 + i], d[6 * b + 3 + i] = a[i];
        }
    };
    namespace odeint = boost::numeric::odeint;
    Y y{};
    const Inertial t0 = to_in(p.thrower.state, 0.0), c0 = to_in(p.catcher.state, 0.0);
    const auto e0 = axes(0.0);
    const Vec3 dv = r.dv[2] * e0[0] + r.dv[0] * e0[1] + r.dv[1] * e0[2];
    for (int i = 0; i < 6; ++i) y[i] = t0[i], y[6 + i] = c0[i], y[12 + i] = t0[i];
    for (int i = 0; i < 3; ++i) y[15 + i] += dv[i];
    odeint::integrate_adaptive(odeint::make_controlled(1e-13 * R, 1e-13, odeint::runge_kutta_fehlberg78<Y>()),
                               rhs, y, 0.0, r.t_m, 10.0);
    const Vec3 miss(y[12] - y[6], y[13] - y[7], y[14] - y[8]);
    EXPECT_LT(miss.norm(), 1e-3) << miss.transpose();
}

TEST(truth, extended_precision_flies_the_plan_as_double_does) {
    // every integration of a plan (the flight of flight.hpp: its miss, the drift after the
    // catch, truth_min_distance, the trajectory) in long double: the same answers as double
    // to the integration's error at rtol 1e-12 (measured: ≤ 3e-7 m; the step sequences differ),
    // far below the 1e-4 m and 1e-3 m/rev the re-targeting works to, J2 and drag included
    TruthModel m = model(true);
    m.drag = payload_drag();
    ExchangeProblem p = test::paper21();
    p.omega = m.reference.omega();
    const ExchangeResult ex = exchange(p, 0.0, 8070.0);
    ASSERT_TRUE(ex.ok());
    TruthModel x = m;
    x.extended = true;
    const TruthFlight a = fly_plan(m, p, 0.0, 8070.0, ex.thrown.dv, 3), b = fly_plan(x, p, 0.0, 8070.0, ex.thrown.dv, 3);
    EXPECT_GT(a.miss_norm, 1.0); // a real miss, compared to its rounding
    EXPECT_LT((a.miss - b.miss).norm(), 1e-5) << (a.miss - b.miss).transpose();
    EXPECT_NEAR(a.drift_per_rev, b.drift_per_rev, 1e-5);
    ASSERT_EQ(a.sample_along.size(), b.sample_along.size());
    for (std::size_t k = 0; k < a.sample_along.size(); ++k) EXPECT_NEAR(a.sample_along[k], b.sample_along[k], 1e-5) << k;
    const Approach ca = truth_min_distance(m, p, 0.0, 8070.0, ex.thrown.dv, 2.0);
    const Approach cb = truth_min_distance(x, p, 0.0, 8070.0, ex.thrown.dv, 2.0);
    EXPECT_NEAR(ca.distance, cb.distance, 1e-5);
    EXPECT_NEAR(ca.t, cb.t, 1e-3);
    TruthOutputs want;
    want.trajectory_step = 60.0;
    want.trajectory_end = 8070.0 + period(m.reference.omega());
    const auto ta = trajectory_samples(fly_plan(m, p, TruthPlan{0.0, 8070.0, ex.thrown.dv}, want).trajectory);
    const auto tb = trajectory_samples(fly_plan(x, p, TruthPlan{0.0, 8070.0, ex.thrown.dv}, want).trajectory);
    ASSERT_EQ(ta.size(), tb.size());
    for (std::size_t k = 0; k < ta.size(); ++k) {
        ASSERT_EQ(ta[k].t, tb[k].t);
        EXPECT_LT((ta[k].state - tb[k].state).head<3>().norm(), 1e-4) << k;
    }
}

TEST(truth, drift_samples_match_an_integration_stopped_at_each_sample) {
    // fly_plan samples the along-track separation between its free steps (quintic Hermite of
    // the separation, flight.hpp);
    // here the thrower and catcher after the catch are flown by an integrator of our own that
    // stops at every sample time, and the separation is computed from its own formula
    const TruthModel m = model(true);
    ExchangeProblem p = test::paper21();
    p.omega = m.reference.omega();
    const ExchangeResult ex = exchange(p, 0.0, 8070.0);
    ASSERT_TRUE(ex.ok());
    const TruthFlight f = fly_plan(m, p, 0.0, 8070.0, ex.thrown.dv, 3);
    ASSERT_EQ(f.sample_t.size(), 121U);
    using Y = std::array<double, 12>;
    Y y{};
    for (int i = 0; i < 6; ++i) y[i] = f.thrower_after[i], y[6 + i] = f.catcher_after[i];
    auto rhs = [](const Y& s, Y& d, double) {
        for (int b = 0; b < 2; ++b) {
            const Vec3 a = j2_acceleration(Vec3(s[6 * b], s[6 * b + 1], s[6 * b + 2]));
            for (int i = 0; i < 3; ++i) d[6 * b + i] = s[6 * b + 3 + i], d[6 * b + 3 + i] = a[i];
        }
    };
    std::vector<double> along;
    namespace odeint = boost::numeric::odeint;
    const double R = m.reference.radius;
    odeint::integrate_times(odeint::make_controlled(1e-13 * R, 1e-13, odeint::runge_kutta_fehlberg78<Y>()), rhs, y,
                            f.sample_t.begin(), f.sample_t.end(), 10.0, [&](const Y& s, double) {
                                const Vec3 rt(s[0], s[1], s[2]), rc(s[6], s[7], s[8]), vc(s[9], s[10], s[11]);
                                // the angle from the catcher to the thrower in the catcher's orbit
                                // plane, by its sine and cosine
                                const Vec3 ur = rc.normalized(), un = rc.cross(vc).normalized();
                                const Vec3 ut = un.cross(ur);
                                along.push_back(rc.norm() * std::atan2(rt.dot(ut), rt.dot(ur)));
                            });
    ASSERT_EQ(along.size(), f.sample_along.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < along.size(); ++k) worst = std::max(worst, std::abs(along[k] - f.sample_along[k]));
    EXPECT_LT(worst, 1e-5) << worst;
}

TEST(truth, closest_approach_matches_a_dense_integration_of_our_own) {
    // truth_min_distance against the test's own RKF78 (1e-13) flying thrower, catcher and
    // payload from the throw, merging payload and catcher at t_m by momentum, and sampling the
    // thrower–catcher distance 4000 times per revolution; each sampled minimum refined by the
    // vertex of the parabola through it and its neighbours (error of order the third derivative
    // times dt^3, far below 1e-6 m)
    for (const bool j2 : {true, false}) {
        const TruthModel m = model(j2);
        ExchangeProblem p = test::paper21();
        p.omega = m.reference.omega();
        const double T = period(p.omega), t_e = 0.0, t_m = 8070.0, revs = 3.0;
        const ExchangeResult ex = exchange(p, t_e, t_m);
        ASSERT_TRUE(ex.ok());
        const Approach got = truth_min_distance(m, p, t_e, t_m, ex.thrown.dv, revs);
        const TruthFlight f = fly_plan(m, p, t_e, t_m, ex.thrown.dv, 0);
        using Y = std::array<double, 18>;
        Y y{};
        const Inertial thr0 = cw_to_inertial(m.reference, t_e, p.thrower.state);
        const Inertial cat0 = cw_to_inertial(m.reference, t_e, p.catcher.state);
        Inertial thr = thr0;
        thr.tail<3>() -= p.payload_mass / p.thrower.mass * (f.payload_release.tail<3>() - thr0.tail<3>());
        for (int i = 0; i < 6; ++i) y[i] = thr[i], y[6 + i] = cat0[i], y[12 + i] = f.payload_release[i];
        auto rhs = [j2](const Y& s, Y& d, double) {
            for (int b = 0; b < 3; ++b) {
                const Vec3 r(s[6 * b], s[6 * b + 1], s[6 * b + 2]);
                const Vec3 a = j2 ? j2_acceleration(r) : Vec3(-MU * r / std::pow(r.norm(), 3));
                for (int i = 0; i < 3; ++i) d[6 * b + i] = s[6 * b + 3 + i], d[6 * b + 3 + i] = a[i];
            }
        };
        namespace odeint = boost::numeric::odeint;
        const double R = m.reference.radius;
        std::vector<double> ds;
        auto run = [&](double t0, double t1) {
            const int n = static_cast<int>(std::ceil(4000 * (t1 - t0) / T));
            std::vector<double> times;
            for (int k = 0; k <= n; ++k) times.push_back(t0 + (t1 - t0) * k / n);
            odeint::integrate_times(odeint::make_controlled(1e-13 * R, 1e-13, odeint::runge_kutta_fehlberg78<Y>()),
                                    rhs, y, times.begin(), times.end(), 1.0, [&](const Y& s, double) {
                                        ds.push_back(std::hypot(s[0] - s[6], s[1] - s[7], s[2] - s[8]));
                                    });
        };
        run(t_e, t_m);
        const double mc = p.catcher.mass, mp = p.payload_mass;
        for (int i = 9; i < 12; ++i) y[i] = (mc * y[i] + mp * y[i + 6]) / (mc + mp); // the catch
        run(t_m, t_m + revs * T);
        double want = std::min(ds.front(), ds.back());
        for (std::size_t k = 1; k + 1 < ds.size(); ++k) {
            if (!(ds[k] <= ds[k - 1] && ds[k] <= ds[k + 1])) continue;
            const double den = ds[k + 1] - 2 * ds[k] + ds[k - 1], slope = ds[k + 1] - ds[k - 1];
            want = std::min(want, den > 0 ? ds[k] - slope * slope / (8 * den) : ds[k]);
        }
        EXPECT_NEAR(got.distance, want, 1e-6) << (j2 ? "j2" : "two-body") << " at t = " << got.t;
        EXPECT_GE(got.t, t_e);
        EXPECT_LE(got.t, t_m + revs * T);
    }
    // the horizon is checked
    EXPECT_THROW((void)truth_min_distance(model(true), test::paper21(), 0.0, 8070.0, Vec3::Zero(), 0.0),
                 std::invalid_argument);
}

TEST(truth, drag_decays_a_circular_orbit_at_the_textbook_rate) {
    // a circular polar orbit at 400 km: per revolution Δa = −2π ρ (c_d A/m) a² (the atmosphere's
    // rotation is across a polar orbit's velocity and changes |v_r| by 0.2%)
    TruthModel m = model(false);
    m.drag = DragModel{};
    const double a = RE + 400e3, bc = 2.2 * 1.0 / 100.0;
    Inertial x0;
    x0 << a, 0, 0, 0, 0, std::sqrt(MU / a);
    const double T = 2 * pi * std::sqrt(a * a * a / MU);
    const Inertial x1 = fly(m, {x0}, 0.0, T, {bc})[0];
    auto sma = [](const Inertial& x) { return 1.0 / (2.0 / x.head<3>().norm() - x.tail<3>().squaredNorm() / MU); };
    const double rho = 3.725e-12; // Vallado table 8-4 at 400 km
    const double want = -2 * pi * rho * bc * a * a;
    EXPECT_NEAR((sma(x1) - sma(x0)) / want, 1.0, 0.01) << sma(x1) - sma(x0) << " vs " << want;
    EXPECT_DOUBLE_EQ(atmosphere_density(400e3), rho);
    EXPECT_NEAR(atmosphere_density(450e3 - 1e-6), 3.725e-12 * std::exp(-50 / 58.515), 1e-18);
    // no drag without a ballistic coefficient
    EXPECT_EQ(fly(m, {x0}, 0.0, T, {0.0})[0], fly(model(false), {x0}, 0.0, T)[0]);
}

namespace {
/// −slope per revolution of a least-squares constant + line + two harmonics over the samples
/// in [t0, t1] (the test's own fit: the drift a window measures, that of its middle when the
/// drift changes linearly).
double window_drift(const std::vector<double>& t, const std::vector<double>& y, double t0, double t1, double T) {
    std::vector<std::array<double, 6>> rows;
    std::vector<double> ys;
    for (std::size_t k = 0; k < t.size(); ++k)
        if (t[k] >= t0 - 1e-9 && t[k] <= t1 + 1e-9) {
            const double tau = (t[k] - t0) / T, u = 2 * pi * tau;
            rows.push_back({1.0, tau, std::cos(u), std::sin(u), std::cos(2 * u), std::sin(2 * u)});
            ys.push_back(y[k]);
        }
    Eigen::MatrixXd X(static_cast<Eigen::Index>(rows.size()), 6);
    Eigen::VectorXd v(static_cast<Eigen::Index>(rows.size()));
    for (std::size_t k = 0; k < rows.size(); ++k) {
        for (int c = 0; c < 6; ++c) X(static_cast<Eigen::Index>(k), c) = rows[k][static_cast<std::size_t>(c)];
        v[static_cast<Eigen::Index>(k)] = ys[k];
    }
    return -(X.transpose() * X).ldlt().solve(X.transpose() * v)[1];
}
} // namespace

TEST(truth, drift_rate_is_a_parabola_exactly_and_the_drift_change_of_a_real_flight) {
    // a synthetic separation a + b τ + c τ² + harmonics: the rate is −2c per revolution exactly
    const double T = 5600.0;
    std::vector<double> t, y;
    for (int k = 0; k <= 400; ++k) {
        const double tau = k / 40.0, u = 2 * pi * tau;
        t.push_back(100.0 + tau * T);
        y.push_back(3.0 - 1.5 * tau + 0.02 * tau * tau + 40 * std::cos(u) - 7 * std::sin(u) + 2 * std::sin(2 * u));
    }
    EXPECT_NEAR(drift_rate_per_day(t, y, 100.0, T), -0.04 * 86400.0 / T, 1e-9);
    EXPECT_THROW((void)drift_rate_per_day({1, 2, 3}, {1, 2, 3}, 0.0, T), std::invalid_argument);
    // the retargeted 2.1 plan, with and without drag: the rate fitted over 10 revolutions
    // against the change of the drift between revolutions 0-10 and 30-40 of a 40-revolution
    // flight (middles 30 T apart), each window's drift by the test's own fit
    for (const bool drag : {false, true}) {
        TruthModel m = model(true);
        if (drag) m.drag = payload_drag();
        ExchangeProblem p = test::paper21();
        p.omega = m.reference.omega();
        const Retarget rt = retarget(m, p, 0.0, 8070.0, exchange(p, 0.0, 8070.0).thrown.dv, 10);
        ASSERT_TRUE(rt.ok()) << rt.reason;
        const double Tm = period(m.reference.omega());
        const TruthFlight f = fly_plan(m, p, rt.t_e, rt.t_m, rt.dv, 10), g = fly_plan(m, p, rt.t_e, rt.t_m, rt.dv, 40);
        const double d1 = window_drift(g.sample_t, g.sample_along, rt.t_m, rt.t_m + 10 * Tm, Tm);
        const double d2 = window_drift(g.sample_t, g.sample_along, rt.t_m + 30 * Tm, rt.t_m + 40 * Tm, Tm);
        const double finite = (d2 - d1) / (30 * Tm) * 86400.0;
        EXPECT_NEAR(f.drift_rate_per_day, finite, 0.05 * std::abs(finite) + 0.02)
            << (drag ? "drag" : "J2") << ": " << f.drift_rate_per_day << " vs " << finite;
        if (drag) EXPECT_LT(f.drift_rate_per_day, -1.0); // the payload's drag: a real change
    }
}
