#pragma once
// The truth model's integration internals, shared by truth_model.cpp (plain flights) and
// flight.cpp (flights with events): the force model in the scalar of the state, the RKF78
// stepper and the system of n bodies. Not a public header.

#include "massx/truth_model.hpp"

#include <boost/numeric/odeint.hpp>
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace massx::detail {

namespace odeint = boost::numeric::odeint;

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



/// drag_acceleration() at (r, v) in the scalar of the integration's state, for a model with
/// drag and bc != 0 (the density from the altitude in double: its rounding there is 1e-16 of
/// an acceleration that is itself below 1e-4 m/s²).
template <class Real>
Vec3_<Real> drag_in(const TruthModel& m, const Vec3_<Real>& r, const Vec3_<Real>& v, double bc) {
    const Vec3_<Real> vr = v - Real(m.drag->rotation_rate) * Vec3_<Real>(0, 0, 1).cross(r);
    const double rho = atmosphere_density(static_cast<double>(r.norm() - m.earth_radius));
    return -0.5 * rho * bc * vr.norm() * vr;
}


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
    // odeint copies the system at every step: a pointer to the caller's coefficients
    Bodies(const TruthModel* model, const std::vector<double>& bc) : m(model), ballistic(bc.data()), n(bc.size()) {}
    const TruthModel* m;
    const double* ballistic; ///< c_d A / m per body (the caller's, alive while it flies); 0: no drag
    std::size_t n;           ///< bodies with a coefficient (the rest: none)
    template <class S> void operator()(const S& y, S& d, Real) const {
        for (std::size_t b = 0; b + 6 <= y.size(); b += 6) {
            const Vec3_<Real> r(y[b], y[b + 1], y[b + 2]);
            Vec3_<Real> a = gravity_in<Real>(*m, r);
            if (m->drag && b / 6 < n && ballistic[b / 6] != 0.0)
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

inline void check_span(double t0, double t1, const char* who) {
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

inline double first_step(const TruthModel& m, double span) {
    return std::min(span, period(m.reference.omega()) / 200.0);
}


#pragma GCC diagnostic pop

} // namespace massx::detail
