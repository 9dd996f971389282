#include "massx/truth.hpp"

#include "massx/roots.hpp"

#include <boost/numeric/odeint.hpp>
#include <fmt/format.h>

#include <Eigen/QR>

#include <array>
#include <cmath>
#include <iterator>
#include <stdexcept>

namespace massx {

namespace odeint = boost::numeric::odeint;

double ReferenceOrbit::omega() const { return std::sqrt(mu / (radius * radius * radius)); }

namespace {

Vec3 e_normal(const ReferenceOrbit& ref) {
    const double si = std::sin(ref.inclination), ci = std::cos(ref.inclination);
    return {std::sin(ref.raan) * si, -std::cos(ref.raan) * si, ci};
}

} // namespace

Mat3 reference_axes(const ReferenceOrbit& ref, double t) {
    const double cO = std::cos(ref.raan), sO = std::sin(ref.raan);
    const double ci = std::cos(ref.inclination), si = std::sin(ref.inclination);
    const Vec3 P(cO, sO, 0.0), Q(-sO * ci, cO * ci, si);
    const double u = ref.arg_latitude + ref.omega() * (t - ref.epoch);
    Mat3 e;
    e.col(0) = std::cos(u) * P + std::sin(u) * Q; // radial
    e.col(1) = -std::sin(u) * P + std::cos(u) * Q; // along-track
    e.col(2) = e_normal(ref);
    return e;
}

Inertial reference_state(const ReferenceOrbit& ref, double t) {
    const Mat3 e = reference_axes(ref, t);
    Inertial x;
    x << ref.radius * e.col(0), ref.radius * ref.omega() * e.col(1);
    return x;
}

Inertial cw_to_inertial(const ReferenceOrbit& ref, double t, const State& cw) {
    const Mat3 e = reference_axes(ref, t);
    const Vec3 rho = cw[2] * e.col(0) + cw[0] * e.col(1) + cw[1] * e.col(2);
    const Vec3 rho_dot = cw[5] * e.col(0) + cw[3] * e.col(1) + cw[4] * e.col(2);
    const Inertial r0 = reference_state(ref, t);
    Inertial x;
    x << r0.head<3>() + rho, r0.tail<3>() + rho_dot + ref.omega() * e.col(2).cross(rho);
    return x;
}

State inertial_to_cw(const ReferenceOrbit& ref, double t, const Inertial& x) {
    const Mat3 e = reference_axes(ref, t);
    const Inertial r0 = reference_state(ref, t);
    const Vec3 rho = x.head<3>() - r0.head<3>();
    const Vec3 w = x.tail<3>() - r0.tail<3>() - ref.omega() * e.col(2).cross(rho);
    State s;
    s << rho.dot(e.col(1)), rho.dot(e.col(2)), rho.dot(e.col(0)), w.dot(e.col(1)), w.dot(e.col(2)),
        w.dot(e.col(0));
    return s;
}

namespace {

template <class Real> using Vec3_ = Eigen::Matrix<Real, 3, 1>;

/// gravity() in the scalar of the integration's state (double or long double): the same
/// operations in the same order, so that the double instance is gravity() itself.
template <class Real> Vec3_<Real> gravity_in(const TruthModel& m, const Vec3_<Real>& r) {
    const double mu = m.reference.mu;
    const Real r2 = r.squaredNorm(), rn = std::sqrt(r2);
    Vec3_<Real> a = -mu / (r2 * rn) * r;
    if (m.j2) {
        // −∇ of the J2 potential U = −μ J2 R² (3 z² − r²) / (2 r⁵)
        const Real k = Real(-1.5) * m.j2_coefficient * mu * m.earth_radius * m.earth_radius / (r2 * r2 * rn);
        const Real q = 5.0 * r[2] * r[2] / r2;
        a += k * Vec3_<Real>(r[0] * (1.0 - q), r[1] * (1.0 - q), r[2] * (3.0 - q));
    }
    return a;
}

} // namespace

Vec3 gravity(const TruthModel& m, const Vec3& r) { return gravity_in<double>(m, r); }

double atmosphere_density(double altitude) {
    const double h = altitude;
    // h0 [km], rho0 [kg/m^3], H [km]: Vallado, table 8-4
    static constexpr double table[][3] = {
        {0, 1.225, 7.249},        {25, 3.899e-2, 6.349},   {30, 1.774e-2, 6.682},
        {40, 3.972e-3, 7.554},    {50, 1.057e-3, 8.382},   {60, 3.206e-4, 7.714},
        {70, 8.770e-5, 6.549},    {80, 1.905e-5, 5.799},   {90, 3.396e-6, 5.382},
        {100, 5.297e-7, 5.877},   {110, 9.661e-8, 7.263},  {120, 2.438e-8, 9.473},
        {130, 8.484e-9, 12.636},  {140, 3.845e-9, 16.149}, {150, 2.070e-9, 22.523},
        {180, 5.464e-10, 29.740}, {200, 2.789e-10, 37.105}, {250, 7.248e-11, 45.546},
        {300, 2.418e-11, 53.628}, {350, 9.518e-12, 53.298}, {400, 3.725e-12, 58.515},
        {450, 1.585e-12, 60.828}, {500, 6.967e-13, 63.822}, {600, 1.454e-13, 71.835},
        {700, 3.614e-14, 88.667}, {800, 1.170e-14, 124.64}, {900, 5.245e-15, 181.05},
        {1000, 3.019e-15, 268.00}};
    const double km = h / 1000.0;
    if (!(km >= 0.0)) return table[0][1];
    std::size_t i = 0;
    while (i + 1 < std::size(table) && km >= table[i + 1][0]) ++i;
    return table[i][1] * std::exp(-(km - table[i][0]) / table[i][2]);
}

namespace {

/// drag_acceleration() at (r, v) in the scalar of the integration's state, for a model with
/// drag and bc != 0 (the density from the altitude in double: its rounding there is 1e-16 of
/// an acceleration that is itself below 1e-4 m/s²).
template <class Real>
Vec3_<Real> drag_in(const TruthModel& m, const Vec3_<Real>& r, const Vec3_<Real>& v, double bc) {
    const Vec3_<Real> vr = v - Real(m.drag->rotation_rate) * Vec3_<Real>(0, 0, 1).cross(r);
    const double rho = atmosphere_density(static_cast<double>(r.norm() - m.earth_radius));
    return -0.5 * rho * bc * vr.norm() * vr;
}

} // namespace

Vec3 drag_acceleration(const TruthModel& m, const Inertial& x, double bc) {
    if (!m.drag || bc == 0.0) return Vec3::Zero();
    return drag_in<double>(m, x.head<3>(), x.tail<3>(), bc);
}

namespace {

/// n bodies' states, 6 numbers each, in double or (TruthModel::extended) long double
template <class Real = double> using Y = std::vector<Real>;
/// the same in a fixed size, which lets odeint's algebra unroll (2x faster than a std::vector
/// for these small systems)
template <std::size_t N, class Real = double> using Fixed = std::array<Real, 6 * N>;

// GCC 12 warns, falsely, that odeint's RKF78 temporaries are or "may be used uninitialized"
// (scratch states, copied with the stepper before their first write).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

/// RKF78 on states S, with its coefficients, tolerances and time in the scalar of S (long
/// double states with a double time, which rounds t + h to 7e-12 s at t ~ 6e4 s, measured in a
/// scratch program: errors after 10 revolutions scattered between 2e-8 and 1.1e-6 m over rtol
/// 3e-16 … 1e-17 instead of falling with it).
template <class S>
using Rkf78 = odeint::runge_kutta_fehlberg78<S, typename S::value_type, S, typename S::value_type>;

template <class S = Y<>> auto stepper(const TruthModel& m) {
    using Real = typename S::value_type;
    const double abs_tol = m.rtol * m.reference.radius;
    return odeint::make_controlled(Real(abs_tol), Real(m.rtol), Rkf78<S>());
}

/// d/dt of n bodies (6 numbers each), in the scalar Real of the state.
template <class Real> struct Bodies {
    // odeint copies the system at every step: a fixed-size array, not a vector
    Bodies(const TruthModel* model, const std::vector<double>& bc) : m(model) {
        for (std::size_t k = 0; k < bc.size() && k < ballistic.size(); ++k) ballistic[k] = bc[k];
    }
    const TruthModel* m;
    std::array<double, 3> ballistic{}; ///< per body (at most three bodies fly together); 0: no drag
    template <class S> void operator()(const S& y, S& d, Real) const {
        for (std::size_t b = 0; b + 6 <= y.size(); b += 6) {
            const Vec3_<Real> r(y[b], y[b + 1], y[b + 2]);
            Vec3_<Real> a = gravity_in<Real>(*m, r);
            if (m->drag && b / 6 < ballistic.size() && ballistic[b / 6] != 0.0)
                a += drag_in<Real>(*m, r, Vec3_<Real>(y[b + 3], y[b + 4], y[b + 5]), ballistic[b / 6]);
            d[b] = y[b + 3];
            d[b + 1] = y[b + 4];
            d[b + 2] = y[b + 5];
            d[b + 3] = a[0];
            d[b + 4] = a[1];
            d[b + 5] = a[2];
        }
    }
};

void check_span(double t0, double t1, const char* who) {
    if (!std::isfinite(t0) || !std::isfinite(t1) || t1 < t0)
        throw std::invalid_argument(fmt::format("{}: needs finite times t0 <= t1, got {} and {}", who, t0, t1));
}

template <class Real = double> Y<Real> pack(const std::vector<Inertial>& bodies) {
    Y<Real> y;
    y.reserve(6 * bodies.size());
    for (const auto& b : bodies)
        for (int i = 0; i < 6; ++i) y.push_back(b[i]);
    return y;
}

template <std::size_t N, class Real = double> Fixed<N, Real> pack_fixed(const std::vector<Inertial>& bodies) {
    Fixed<N, Real> y{};
    for (std::size_t k = 0; k < N; ++k)
        for (std::size_t i = 0; i < 6; ++i) y[6 * k + i] = bodies[k][static_cast<Eigen::Index>(i)];
    return y;
}

template <class S> Inertial body(const S& y, std::size_t k) {
    Inertial x;
    for (int i = 0; i < 6; ++i) x[i] = static_cast<double>(y[6 * k + static_cast<std::size_t>(i)]);
    return x;
}

double first_step(const TruthModel& m, double span) {
    return std::min(span, period(m.reference.omega()) / 200.0);
}

/// fly() on states of scalar Real (the inputs and outputs in double, exactly representable).
template <class Real>
void fly_in(const TruthModel& m, std::vector<Inertial>& bodies, double t0, double t1,
            const std::vector<double>& ballistic) {
    auto run = [&](auto y) {
        (void)odeint::integrate_adaptive(stepper<decltype(y)>(m), Bodies<Real>{&m, ballistic}, y, Real(t0),
                                         Real(t1), Real(first_step(m, t1 - t0)));
        for (std::size_t k = 0; k < bodies.size(); ++k) bodies[k] = body(y, k);
    };
    switch (bodies.size()) {
    case 1: run(pack_fixed<1, Real>(bodies)); break;
    case 2: run(pack_fixed<2, Real>(bodies)); break;
    case 3: run(pack_fixed<3, Real>(bodies)); break;
    default: run(pack<Real>(bodies));
    }
}

} // namespace

std::vector<Inertial> fly(const TruthModel& m, std::vector<Inertial> bodies, double t0, double t1,
                          const std::vector<double>& ballistic) {
    check_span(t0, t1, "fly");
    if (ballistic.size() > 3) throw std::invalid_argument("fly: drag for at most three bodies");
    for (const auto& b : bodies)
        if (!b.allFinite()) throw std::invalid_argument("fly: a body's state is not finite");
    if (t1 == t0 || bodies.empty()) return bodies;
    if (m.extended) fly_in<long double>(m, bodies, t0, t1, ballistic);
    else fly_in<double>(m, bodies, t0, t1, ballistic);
    return bodies;
}

FlightWithStm fly_with_stm(const TruthModel& m, const Inertial& x0, double t0, double t1,
                           double ballistic) {
    check_span(t0, t1, "fly_with_stm");
    using S = std::array<double, 42>;
    S y{};
    for (int i = 0; i < 6; ++i) y[static_cast<std::size_t>(i)] = x0[i];
    for (int i = 0; i < 6; ++i) y[6 + static_cast<std::size_t>(7 * i)] = 1.0; // Φ(t0) = I
    auto rhs = [&m, ballistic](const S& s, S& d, double) {
        const Vec3 r(s[0], s[1], s[2]);
        Inertial xs;
        for (int i = 0; i < 6; ++i) xs[i] = s[static_cast<std::size_t>(i)];
        const Vec3 a = gravity(m, r) + drag_acceleration(m, xs, ballistic);
        // the gravity gradient ∂a/∂r by central differences (1 m at ~7e6 m: truncation ~1e-13
        // relative, rounding ~1e-9 relative of the gradient, ample for Newton)
        Mat3 G;
        constexpr double h = 1.0;
        for (int j = 0; j < 3; ++j) {
            Vec3 dr = Vec3::Zero();
            dr[j] = h;
            G.col(j) = (gravity(m, r + dr) - gravity(m, r - dr)) / (2.0 * h);
        }
        // drag: its dependence on r (density, rotation) and on v, by central differences
        Mat3 Gv = Mat3::Zero();
        if (m.drag && ballistic != 0.0) {
            for (int j = 0; j < 3; ++j) {
                Inertial p = xs, q = xs;
                p[j] += h;
                q[j] -= h;
                G.col(j) += (drag_acceleration(m, p, ballistic) - drag_acceleration(m, q, ballistic)) / (2.0 * h);
                const double hv = 1e-3; // m/s
                p = xs;
                q = xs;
                p[3 + j] += hv;
                q[3 + j] -= hv;
                Gv.col(j) = (drag_acceleration(m, p, ballistic) - drag_acceleration(m, q, ballistic)) / (2.0 * hv);
            }
        }
        for (int i = 0; i < 3; ++i) {
            d[static_cast<std::size_t>(i)] = s[static_cast<std::size_t>(i) + 3];
            d[static_cast<std::size_t>(i) + 3] = a[i];
        }
        // Φ' = [[0, I], [G, 0]] Φ, Φ stored row-major after the state
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j) {
                double v = 0.0;
                if (i < 3) {
                    v = s[6 + static_cast<std::size_t>(6 * (i + 3) + j)];
                } else {
                    for (int k = 0; k < 3; ++k)
                        v += G(i - 3, k) * s[6 + static_cast<std::size_t>(6 * k + j)] +
                             Gv(i - 3, k) * s[6 + static_cast<std::size_t>(6 * (k + 3) + j)];
                }
                d[6 + static_cast<std::size_t>(6 * i + j)] = v;
            }
    };
    if (t1 > t0) (void)odeint::integrate_adaptive(stepper<S>(m), rhs, y, t0, t1, first_step(m, t1 - t0));
    FlightWithStm out;
    for (int i = 0; i < 6; ++i) out.state[i] = y[static_cast<std::size_t>(i)];
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) out.stm(i, j) = y[6 + static_cast<std::size_t>(6 * i + j)];
    return out;
}

