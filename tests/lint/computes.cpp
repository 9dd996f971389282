// A rendering unit that computes (lint.renderer_rejects_computing, expected to fail):
// check_renderer.py must name the safety scan and the root finder it calls.
#include "massx/roots.hpp"
#include "massx/safety.hpp"

#include <cmath>
#include <string>

namespace massx::lint {

std::string render_computing(const ExchangeProblem& p, const ExchangeResult& r) {
    const Safety s = safety(p, r, 10.0);
    RootWindow w;
    w.lo = 0.0;
    w.hi = 10.0;
    const auto roots = find_roots([](double x) { return std::sin(x); }, w, 0.1, 3);
    return std::to_string(s.horizon) + " " + std::to_string(roots.size());
}

} // namespace massx::lint
