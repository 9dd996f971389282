#include "massx/truth_model.hpp"

#include "truth_model_detail.hpp"

#include <Eigen/QR>

#include <array>
#include <cmath>
#include <iterator>
#include <stdexcept>

namespace massx {

using namespace detail;

double ReferenceOrbit::omega() const { return std::sqrt(mu / (radius * radius * radius)); }

std::string_view to_string(Gravity g) { return g == Gravity::j2 ? "j2" : "two-body"; }

std::string_view to_string(Precision p) { return p == Precision::extended ? "extended" : "double"; }

std::optional<Gravity> parse_gravity(std::string_view name) {
    for (const Gravity g : {Gravity::two_body, Gravity::j2})
        if (name == to_string(g)) return g;
    return std::nullopt;
}

std::optional<Precision> parse_precision(std::string_view name) {
    for (const Precision p : {Precision::double_precision, Precision::extended})
        if (name == to_string(p)) return p;
    return std::nullopt;
}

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

Vec3 drag_acceleration(const TruthModel& m, const Inertial& x, double bc) {
    if (!m.drag || bc == 0.0) return Vec3::Zero();
    return drag_in<double>(m, x.head<3>(), x.tail<3>(), bc);
}

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

namespace {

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
    if (ballistic.size() > bodies.size()) throw std::invalid_argument("fly: more drag coefficients than bodies");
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


#pragma GCC diagnostic pop

} // namespace massx