namespace {

/// The catcher-centred CW frame of a body (radial, along-track, normal) and its rate.
struct LocalFrame {
    Mat3 e;
    double rate;
};

LocalFrame local_frame(const Inertial& c) {
    const Vec3 r = c.head<3>(), v = c.tail<3>();
    const Vec3 h = r.cross(v);
    LocalFrame f;
    f.e.col(0) = r.normalized();
    f.e.col(2) = h.normalized();
    f.e.col(1) = f.e.col(2).cross(f.e.col(0));
    f.rate = h.norm() / r.squaredNorm();
    return f;
}

} // namespace

State relative_state(const Inertial& body, const Inertial& origin) {
    const LocalFrame lf = local_frame(origin);
    const Vec3 rho = body.head<3>() - origin.head<3>();
    const Vec3 w = body.tail<3>() - origin.tail<3>() - lf.rate * lf.e.col(2).cross(rho);
    State s;
    s << rho.dot(lf.e.col(1)), rho.dot(lf.e.col(2)), rho.dot(lf.e.col(0)), w.dot(lf.e.col(1)),
        w.dot(lf.e.col(2)), w.dot(lf.e.col(0));
    return s;
}

namespace {

double along_track(const Inertial& thrower, const Inertial& catcher) {
    const Vec3 rc = catcher.head<3>(), rt = thrower.head<3>();
    const Vec3 n = rc.cross(catcher.tail<3>()).normalized();
    return rc.norm() * std::atan2(rc.cross(rt).dot(n), rc.dot(rt));
}

} // namespace

