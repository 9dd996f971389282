#include "massx/drift_stop.hpp"

#include <boost/math/tools/toms748_solve.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

namespace massx {

bool in_plane_coincident(const ExchangeProblem& p) {
    const State d = p.thrower.state - p.catcher.state;
    const double tol = 1e-12 * length_scale(p);
    return std::abs(d[0]) <= tol && std::abs(d[2]) <= tol && std::abs(d[3]) / p.omega <= tol &&
           std::abs(d[5]) / p.omega <= tol;
}

std::string_view to_string(DriftStopStatus s) {
    switch (s) {
    case DriftStopStatus::ok: return "ok";
    case DriftStopStatus::degenerate: return "degenerate";
    case DriftStopStatus::no_root_in_window: return "no_root_in_window";
    case DriftStopStatus::system_drifts: return "system_drifts";
    }
    return "ok";
}

FlightTrig::FlightTrig(double u_) : u(u_), s(std::sin(u_)) {
    const double h = std::sin(0.5 * u_);
    omc = 2.0 * h * h;
    delta = 3.0 * u * s - 8.0 * omc;
}

double drift_stop_residual(const State& thrower_te, const State& catcher_te, double dvx_star,
                           double u, double omega) {
    return drift_stop_residual(thrower_te, catcher_te, dvx_star, FlightTrig(u), omega);
}

double drift_stop_residual(const State& thrower_te, const State& catcher_te, double dvx_star,
                           const FlightTrig& f, double omega) {
    const double s = f.s, omc = f.omc, u = f.u;
    const double drx = catcher_te[0] - thrower_te[0];
    const double drz = catcher_te[2] - thrower_te[2];
    const double vcx = catcher_te[3] / omega, vcz = catcher_te[5] / omega;
    // w = Φ_rr (r_c − r_t) + Φ_rv v_c: where the payload must go, less where it drifts to
    const double wx = drx + 6.0 * (s - u) * drz + (4.0 * s - 3.0 * u) * vcx - 2.0 * omc * vcz;
    const double wz = (1.0 + 3.0 * omc) * drz + 2.0 * omc * vcx + s * vcz;
    // Δ·v_sx/ω = −(s w_x + 2(1 − cos u) w_z)
    return -(s * wx + 2.0 * omc * wz) - f.delta * (thrower_te[3] + dvx_star) / omega;
}

double golden_section_min(const std::function<double(double)>& f, double a, double b, double tol,
                          int max_iter) {
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - r * (b - a), d = a + r * (b - a);
    double fc = f(c), fd = f(d);
    for (int i = 0; i < max_iter && b - a > tol; ++i) {
        if (fc < fd) {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    return fc < fd ? c : d;
}

std::vector<double> bracket_roots(const std::function<double(double)>& f, double lo, double hi,
                                  double step, std::size_t max_roots, std::size_t* evaluations) {
    if (!(hi > lo) || max_roots == 0) return {};
    if (!(step > 0.0) || !std::isfinite(step) || !std::isfinite(lo) || !std::isfinite(hi))
        throw std::invalid_argument("bracket_roots: step and interval must be finite, step > 0");
    if ((hi - lo) / step > 1e8)
        throw std::invalid_argument("bracket_roots: more than 1e8 samples asked for");
    const auto n = static_cast<std::size_t>(std::ceil((hi - lo) / step));
    std::vector<double> xs(n + 1), fs(n + 1);
    for (std::size_t i = 0; i <= n; ++i) {
        xs[i] = (i == n) ? hi : lo + static_cast<double>(i) * step;
        fs[i] = f(xs[i]);
    }
    if (evaluations) *evaluations += n + 1;
    return bracket_sampled(f, std::move(xs), std::move(fs), max_roots, evaluations);
}

std::vector<double> bracket_sampled(const std::function<double(double)>& f_in,
                                    std::vector<double> xs, std::vector<double> fs,
                                    std::size_t max_roots, std::size_t* evaluations) {
    std::vector<double> roots;
    if (xs.size() < 2 || xs.size() != fs.size() || max_roots == 0) return roots;
    const double lo = xs.front(), hi = xs.back();
    std::size_t count = 0;
    auto f = [&](double x) {
        ++count;
        return f_in(x);
    };
    auto accept = [&](double a, double b, double fa, double fb) {
        double root;
        if (fa == 0.0) {
            root = a;
        } else if (fb == 0.0) {
            root = b;
        } else {
            std::uintmax_t iters = 200;
            try {
                const auto br = boost::math::tools::toms748_solve(
                    f, a, b, fa, fb, boost::math::tools::eps_tolerance<double>(), iters);
                root = 0.5 * (br.first + br.second);
            } catch (const std::domain_error&) { // f turned non-finite inside the bracket
                return;
            }
        }
        if (!(root > lo) || root > hi) return;
        if (!roots.empty() && root <= roots.back() + 1e-12 * (1.0 + std::abs(root))) return;
        roots.push_back(root);
    };
    if (fs[0] == 0.0) { // a zero exactly at lo is outside (lo, hi]: start just inside
        xs[0] = lo + 1e-6 * (xs[1] - xs[0]);
        fs[0] = f(xs[0]);
    }
    for (std::size_t i = 1; i < xs.size() && roots.size() < max_roots; ++i) {
        const double a = xs[i - 1], b = xs[i], fa = fs[i - 1], fb = fs[i];
        if (!std::isfinite(fa) || !std::isfinite(fb)) continue; // no bracket across a non-number
        if (fa == 0.0 || (fa < 0.0) != (fb < 0.0)) {
            accept(a, b, fa, fb);
        } else if (i >= 2 && (fs[i - 2] < 0.0) == (fa < 0.0) && std::abs(fa) < std::abs(fs[i - 2]) &&
                   std::abs(fa) <= std::abs(fb)) {
            // |f| has a local minimum near a without a sign change: look for a double crossing.
            const double sgn = fa > 0.0 ? 1.0 : -1.0;
            const double left = xs[i - 2], fl = fs[i - 2];
            const double xm = golden_section_min([&](double x) { return sgn * f(x); }, left, b,
                                                 1e-14 * std::max(1.0, std::abs(b)), 60);
            const double fm = f(xm);
            if (fm == 0.0 || (fm < 0.0) != (fa < 0.0)) {
                if ((fl < 0.0) != (fm < 0.0)) accept(left, xm, fl, fm);
                if (roots.size() < max_roots && (fm < 0.0) != (fb < 0.0)) accept(xm, b, fm, fb);
            }
        }
    }
    std::sort(roots.begin(), roots.end());
    if (roots.size() > max_roots) roots.resize(max_roots);
    if (evaluations) *evaluations += count;
    return roots;
}

std::vector<double> drift_stop_flights(const ExchangeProblem& p, double t_e, double u_lo,
                                       double u_hi, std::size_t max_roots, double step,
                                       std::size_t* rejected) {
    if (rejected) *rejected = 0;
    const State xt = thrower_state(p, t_e), xc = catcher_state(p, t_e);
    const double dvx = drift_stop_dvx(p);
    const double w = p.omega;
    // Zeros of g where the throw is singular (Δ = 0 there too) are not drift-stopping throws;
    // ask for a few more zeros than wanted so that dropping them still leaves max_roots.
    std::vector<double> roots;
    double from = u_lo;
    while (roots.size() < max_roots && from < u_hi) {
        const std::size_t want = max_roots - roots.size();
        const auto zeros = bracket_roots(
            [&](double u) { return drift_stop_residual(xt, xc, dvx, u, w); }, from, u_hi, step,
            want);
        if (zeros.empty()) break;
        for (const double u : zeros) {
            if (solve_throw(xt, xc, u / w, w).status == ThrowStatus::ok) {
                roots.push_back(u);
            } else if (rejected) {
                ++*rejected;
            }
        }
        from = zeros.back();
        if (zeros.size() < want) break; // the scan reached u_hi
    }
    if (roots.size() > max_roots) roots.resize(max_roots);
    return roots;
}

namespace {

DriftStopResult collect(const ExchangeProblem& p, double t_e, std::size_t max_roots,
                        double flight_max) {
    validate(p);
    if (!std::isfinite(t_e)) throw std::invalid_argument("solve_drift_stop: t_e must be finite");
    if (!std::isfinite(flight_max))
        throw std::invalid_argument("solve_drift_stop: the window must be finite");
    DriftStopResult res;
    const double w = p.omega;
    const double per = period(w);
    if (in_plane_coincident(p)) {
        res.status = DriftStopStatus::degenerate;
        res.reason = coincident_reason;
        return res;
    }
    if (flight_max > max_window_periods * per) {
        std::ostringstream msg;
        msg << "solve_drift_stop: a window of " << flight_max / per << " periods is longer than "
            << max_window_periods;
        throw std::invalid_argument(msg.str());
    }
    std::vector<double> us;
    if (flight_max > 0.0) {
        res.flight_max = flight_max;
        us = drift_stop_flights(p, t_e, 0.0, w * flight_max, max_roots, drift_stop_step,
                                &res.rejected_singular);
    } else {
        // Period by period until enough roots are found.
        constexpr int max_periods = 100;
        for (int k = 0; k < max_periods && us.size() < max_roots; ++k) {
            std::size_t rej = 0;
            const auto more = drift_stop_flights(p, t_e, 2.0 * pi * k, 2.0 * pi * (k + 1),
                                                 max_roots - us.size(), drift_stop_step, &rej);
            res.rejected_singular += rej;
            us.insert(us.end(), more.begin(), more.end());
            res.flight_max = per * (k + 1);
        }
    }
    // Every root is checked on the full exchange: C̄1 = 0 to roundoff of the problem's size.
    const double tol = 1e-9 * length_scale(p);
    for (const double u : us) {
        ExchangeResult r = exchange(p, t_e, t_e + u / w);
        if (r.ok() && std::abs(r.relative[0]) <= tol * (1.0 + r.thrown.dv.norm() / (w * length_scale(p))) +
                          c1bar_time_resolution(p, r))
            res.solutions.push_back(std::move(r));
        else
            ++res.rejected_singular;
    }
    if (res.solutions.empty()) {
        res.status = DriftStopStatus::no_root_in_window;
        std::ostringstream msg;
        msg.precision(10);
        msg << "no catch time t_m in (t_e, t_e + " << res.flight_max
            << " s] stops the relative drift";
        res.reason = msg.str();
    }
    return res;
}

} // namespace

DriftStopResult solve_drift_stop(const ExchangeProblem& p, double t_e, std::size_t max_roots,
                                 double flight_max) {
    return collect(p, t_e, max_roots, flight_max);
}

DriftStopResult solve_both_closed(const ExchangeProblem& p, double t_e, std::size_t max_roots,
                                  double flight_max) {
    validate(p);
    const double c1 = system_c1(p);
    // C1 = ẋ/ω + 2z: its rounding error is that of its terms
    auto terms = [&](const Body& b) {
        return std::abs(b.state[3] / p.omega) + 2.0 * std::abs(b.state[2]);
    };
    const double mt = p.thrower.mass + p.payload_mass, mc = p.catcher.mass;
    const double scale = (mt * terms(p.thrower) + mc * terms(p.catcher)) / (mt + mc);
    if (std::abs(c1) > 1e-12 * scale) {
        DriftStopResult res;
        res.status = DriftStopStatus::system_drifts;
        std::ostringstream msg;
        msg.precision(10);
        msg << "both orbits cannot be closed: the mass-weighted C1 of the system, "
               "((M_t + m) C1_t + M_c C1_c)/(M_t + M_c + m) = "
            << c1 << " m, is conserved by the exchange and is not 0 (thrower C1 = "
            << thrower_constants(p)[0] << " m, catcher C1 = " << catcher_constants(p)[0] << " m)";
        res.reason = msg.str();
        return res;
    }
    return collect(p, t_e, max_roots, flight_max);
}

} // namespace massx
