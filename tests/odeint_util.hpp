#pragma once
// An integrator of the CW equations (1) of its own, for independent checks (Boost.Odeint).

#include "massx/cw.hpp"

#include <boost/numeric/odeint.hpp>

#include <array>

namespace massx::test {

// GCC 12 warns, falsely, that odeint's RKF78 temporaries "may be used uninitialized" once they
// are inlined here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

/// Integrates x'' = −2ω z', y'' = −ω² y, z'' = 2ω x' + 3ω² z from t0 to t1 (RKF78, 1e-14).
inline State fly(const State& s0, double t0, double t1, double w) {
    using Y = std::array<double, 6>;
    Y y{s0[0], s0[1], s0[2], s0[3], s0[4], s0[5]};
    if (t1 != t0) {
        auto rhs = [w](const Y& s, Y& d, double) {
            d[0] = s[3];
            d[1] = s[4];
            d[2] = s[5];
            d[3] = -2 * w * s[5];
            d[4] = -w * w * s[1];
            d[5] = 2 * w * s[3] + 3 * w * w * s[2];
        };
        namespace odeint = boost::numeric::odeint;
        auto stepper = odeint::make_controlled(1e-14, 1e-14, odeint::runge_kutta_fehlberg78<Y>());
        odeint::integrate_adaptive(stepper, rhs, y, t0, t1, (t1 - t0) / 200);
    }
    State out;
    out << y[0], y[1], y[2], y[3], y[4], y[5];
    return out;
}
#pragma GCC diagnostic pop

} // namespace massx::test