namespace {

/// The grid t0, t0 + step, ..., t1 (t1 included).
std::vector<double> grid(double t0, double t1, double step) {
    std::vector<double> ts;
    const auto n = static_cast<std::size_t>(std::ceil((t1 - t0) / step));
    for (std::size_t k = 0; k < n; ++k) ts.push_back(t0 + step * static_cast<double>(k));
    ts.push_back(t1);
    return ts;
}

} // namespace

std::vector<TruthSample> truth_trajectory(const TruthModel& m, const ExchangeProblem& p, double t_e,
                                          double t_m, const Vec3& dv, int revs, double step) {
    if (!(step > 0.0) || !std::isfinite(step)) throw std::invalid_argument("truth_trajectory: step must be positive");
    const TruthFlight f = fly_plan(m, p, t_e, t_m, dv, 0);
    const double T = period(m.reference.omega());
    const double t_end = t_m + std::max(1, revs) * T;
    if ((t_end - p.epoch) / step > 2e6) throw std::invalid_argument("truth_trajectory: too many samples");
    std::vector<TruthSample> thrower, payload, catcher;
    auto phase = [&](const std::vector<Inertial>& bodies, double t0, double t1,
                     const std::vector<std::vector<TruthSample>*>& into,
                     const std::vector<const char*>& names, const std::vector<double>& bcs) {
        if (t1 <= t0) return;
        const auto ts = grid(t0, t1, step);
        auto integrate = [&](auto y, const auto& times) {
            using S = decltype(y);
            using Real = typename S::value_type;
            (void)odeint::integrate_times(stepper<S>(m), Bodies<Real>{&m, bcs}, y, times.begin(), times.end(),
                                          Real(step), [&](const S& s, Real t) {
                                              for (std::size_t k = 0; k < into.size(); ++k)
                                                  into[k]->push_back({static_cast<double>(t), names[k], body(s, k)});
                                          });
        };
        if (m.extended) integrate(pack<long double>(bodies), std::vector<long double>(ts.begin(), ts.end()));
        else integrate(pack(bodies), ts);
    };
    // the same ballistic coefficients as fly_plan
    auto bc = [&](auto member, double mass) {
        return m.drag ? ((*m.drag).*member).cd * ((*m.drag).*member).area / mass : 0.0;
    };
    const double mt = p.thrower.mass, mc = p.catcher.mass, mp = p.payload_mass;
    const ReferenceOrbit& ref = m.reference;
    const Inertial t0 = cw_to_inertial(ref, p.epoch, p.thrower.state), c0 = cw_to_inertial(ref, p.epoch, p.catcher.state);
    phase({t0, c0}, p.epoch, t_e, {&thrower, &catcher}, {"thrower", "catcher"},
          {bc(&DragModel::thrower, mt + mp), bc(&DragModel::catcher, mc)});
    const auto at_te = fly(m, {t0, c0}, p.epoch, t_e, {bc(&DragModel::thrower, mt + mp), bc(&DragModel::catcher, mc)});
    Inertial thr = at_te[0];
    const Mat3 ee = reference_axes(ref, t_e);
    const Vec3 dv_in = dv[2] * ee.col(0) + dv[0] * ee.col(1) + dv[1] * ee.col(2);
    thr.tail<3>() -= (mp / mt) * dv_in;
    phase({thr, at_te[1], f.payload_release}, t_e, t_m, {&thrower, &catcher, &payload},
          {"thrower", "catcher", "payload"},
          {bc(&DragModel::thrower, mt), bc(&DragModel::catcher, mc), bc(&DragModel::payload, mp)});
    phase({f.thrower_after, f.catcher_after}, t_m, t_end, {&thrower, &catcher}, {"thrower", "catcher"},
          {bc(&DragModel::thrower, mt), bc(&DragModel::catcher, mc + mp)});
    std::vector<TruthSample> out;
    for (auto* v : {&thrower, &payload, &catcher})
        for (const auto& smp : *v) {
            // at an event the next phase's first sample (after the throw or the catch) wins
            if (!out.empty() && out.back().body == smp.body && smp.t <= out.back().t) out.back() = smp;
            else out.push_back(smp);
        }
    return out;
}

