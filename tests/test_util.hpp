#pragma once
// Shared helpers for the tests: seeded random scenarios and finite-difference tools.

#include "massx/exchange.hpp"

#include <random>
#include <sstream>
#include <string>

namespace massx::test {

inline constexpr unsigned seed = 1220202343u;

/// A random problem: ω in LEO..GEO range, positions within ~1 km, velocities ~ ω·position,
/// catcher on its own orbit, three unequal masses.
inline ExchangeProblem random_problem(std::mt19937& rng, bool catcher_at_rest = false) {
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    std::uniform_real_distribution<double> lw(std::log(7e-5), std::log(1.2e-3));
    std::uniform_real_distribution<double> lm(std::log(0.5), std::log(500.0));
    ExchangeProblem p;
    p.omega = std::exp(lw(rng));
    p.epoch = 5000.0 * uni(rng) / (p.omega / 1e-3);
    for (int i = 0; i < 3; ++i) {
        p.thrower.state[i] = 500.0 * uni(rng);
        p.thrower.state[i + 3] = 2.0 * p.omega * 300.0 * uni(rng);
        p.catcher.state[i] = catcher_at_rest ? 0.0 : 300.0 * uni(rng);
        p.catcher.state[i + 3] = catcher_at_rest ? 0.0 : 2.0 * p.omega * 200.0 * uni(rng);
    }
    p.thrower.mass = std::exp(lm(rng));
    p.catcher.mass = std::exp(lm(rng));
    p.payload_mass = std::exp(lm(rng)) / 10.0;
    return p;
}

/// The paper's §2.1 and §3 problems: M = 20 kg, m = 1 kg, ω = 0.0011 1/s, catcher at rest.
inline ExchangeProblem paper_problem(double z0, double vx0) {
    ExchangeProblem p;
    p.omega = 0.0011;
    p.thrower.mass = 20;
    p.catcher.mass = 20;
    p.payload_mass = 1;
    p.thrower.state << 242, 67, z0, vx0, 0.11, 0.11;
    return p;
}
inline ExchangeProblem paper21() { return paper_problem(62, -0.1254); }
inline ExchangeProblem paper3() { return paper_problem(140, -0.2244); }

inline std::string describe(const ExchangeProblem& p) {
    std::ostringstream o;
    o.precision(17);
    o << "omega=" << p.omega << " epoch=" << p.epoch << " Mt=" << p.thrower.mass
      << " Mc=" << p.catcher.mass << " m=" << p.payload_mass << " thrower=["
      << p.thrower.state.transpose() << "] catcher=[" << p.catcher.state.transpose() << "]";
    return o.str();
}

/// Relative difference |a − b| / max(|b|, floor).
template <class A, class B> double rel(const A& a, const B& b, double floor = 1.0) {
    return (a - b).norm() / std::max(b.norm(), floor);
}

} // namespace massx::test
