#include "massx/cw.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace massx {

void check_mean_motion(double omega, const char* where) {
    if (!std::isfinite(omega) || omega <= 0.0)
        throw std::invalid_argument(
            fmt::format("{}: mean motion must be positive and finite, got {}", where, omega));
}

double mean_motion(double radius, double mu) {
    if (!std::isfinite(radius) || radius <= 0.0 || !std::isfinite(mu) || mu <= 0.0)
        throw std::invalid_argument(fmt::format(
            "mean_motion: radius and mu must be positive and finite, got radius = {}, mu = {}",
            radius, mu));
    return std::sqrt(mu / (radius * radius * radius));
}

double period(double omega) {
    check_mean_motion(omega, "period");
    return 2.0 * pi / omega;
}

Constants constants_from_state(const State& s, double t, double omega) {
    check_mean_motion(omega, "constants_from_state");
    const double th = omega * t;
    const double ct = std::cos(th), st = std::sin(th);
    const double x = s[0], y = s[1], z = s[2];
    const double vx = s[3] / omega, vy = s[4] / omega, vz = s[5] / omega;
    const double c1 = vx + 2.0 * z;
    const double q = 2.0 * vx + 3.0 * z;
    Constants c;
    c << c1, vz * ct - q * st, vz * st + q * ct, x - 2.0 * vz + 3.0 * c1 * th,
        y * st + vy * ct, y * ct - vy * st;
    return c;
}

State state_from_constants(const Constants& c, double t, double omega) {
    check_mean_motion(omega, "state_from_constants");
    const double th = omega * t;
    const double ct = std::cos(th), st = std::sin(th);
    State s;
    s << 2.0 * c[1] * ct + 2.0 * c[2] * st + c[3] - 3.0 * c[0] * th, // (5)
        c[4] * st + c[5] * ct, 2.0 * c[0] + c[1] * st - c[2] * ct,
        omega * (-3.0 * c[0] - 2.0 * c[1] * st + 2.0 * c[2] * ct), // (7)
        omega * (c[4] * ct - c[5] * st), omega * (c[1] * ct + c[2] * st);
    return s;
}

Mat6 stm(double tau, double omega) {
    check_mean_motion(omega, "stm");
    const double u = omega * tau;
    const double s = std::sin(u), c = std::cos(u);
    const double omc = 2.0 * std::sin(0.5 * u) * std::sin(0.5 * u); // 1 − cos u, no cancellation
    const double w = omega;
    Mat6 p;
    // rows: x, y, z, ẋ, ẏ, ż; columns: x0, y0, z0, ẋ0, ẏ0, ż0
    p << 1, 0, 6.0 * (s - u), (4.0 * s - 3.0 * u) / w, 0, -2.0 * omc / w, //
        0, c, 0, 0, s / w, 0,                                             //
        0, 0, 1.0 + 3.0 * omc, 2.0 * omc / w, 0, s / w,                   //
        0, 0, -6.0 * w * omc, 1.0 - 4.0 * omc, 0, -2.0 * s,               //
        0, -w * s, 0, 0, c, 0,                                            //
        0, 0, 3.0 * w * s, 2.0 * s, 0, c;
    return p;
}

Mat6 system_matrix(double omega) {
    check_mean_motion(omega, "system_matrix");
    Mat6 f = Mat6::Zero();
    f.topRightCorner<3, 3>().setIdentity();
    f(3, 5) = -2.0 * omega;            // ẍ = −2ω ż
    f(4, 1) = -omega * omega;          // ÿ = −ω² y
    f(5, 2) = 3.0 * omega * omega;     // z̈ = 2ω ẋ + 3ω² z
    f(5, 3) = 2.0 * omega;
    return f;
}

State propagate(const State& state, double tau, double omega) { return stm(tau, omega) * state; }

namespace {

// eq. (4) with x = y = z = 0, columns δẋ, δẏ, δż, at θ = ωt
ImpulseMap impulse_map_at(double th, double ct, double st, double omega) {
    ImpulseMap g;
    g << 1, 0, 0,              //
        -2.0 * st, 0, ct,      //
        2.0 * ct, 0, st,       //
        3.0 * th, 0, -2.0,     //
        0, ct, 0,              //
        0, -st, 0;
    return g / omega;
}

ImpulseMap impulse_map_rate_at(double ct, double st) {
    ImpulseMap g;
    g << 0, 0, 0,              //
        -2.0 * ct, 0, -st,     //
        -2.0 * st, 0, ct,      //
        3.0, 0, 0,             //
        0, -st, 0,             //
        0, -ct, 0;
    return g; // the 1/ω of impulse_map times the ω of d(ωt)/dt
}

} // namespace

ImpulseMap impulse_map(double t, double omega) {
    check_mean_motion(omega, "impulse_map");
    const double th = omega * t;
    return impulse_map_at(th, std::cos(th), std::sin(th), omega);
}

ImpulseMap impulse_map_rate(double t, double omega) {
    check_mean_motion(omega, "impulse_map_rate");
    const double th = omega * t;
    return impulse_map_rate_at(std::cos(th), std::sin(th));
}

ImpulseMaps impulse_maps(double t, double omega) {
    check_mean_motion(omega, "impulse_maps");
    const double th = omega * t;
    const double ct = std::cos(th), st = std::sin(th);
    return {impulse_map_at(th, ct, st, omega), impulse_map_rate_at(ct, st)};
}

std::vector<Sample> sample_trajectory(const State& state, double t0, double from, double to,
                                      double step, double omega) {
    check_mean_motion(omega, "sample_trajectory");
    if (!std::isfinite(from) || !std::isfinite(to) || !std::isfinite(step) || !std::isfinite(t0) ||
        !state.allFinite())
        throw std::invalid_argument("sample_trajectory: times, step and state must be finite");
    if (!(step > 0.0))
        throw std::invalid_argument(
            fmt::format("sample_trajectory: step must be positive, got {}", step));
    if (to < from) throw std::invalid_argument("sample_trajectory: the end precedes the start");
    const double n = std::floor((to - from) / step);
    if (n + 2.0 > static_cast<double>(max_samples))
        throw std::invalid_argument(fmt::format(
            "sample_trajectory: {} samples requested, at most {}", n + 1, max_samples));
    std::vector<Sample> out;
    const auto count = static_cast<std::size_t>(n);
    out.reserve(count + 2);
    for (std::size_t i = 0; i <= count; ++i) {
        const double t = from + static_cast<double>(i) * step;
        out.push_back({t, propagate(state, t - t0, omega)});
    }
    if (out.back().t < to) out.push_back({to, propagate(state, to - t0, omega)});
    return out;
}

Shape shape(const Constants& c) {
    Shape sh{};
    sh.A = std::hypot(c[1], c[2]);
    sh.B = std::hypot(c[4], c[5]);
    sh.phi = sh.A > 0.0 ? std::atan2(c[2], c[1]) : 0.0;
    sh.psi = sh.B > 0.0 ? std::atan2(c[4], c[5]) : 0.0;
    sh.drift_per_rev = 6.0 * pi * c[0];
    return sh;
}

} // namespace massx