namespace {

/// Both bodies flown together with free adaptive steps (at most T/40 long), and the along-track
/// separation at each of `times` (increasing, from the bodies' epoch) from a quintic Hermite
/// interpolation of the relative position and of the catcher's position between steps: the
/// position, velocity and acceleration at both ends of each step are known. The interpolation
/// error is at most |f⁽⁶⁾| h⁶ / 46080 (h the step): for the relative position, of size ρ and
/// frequency ω, ρ (ωh)⁶ / 46080 ≤ 3e-10 ρ at ωh ≤ 2π/40, far below the integration's own
/// error; the catcher's position enters only through the direction of the axes. Sampling by
/// stopping the integration at each time instead (odeint's integrate_times) costs 50% more steps.
/// Real: the scalar of the integration's state and time (TruthModel::extended: long double);
/// the samples themselves in double.
template <class Real>
std::vector<double> drift_samples(const TruthModel& m, const std::vector<Inertial>& bodies,
                                  const std::vector<double>& bcs, const std::vector<double>& times) {
    const double T = period(m.reference.omega());
    using S = Fixed<2, Real>;
    auto st = odeint::make_controlled(Real(m.rtol * m.reference.radius), Real(m.rtol), Real(T / 40.0), Rkf78<S>());
    const Bodies<Real> sys{&m, bcs};
    S y = pack_fixed<2, Real>(bodies), dydt{}, y1{}, dydt1{};
    Real t = times.front(), dt = T / 200.0;
    sys(y, dydt, t);
    std::vector<double> out;
    out.reserve(times.size());
    std::size_t next = 0;
    int failures = 0;
    while (next < times.size()) {
        // samples at the current node (the first, and any that fall on a step's end exactly)
        while (next < times.size() && times[next] <= t) {
            out.push_back(along_track(body(y, 0), body(y, 1)));
            ++next;
        }
        if (next == times.size()) break;
        Real t1 = t, h = std::min<Real>(dt, times.back() - t);
        y1 = y;
        if (st.try_step(sys, y1, dydt, t1, h) != odeint::success) {
            if (++failures > 500) throw std::runtime_error("drift_samples: the step size control failed");
            dt = h;
            continue;
        }
        failures = 0;
        dt = h; // the step size the controller suggests for the next step
        sys(y1, dydt1, t1);
        // quintic Hermite on [t, t1] in s = (τ − t)/(t1 − t): value, first and second derivative
        const Real L = t1 - t;
        while (next < times.size() && times[next] < t1) {
            const Real s = (times[next] - t) / L, s2 = s * s, s3 = s2 * s, u = 1.0 - s;
            const Real u2 = u * u, u3 = u2 * u;
            // the two-point quintic Hermite basis on [0, 1] (value, first and second derivative
            // at each end; derivatives in time, hence the powers of L) and its derivative
            const std::array<Real, 6> H{u3 * (1.0 + 3.0 * s + 6.0 * s2),
                                          u3 * s * (1.0 + 3.0 * s) * L,
                                          u3 * s2 * 0.5 * L * L,
                                          s3 * (10.0 - 15.0 * s + 6.0 * s2),
                                          s3 * u * (3.0 * s - 4.0) * L,
                                          s3 * u2 * 0.5 * L * L};
            const std::array<Real, 6> D{-30.0 * s2 * u2 / L,
                                          1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s2 * s2,
                                          (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s2 * s2) * 0.5 * L,
                                          30.0 * s2 * u2 / L,
                                          -12.0 * s2 + 28.0 * s3 - 15.0 * s2 * s2,
                                          (3.0 * s2 - 8.0 * s3 + 5.0 * s2 * s2) * 0.5 * L};
            auto hermite = [&](const std::array<Real, 6>& c, std::size_t i) {
                return c[0] * y[i] + c[1] * dydt[i] + c[2] * dydt[i + 3] + c[3] * y1[i] + c[4] * dydt1[i] +
                       c[5] * dydt1[i + 3];
            };
            Inertial thr = Inertial::Zero(), cat;
            for (std::size_t i = 0; i < 3; ++i) {
                const auto k = static_cast<Eigen::Index>(i);
                cat[k] = static_cast<double>(hermite(H, 6 + i));
                cat[k + 3] = static_cast<double>(hermite(D, 6 + i)); // orients the catcher's orbit normal
                // the thrower as the catcher plus the interpolated separation
                thr[k] = static_cast<double>(cat[k] + (hermite(H, i) - hermite(H, 6 + i)));
            }
            out.push_back(along_track(thr, cat));
            ++next;
        }
        y.swap(y1);
        dydt.swap(dydt1);
        t = t1;
    }
    return out;
}

} // namespace

namespace {

/// The plan's bodies just after the throw, and the ballistic coefficients c_d A / m of each
/// phase (the thrower holds the payload until t_e, the catcher from t_m).
struct Launch {
    Inertial thrower, catcher, payload; ///< at t_e, after the throw
    double bc_thrower_loaded = 0, bc_thrower = 0, bc_catcher = 0, bc_catcher_loaded = 0, bc_payload = 0;
};

Launch launch(const TruthModel& m, const ExchangeProblem& p, double t_e, double t_m, const Vec3& dv) {
    if (!(t_e >= p.epoch))
        throw InputError(fmt::format("truth: the throw t_e = {} s is before the epoch {} s", t_e, p.epoch));
    if (!(t_m > t_e)) throw InputError("truth: t_m must be later than t_e");
    const ReferenceOrbit& ref = m.reference;
    auto bc = [&](auto member, double mass) {
        return m.drag ? ((*m.drag).*member).cd * ((*m.drag).*member).area / mass : 0.0;
    };
    const double mt = p.thrower.mass, mc = p.catcher.mass, mp = p.payload_mass;
    Launch l;
    l.bc_thrower_loaded = bc(&DragModel::thrower, mt + mp);
    l.bc_thrower = bc(&DragModel::thrower, mt);
    l.bc_catcher = bc(&DragModel::catcher, mc);
    l.bc_catcher_loaded = bc(&DragModel::catcher, mc + mp);
    l.bc_payload = bc(&DragModel::payload, mp);
    auto start = fly(m, {cw_to_inertial(ref, p.epoch, p.thrower.state), cw_to_inertial(ref, p.epoch, p.catcher.state)},
                     p.epoch, t_e, {l.bc_thrower_loaded, l.bc_catcher});
    const Mat3 ee = reference_axes(ref, t_e);
    const Vec3 dv_in = dv[2] * ee.col(0) + dv[0] * ee.col(1) + dv[1] * ee.col(2);
    l.payload = start[0];
    l.payload.tail<3>() += dv_in;
    l.thrower = start[0];
    l.thrower.tail<3>() -= (p.payload_mass / p.thrower.mass) * dv_in;
    l.catcher = start[1];
    return l;
}

} // namespace

TruthFlight fly_plan(const TruthModel& m, const ExchangeProblem& p, double t_e, double t_m,
                     const Vec3& dv, int revs, bool with_stm) {
    if (revs < 0 || revs > max_truth_revs)
        throw InputError(fmt::format("truth: revs = {} is outside [0, {}]", revs, max_truth_revs));
    const ReferenceOrbit& ref = m.reference;
    const Launch l = launch(m, p, t_e, t_m, dv);
    const double bc_thrower = l.bc_thrower, bc_catcher_loaded = l.bc_catcher_loaded, bc_payload = l.bc_payload;
    const Inertial& payload = l.payload;
    TruthFlight f;
    f.payload_release = payload;
    const auto at_tm = fly(m, {l.thrower, l.catcher, payload}, t_e, t_m, {bc_thrower, l.bc_catcher, bc_payload});
    const Vec3 miss_in = at_tm[2].head<3>() - at_tm[1].head<3>();
    const Mat3 em = reference_axes(ref, t_m);
    f.miss << miss_in.dot(em.col(1)), miss_in.dot(em.col(2)), miss_in.dot(em.col(0));
    f.miss_norm = miss_in.norm();
    if (with_stm) f.miss_from_dv = fly_with_stm(m, payload, t_e, t_m, bc_payload).stm.topRightCorner<3, 3>();
    f.thrower_after = at_tm[0];
    Inertial catcher = at_tm[1];
    catcher.tail<3>() = (p.catcher.mass * at_tm[1].tail<3>() + p.payload_mass * at_tm[2].tail<3>()) /
                        (p.catcher.mass + p.payload_mass);
    f.catcher_after = catcher;
    f.catcher_before = at_tm[1];
    {
        const Shape sh = shape(constants_from_state(relative_state(f.thrower_after, catcher), 0.0, p.omega));
        f.A = sh.A;
        f.B = sh.B;
    }
    if (revs == 0) return f;
    const TruthDrift d = truth_drift(m, f.thrower_after, catcher, bc_thrower, bc_catcher_loaded, t_m, revs);
    f.sample_t = d.sample_t;
    f.sample_along = d.sample_along;
    f.drift_per_rev = d.drift_per_rev;
    return f;
}

TruthDrift truth_drift(const TruthModel& m, const Inertial& thrower, const Inertial& catcher, double bc_thrower,
                       double bc_catcher, double t0, int revs) {
    if (revs < 1 || revs > max_truth_revs)
        throw InputError(fmt::format("truth: revs = {} is outside [1, {}]", revs, max_truth_revs));
    const double T = period(m.reference.omega());
    const int n = 40 * revs;
    TruthDrift f;
    std::vector<double> times(static_cast<std::size_t>(n) + 1);
    for (int k = 0; k <= n; ++k) times[static_cast<std::size_t>(k)] = t0 + T * k / 40.0;
    f.sample_t = times;
    const std::vector<Inertial> after{thrower, catcher};
    f.sample_along = m.extended ? drift_samples<long double>(m, after, {bc_thrower, bc_catcher}, times)
                                : drift_samples<double>(m, after, {bc_thrower, bc_catcher}, times);
    // least squares: a + b τ + the first two harmonics of the period
    const auto ns = static_cast<Eigen::Index>(f.sample_t.size());
    Eigen::MatrixXd X(ns, 6);
    Eigen::VectorXd yv(ns);
    const double w = 2.0 * pi / T;
    for (Eigen::Index k = 0; k < ns; ++k) {
        const double tau = f.sample_t[static_cast<std::size_t>(k)] - t0;
        X.row(k) << 1.0, tau / T, std::cos(w * tau), std::sin(w * tau), std::cos(2 * w * tau),
            std::sin(2 * w * tau);
        yv[k] = f.sample_along[static_cast<std::size_t>(k)];
    }
    const Eigen::VectorXd c = X.colPivHouseholderQr().solve(yv);
    f.drift_per_rev = -c[1]; // slope per revolution
    return f;
}

#pragma GCC diagnostic pop

Approach truth_min_distance(const TruthModel& m, const ExchangeProblem& p, double t_e, double t_m,
                            const Vec3& dv, double revs) {
    if (!(revs > 0.0) || !(revs <= max_safety_revs))
        throw InputError(fmt::format("truth: the safety horizon must be in (0, {}] revolutions, got {}",
                                     max_safety_revs, revs));
    const double T = period(m.reference.omega());
    if (t_m - t_e > max_safety_revs * T)
        throw InputError(fmt::format("truth: the flight t_m - t_e = {} s is more than the {:g} revolutions the "
                                     "safety block searches", t_m - t_e, max_safety_revs));
    const Launch l = launch(m, p, t_e, t_m, dv);
    std::optional<Approach> best;
    auto consider = [&](double t, double d) {
        if (!best || d < best->distance) best = Approach{t, d};
    };
    // one phase: the two bodies flown together from t0 to t1, their states kept every ≤ T/200
    auto phase = [&](Inertial a, Inertial b, double t0, double t1, double bca, double bcb) {
        const auto n = static_cast<std::size_t>(std::ceil(200.0 * (t1 - t0) / T));
        double t = t0;
        Vec3 r0 = a.head<3>() - b.head<3>(), v0 = a.tail<3>() - b.tail<3>();
        consider(t0, r0.norm());
        for (std::size_t k = 1; k <= n; ++k) {
            const double tk = k == n ? t1 : t0 + (t1 - t0) * static_cast<double>(k) / static_cast<double>(n);
            const auto next = fly(m, {a, b}, t, tk, {bca, bcb});
            a = next[0];
            b = next[1];
            const Vec3 r1 = a.head<3>() - b.head<3>(), v1 = a.tail<3>() - b.tail<3>();
            consider(tk, r1.norm());
            if (r0.dot(v0) < 0.0 && r1.dot(v1) > 0.0) {
                // cubic Hermite of ρ on [t, tk], s in [0, 1]
                const double h = tk - t;
                auto rho = [&](double s) {
                    const double s2 = s * s, s3 = s2 * s;
                    return Vec3((2 * s3 - 3 * s2 + 1) * r0 + (s3 - 2 * s2 + s) * h * v0 +
                                (-2 * s3 + 3 * s2) * r1 + (s3 - s2) * h * v1);
                };
                const double s = golden_section_min([&](double x) { return rho(x).norm(); }, 0.0, 1.0, 1e-10, 100);
                consider(t + s * h, rho(s).norm());
            }
            t = tk;
            r0 = r1;
            v0 = v1;
        }
        return std::array<Inertial, 2>{a, b};
    };
    const auto at_tm = phase(l.thrower, l.catcher, t_e, t_m, l.bc_thrower, l.bc_catcher);
    // the catch: the payload, flown alone, merges with the catcher (momentum conserved)
    const Inertial payload = fly(m, {l.payload}, t_e, t_m, {l.bc_payload})[0];
    Inertial catcher = at_tm[1];
    catcher.tail<3>() = (p.catcher.mass * at_tm[1].tail<3>() + p.payload_mass * payload.tail<3>()) /
                        (p.catcher.mass + p.payload_mass);
    (void)phase(at_tm[0], catcher, t_m, t_m + revs * T, l.bc_thrower, l.bc_catcher_loaded);
    return *best;
}

Retarget retarget(const TruthModel& m, const ExchangeProblem& p, double t_e, double t_m,
                  const Vec3& dv0, int revs) {
    Retarget out;
    out.t_e = t_e;
    const Mat3 ee = reference_axes(m.reference, t_e);
    auto to_inertial = [&](const Vec3& d) { return Vec3(d[2] * ee.col(0) + d[0] * ee.col(1) + d[1] * ee.col(2)); };
    auto to_paper = [&](const Vec3& d) { return Vec3(d.dot(ee.col(1)), d.dot(ee.col(2)), d.dot(ee.col(0))); };
    // Newton on δv: miss(δv + Δ) ≈ miss + Φ_rv Δ (inertial)
    auto hit = [&](double tm, Vec3& dv, double& miss) {
        for (int k = 0; k < 20; ++k) {
            const TruthFlight f = fly_plan(m, p, t_e, tm, dv, 0, true);
            ++out.iterations;
            miss = f.miss_norm;
            if (miss < retarget_miss_tol) return true;
            const Mat3 em = reference_axes(m.reference, tm);
            const Vec3 miss_in = f.miss[2] * em.col(0) + f.miss[0] * em.col(1) + f.miss[1] * em.col(2);
            const Vec3 step = f.miss_from_dv.colPivHouseholderQr().solve(-miss_in);
            if (!step.allFinite()) return false;
            dv = to_paper(to_inertial(dv) + step);
        }
        return false;
    };
    Vec3 dv = dv0;
    double miss = 0.0;
    auto drift_at = [&](double tm, Vec3& d, bool& ok) {
        ok = hit(tm, d, miss);
        return ok ? fly_plan(m, p, t_e, tm, d, revs).drift_per_rev : 0.0;
    };
    bool ok = false;
    double t0 = t_m, d0 = drift_at(t0, dv, ok);
    if (!ok) {
        out.status = "no_convergence_hit";
        out.reason = fmt::format("Newton on dv did not bring the miss below {} m in 20 steps (miss {} m)",
                                 retarget_miss_tol, miss);
        return out;
    }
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
    if (!(std::abs(d_best) < retarget_drift_tol)) {
        out.status = "no_convergence_drift";
        out.reason = fmt::format("the drift after the catch stays at {} m/rev (tolerance {} m/rev)",
                                 d_best, retarget_drift_tol);
    }
    return out;
}

} // namespace massx
