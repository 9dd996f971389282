#include "massx/optimize.hpp"

#include "massx/nlp.hpp"
#include "massx/slice.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace massx {

std::string_view to_string(Objective o) {
    switch (o) {
    case Objective::closest: return "closest";
    case Objective::min_dv: return "min-dv";
    case Objective::min_time: return "min-time";
    }
    return "min-dv";
}

std::optional<Objective> parse_objective(std::string_view name) {
    if (name == "closest") return Objective::closest;
    if (name == "min-dv") return Objective::min_dv;
    if (name == "min-time") return Objective::min_time;
    return std::nullopt;
}

std::string_view to_string(OptimizeStatus s) {
    switch (s) {
    case OptimizeStatus::ok: return "ok";
    case OptimizeStatus::infeasible: return "infeasible";
    case OptimizeStatus::no_minimum: return "no_minimum";
    case OptimizeStatus::degenerate: return "degenerate";
    }
    return "ok";
}

SearchWindow default_window(const ExchangeProblem& p) {
    const double T = period(p.omega);
    SearchWindow w;
    w.te_lo = p.epoch;
    w.te_hi = p.epoch + T;
    w.flight_hi = T;
    return w;
}

void validate(const SearchWindow& w) {
    auto bad = [](const std::string& what) {
        throw std::invalid_argument("optimize: window: " + what);
    };
    if (!std::isfinite(w.te_lo) || !std::isfinite(w.te_hi) || !(w.te_hi > w.te_lo))
        bad("t_e must be a finite non-empty interval");
    if (!std::isfinite(w.flight_lo) || !std::isfinite(w.flight_hi) || w.flight_lo < 0.0 ||
        !(w.flight_hi > w.flight_lo))
        bad("flight_time must be a finite non-empty interval with lo >= 0");
    if (w.max_throw_speed && (!std::isfinite(*w.max_throw_speed) || !(*w.max_throw_speed > 0.0)))
        bad("max_throw_speed must be positive and finite");
    if (w.min_separation && (!std::isfinite(*w.min_separation) || !(*w.min_separation > 0.0)))
        bad("min_separation must be positive and finite");
    if (!(w.separation_revs > 0.0) || !(w.separation_revs <= max_safety_revs))
        bad(fmt::format("the separation horizon must be in (0, {}] revolutions, got {}", max_safety_revs,
                        w.separation_revs));
    if (w.min_separation && !(w.separation_revs <= max_separation_revs))
        bad(fmt::format("min_separation: the horizon must be at most {} revolutions, got {}",
                        max_separation_revs, w.separation_revs));
    // beyond max_time a slice step of T/48 can be below the ulp of the time (3.7e19 s: 8192 s),
    // and a scan that adds it would never advance (a fuzz finding)
    for (const double t : {w.te_lo, w.te_hi, w.flight_lo, w.flight_hi})
        if (std::abs(t) > max_time) bad(fmt::format("times beyond {:g} s, got {}", max_time, t));
}

namespace {

/// evaluate() with what depends on the problem alone computed once (the search calls it
/// 100-300 times per problem): the difference of the two orbits' constants, the mass factors,
/// the initial shape for closest. Each call then propagates both satellites with one state
/// transition matrix and takes the impulse map and its rate from one sine and cosine; the
/// values are those of thrower_state, catcher_state, relative_constants, impulse_map and
/// impulse_map_rate, operation for operation.
class ThrowEvaluator {
  public:
    ThrowEvaluator(const ExchangeProblem& p, Objective o)
        : p_(p), o_(o), dc0_(thrower_constants(p) - catcher_constants(p)) {
        const double m = p.payload_mass;
        mu_ = m / (p.catcher.mass + m);
        kick_ = m / p.thrower.mass + mu_;
        if (o == Objective::closest) s0_ = shape(dc0_);
    }

    [[nodiscard]] ThrowEvaluation operator()(double t_e, double tau) const {
        ThrowEvaluation ev;
        const double w = p_.omega;
        const Mat6 phi0 = stm(t_e - p_.epoch, w);
        const State xt = phi0 * p_.thrower.state, xc = phi0 * p_.catcher.state;
        const ThrowSolution th = solve_throw(xt, xc, tau, w);
        if (th.status != ThrowStatus::ok) return ev;
        ev.ok = true;
        const Vec3& dv = th.dv;
        const Vec3 d_te = th.ddv_dte + th.ddv_dtm; // at fixed τ
        const Vec3& d_tau = th.ddv_dtm;
        const ImpulseMaps g = impulse_maps(t_e, w);
        const Constants cbar = (1.0 - mu_) * dc0_ - kick_ * (g.map * dv);
        const Constants dc_te = -kick_ * (g.rate * dv + g.map * d_te);
        const Constants dc_tau = -kick_ * (g.map * d_tau);
        ev.c1bar = cbar[0];
        ev.d_c1bar << dc_te[0], dc_tau[0];
        ev.speed2 = dv.squaredNorm();
        ev.d_speed2 << 2.0 * dv.dot(d_te), 2.0 * dv.dot(d_tau);
        switch (o_) {
        case Objective::closest: {
            const double a = std::hypot(cbar[1], cbar[2]), b = std::hypot(cbar[4], cbar[5]);
            ev.value = (a - s0_.A) * (a - s0_.A) + (b - s0_.B) * (b - s0_.B);
            Eigen::Vector2d da = Eigen::Vector2d::Zero(), db = Eigen::Vector2d::Zero();
            if (a > 0.0) da << (cbar[1] * dc_te[1] + cbar[2] * dc_te[2]) / a,
                (cbar[1] * dc_tau[1] + cbar[2] * dc_tau[2]) / a;
            if (b > 0.0) db << (cbar[4] * dc_te[4] + cbar[5] * dc_te[5]) / b,
                (cbar[4] * dc_tau[4] + cbar[5] * dc_tau[5]) / b;
            ev.d_value = 2.0 * (a - s0_.A) * da + 2.0 * (b - s0_.B) * db;
            break;
        }
        case Objective::min_dv:
            ev.value = ev.speed2;
            ev.d_value = ev.d_speed2;
            break;
        case Objective::min_time:
            ev.value = tau;
            ev.d_value << 0.0, 1.0;
            break;
        }
        return ev;
    }

  private:
    const ExchangeProblem& p_;
    Objective o_;
    Constants dc0_;
    /// m/(M_c + m), and m/M_t + m/(M_c + m): how much of a throw δv the relative constants feel
    double mu_ = 0.0, kick_ = 0.0;
    Shape s0_{};
};

} // namespace

ThrowEvaluation evaluate(const ExchangeProblem& p, Objective o, double t_e, double flight_time) {
    return ThrowEvaluator(p, o)(t_e, flight_time);
}

namespace {

/// Samples on adjacent slices are linked into one branch when their coordinate along the slice
/// (ωτ on slices of constant t_e, ω t_e on slices of constant τ) differs by less than this, rad.
/// Adjacent slices are at most T/48 apart (ne, nt in optimize()), h = 2π/48 ≈ 0.13 rad, so 0.35
/// follows a branch of slope up to 0.35/h ≈ 2.7 in its family; steeper pieces have slope below
/// h/0.35 ≈ 0.37 in the other family, which follows them: every piece of C̄1 = 0 is followed by
/// one family at least (the condition is link_radians² ≥ h_te·h_τ). Below 0.13 the two ranges
/// no longer overlap: pieces of slope near 1 break at every slice in both families and each
/// sample there becomes a branch end, hence a start (0.1 doubles the local solves on
/// paper-3). Much larger and
/// samples of different branches are linked, a local minimum hides behind a lower sample of
/// another branch and is never refined (1.5 fails optimize_test's brute-force comparison).
constexpr double link_radians = 0.35;

/// Value of the local program's objective and constraints where no throw exists (a singular
/// flight, throw.hpp), with zero gradients. The scaled objective and C̄1/L are of order one and
/// the scaled min-time objective ωτ is at most 2π·max_window_periods ≈ 630, so 1e6 is far above
/// every value met in practice: a line-search step onto a singular point looks bad and SLSQP
/// shortens it. Below the real values (1e-3) SLSQP walks into singular points: on paper-3
/// min-dv an extra, worse local optimum is listed and one SLSQP result needs the branch
/// descent. It must stay finite: at a non-finite objective NLopt 2.7.1's SLSQP skips the
/// constraint callbacks and keeps the previous point's constraint values. Near a singularity
/// |δv| grows like 1/Δ and a real value can exceed any fixed penalty; Search::descend, the
/// check along the branch, covers that case.
constexpr double penalty = 1e6;

/// Feasibility tolerances of the local program, on C̄1/L and on |δv|²/v² − 1 (dimensionless).
/// NLopt's SLSQP stops on xtol/ftol only at a point within them, and only such a point counts
/// as the best feasible one (nlp.hpp). C̄1/L is a sum of terms of order one computed to a few
/// 1e-16; 1e-12 leaves room for that roundoff and is 1e3 below the acceptance c1_tolerance()
/// = 1e-9 L, so projecting SLSQP's result onto C̄1 = 0 moves it by a negligible amount. At
/// 1e-15 SLSQP's last iterates often do not count as feasible and a random case of
/// optimize_test misses the optimum by 1e-3 (relative). At 1e-8 SLSQP stops off the curve:
/// paper-3's closest optimum moves by 4e-6 s and needs the branch descent (slsqp_corrected).
constexpr double nlp_c1_tol = 1e-12, nlp_speed_tol = 1e-12;
/// ... and on 1 − s/d, the separation bound: s is a minimum found by root finding on ρ·ρ̇ to
/// ~1e-15 relative (the distance is flat there), and its Danskin gradient is a central
/// difference good to ~1e-9 relative, so SLSQP's last steps land within 1e-11 of the bound.
constexpr double nlp_separation_tol = 1e-11;

/// The thrower–catcher minimum s(t_e, τ) of a throw (safety.hpp, min_thrower_catcher) and its
/// gradient in (t_e, τ), s⁻¹. Danskin's theorem: the derivative of a minimum over t is the
/// derivative of the distance at the minimising time t*, where t* is held fixed when it is an
/// interior minimum (the distance is stationary in t there) and moves with the event it sits on
/// otherwise (the throw t_e, the catch t_m = t_e + τ, the horizon's end t_m + H). The distance
/// at such a t* is differentiated by central differences of the full exchange. Where two
/// minima tie, the gradient is one of the two one-sided ones (s has a kink there).
struct SeparationEvaluation {
    bool ok = false;
    double value = 0.0;
    Eigen::Vector2d grad = Eigen::Vector2d::Zero();
};

/// Thrower − catcher distance at absolute time t for the throw (t_e, τ); nullopt when no throw.
std::optional<double> distance_at(const ExchangeProblem& p, double t_e, double tau, double t) {
    const ExchangeResult e = exchange(p, t_e, t_e + tau);
    if (!e.ok()) return std::nullopt;
    const double w = p.omega;
    const State rel = t <= e.t_m ? State(propagate(e.thrower_after, t - t_e, w) - catcher_state(p, t))
                                 : State(propagate(e.thrower_after, t - t_e, w) -
                                         propagate(e.catcher_after, t - e.t_m, w));
    return rel.head<3>().norm();
}

SeparationEvaluation separation(const ExchangeProblem& p, double t_e, double tau, double revs,
                                bool with_gradient) {
    SeparationEvaluation out;
    const ExchangeResult e = exchange(p, t_e, t_e + tau);
    if (!e.ok()) return out;
    const Approach a = min_thrower_catcher(p, e, revs);
    out.ok = true;
    out.value = a.distance;
    if (!with_gradient) return out;
    const double T = period(p.omega), H = revs * T, tol = 1e-9 * T;
    // t* = t_e·k_e + τ·k_τ + offset
    double k_e = 0.0, k_tau = 0.0, offset = a.t;
    if (std::abs(a.t - t_e) <= tol) {
        k_e = 1.0;
        offset = 0.0;
    } else if (std::abs(a.t - e.t_m) <= tol) {
        k_e = k_tau = 1.0;
        offset = 0.0;
    } else if (std::abs(a.t - (e.t_m + H)) <= tol) {
        k_e = k_tau = 1.0;
        offset = H;
    }
    const double h = 1e-7 * T;
    auto d = [&](double te, double ta) {
        return distance_at(p, te, ta, k_e * te + k_tau * ta + offset);
    };
    const auto e_hi = d(t_e + h, tau), e_lo = d(t_e - h, tau), t_hi = d(t_e, tau + h),
               t_lo = d(t_e, tau - h);
    if (e_hi && e_lo) out.grad[0] = (*e_hi - *e_lo) / (2.0 * h);
    if (t_hi && t_lo) out.grad[1] = (*t_hi - *t_lo) / (2.0 * h);
    return out;
}

/// The local program around a start point (paper §3) for solve_local (nlp.hpp): see
/// drift_stop_fitness in optimize.hpp. One fitness is one evaluate(), gradients included
/// (they cost nothing extra), so every point NLopt asks for costs one exchange evaluation.
class DriftStopNlp final : public NlpProblem {
  public:
    DriftStopNlp(const ExchangeProblem& p, Objective o, const SearchWindow& w)
        : p_(p), o_(o), w_(w), omega_(p.omega) {
        const Constants ct = thrower_constants(p), cc = catcher_constants(p);
        len_scale_ = length_scale(p); // not C4: the search must not depend on the time origin
        const Shape s0 = shape(ct - cc);
        switch (o) {
        case Objective::closest: obj_scale_ = 1.0 / (s0.A * s0.A + s0.B * s0.B + 1.0); break;
        case Objective::min_dv: {
            const double v = omega_ * len_scale_;
            obj_scale_ = 1.0 / (v * v);
            break;
        }
        case Objective::min_time: obj_scale_ = omega_; break;
        }
    }

    // evaluator_ refers to this object's own p_: a copy would refer to the original's
    DriftStopNlp(const DriftStopNlp&) = delete;
    DriftStopNlp& operator=(const DriftStopNlp&) = delete;
    DriftStopNlp(DriftStopNlp&&) = delete;
    DriftStopNlp& operator=(DriftStopNlp&&) = delete;
    ~DriftStopNlp() override = default;

    [[nodiscard]] std::size_t dim() const override { return 2; }
    [[nodiscard]] NlpBounds bounds() const override {
        return {{0.0, omega_ * w_.flight_lo},
                {omega_ * (w_.te_hi - w_.te_lo), omega_ * w_.flight_hi}};
    }
    [[nodiscard]] std::size_t n_eq() const override { return 1; }
    [[nodiscard]] std::size_t n_ineq() const override {
        return (w_.max_throw_speed ? 1 : 0) + (w_.min_separation ? 1 : 0);
    }
    [[nodiscard]] std::vector<double> tolerances() const override {
        std::vector<double> tol{nlp_c1_tol};
        if (w_.max_throw_speed) tol.push_back(nlp_speed_tol);
        if (w_.min_separation) tol.push_back(nlp_separation_tol);
        return tol;
    }
    [[nodiscard]] Fitness fitness(const double* x, bool) const override {
        return fitness_at(w_.te_lo + x[0] / omega_, x[1] / omega_);
    }

    /// The fitness at (t_e, τ), s; gradients in x = ω (t_e − t_e.lo, τ), always filled.
    [[nodiscard]] Fitness fitness_at(double t_e, double tau) const {
        const ThrowEvaluation ev = evaluator_(t_e, tau);
        const std::size_t n_ineq = this->n_ineq();
        Fitness fit;
        if (!ev.ok) {
            fit.f = penalty;
            fit.eq = {penalty};
            fit.ineq.assign(n_ineq, penalty);
            fit.grad_f.assign(2, 0.0);
            fit.grad_eq.assign(2, 0.0);
            fit.grad_ineq.assign(2 * n_ineq, 0.0);
            return fit;
        }
        fit.f = obj_scale_ * ev.value;
        fit.grad_f = {obj_scale_ * ev.d_value[0] / omega_, obj_scale_ * ev.d_value[1] / omega_};
        fit.eq = {ev.c1bar / len_scale_};
        fit.grad_eq = {ev.d_c1bar[0] / (omega_ * len_scale_),
                       ev.d_c1bar[1] / (omega_ * len_scale_)};
        if (w_.max_throw_speed) {
            const double v2 = *w_.max_throw_speed * *w_.max_throw_speed;
            fit.ineq.push_back(ev.speed2 / v2 - 1.0);
            fit.grad_ineq.push_back(ev.d_speed2[0] / (v2 * omega_));
            fit.grad_ineq.push_back(ev.d_speed2[1] / (v2 * omega_));
        }
        if (w_.min_separation) {
            const double d = *w_.min_separation;
            const SeparationEvaluation s = separation(p_, t_e, tau, w_.separation_revs, true);
            fit.ineq.push_back(1.0 - s.value / d); // s.ok: the throw exists (ev.ok)
            fit.grad_ineq.push_back(-s.grad[0] / (d * omega_));
            fit.grad_ineq.push_back(-s.grad[1] / (d * omega_));
        }
        return fit;
    }

    /// The solver's variables at (t_e, τ).
    [[nodiscard]] std::vector<double> to_x(double t_e, double tau) const {
        return {omega_ * (t_e - w_.te_lo), omega_ * tau};
    }

    [[nodiscard]] double len_scale() const { return len_scale_; }

  private:
    ExchangeProblem p_;
    Objective o_;
    SearchWindow w_;
    double omega_;
    double len_scale_ = 1.0, obj_scale_ = 1.0;
    ThrowEvaluator evaluator_{p_, o_};
};

struct Point {
    double t_e, tau;
    double value;
    bool feasible; // throw exists, within the speed limit and the separation bound
};

/// Everything the search needs about one problem, and its counters.
class Search {
  public:
    Search(const ExchangeProblem& p, Objective o, const SearchWindow& w)
        : p_(p), o_(o), w_(w), omega_(p.omega), period_(period(p.omega)),
          slices_(p), nlp_(p, o, w), evaluator_(p, o) {}

    [[nodiscard]] double c1_tolerance() const { return 1e-9 * nlp_.len_scale(); }

    ThrowEvaluation eval(double t_e, double tau) {
        ++evaluations;
        ++throw_evaluations;
        return evaluator_(t_e, tau);
    }

    /// The drift-stop residual g (drift_stop.hpp) on the slice of throw time t_e, as a function
    /// of u, and on the slice of flight time τ, as a function of t_e (slice.hpp); each call
    /// counts as an evaluation.
    auto flight_residual(double t_e) {
        return [this, g = slices_.at_throw(t_e)](double u) {
            ++evaluations;
            return g(u);
        };
    }
    auto throw_residual(double tau) {
        return [this, g = slices_.at(FlightTrig(omega_ * tau))](double t_e) {
            ++evaluations;
            return g(slices_.theta(t_e));
        };
    }

    [[nodiscard]] bool speed_ok(double speed2, double rel = 1e-9) const {
        if (!w_.max_throw_speed) return true;
        const double v = *w_.max_throw_speed;
        return speed2 <= v * v * (1.0 + rel);
    }

    /// Within the separation bound (to `rel`), or no bound; counts as an evaluation.
    [[nodiscard]] bool separation_ok(double t_e, double tau, double rel = 1e-9) {
        if (!w_.min_separation) return true;
        ++evaluations;
        const SeparationEvaluation s = separation(p_, t_e, tau, w_.separation_revs, false);
        return s.ok && s.value >= *w_.min_separation * (1.0 - rel);
    }

    Point make_point(double t_e, double tau) {
        const ThrowEvaluation ev = eval(t_e, tau);
        return {t_e, tau, ev.ok ? ev.value : std::numeric_limits<double>::infinity(),
                ev.ok && speed_ok(ev.speed2) && separation_ok(t_e, tau)};
    }

    /// Roots u of g at fixed t_e within the flight window, exactly (slice.hpp: g is
    /// α (1 − cos u) + β sin u + γ u sin u there, bracketed at two levels).
    std::vector<double> flights_at(double t_e) {
        const double u_lo = omega_ * w_.flight_lo, u_hi = omega_ * w_.flight_hi;
        // [lo, hi], but a flight of u = 0 is no flight (g(0) = 0 always)
        return flight_form_roots(slices_.at_throw(t_e), u_lo, u_hi, u_lo > 0.0, &evaluations);
    }

    /// Roots t_e of g at fixed τ within the throw-time window, exactly (slice.hpp): g is
    /// a + b sin θ + c cos θ + d θ on the slice, every root is bracketed between its extrema.
    std::vector<double> throws_at(double tau) {
        const SinLinear g = slices_.at(FlightTrig(omega_ * tau));
        // [lo, hi]: a root at a window edge counts
        std::vector<double> out;
        for (const double th : sin_linear_roots(g, slices_.theta(w_.te_lo),
                                                slices_.theta(w_.te_hi), true, &evaluations))
            out.push_back(std::clamp(slices_.time(th), w_.te_lo, w_.te_hi));
        return out;
    }

    /// The roots of the slice of throw time t_e within link_radians of u0, exactly: those of
    /// flights_at(t_e) that the walk along a branch may link to, found on that part of the
    /// slice only (its monotone pieces are bracketed the same way, and there are fewer of them).
    std::vector<double> flights_near(double t_e, double u0) {
        const double u_lo = omega_ * w_.flight_lo, u_hi = omega_ * w_.flight_hi;
        const double lo = std::max(u_lo, u0 - link_radians), hi = std::min(u_hi, u0 + link_radians);
        if (!(hi >= lo)) return {};
        // as in flights_at: u = 0 is no flight
        return flight_form_roots(slices_.at_throw(t_e), lo, hi, lo > u_lo || u_lo > 0.0,
                                 &evaluations);
    }

    /// The same on the slice of flight time τ: the roots t_e with ω |t_e − t_e0| < link_radians.
    std::vector<double> throws_near(double tau, double t_e0) {
        const SinLinear g = slices_.at(FlightTrig(omega_ * tau));
        const double th0 = slices_.theta(t_e0);
        const double lo = std::max(slices_.theta(w_.te_lo), th0 - link_radians),
                     hi = std::min(slices_.theta(w_.te_hi), th0 + link_radians);
        std::vector<double> out;
        if (!(hi >= lo)) return out;
        for (const double th : sin_linear_roots(g, lo, hi, true, &evaluations))
            out.push_back(std::clamp(slices_.time(th), w_.te_lo, w_.te_hi));
        return out;
    }

    /// The local minimum of the objective along the branch through q, near q, or nullopt where
    /// this one-dimensional refinement does not apply and SLSQP refines q instead: with a
    /// separation bound, where the walk leaves the window or a limit before the objective's
    /// derivative along the branch changes sign, or where the branch does not behave as one
    /// smooth curve over the walk (the value rises while the derivative says downhill).
    ///
    /// On C̄1 = 0, parametrised by s (Walk), the objective Φ(s) has the derivative
    ///   Φ'(s) = ∂Φ/∂s + ∂Φ/∂o · do/ds,   do/ds = −(∂C̄1/∂s)/(∂C̄1/∂o)
    /// (o the other coordinate; implicit differentiation), in closed form from evaluate()'s
    /// gradients. From q the walk steps downhill (a first step of T/256; each next one a quarter
    /// past the zero of the secant of Φ' through the last two points, at most 4 times the last
    /// and at most 8 slice spacings) until Φ' changes sign, then solves Φ' = 0 in that bracket by
    /// regula falsi (Illinois), to 1e-12 T in s. The values must fall at every step. A minimum
    /// and the maximum after it that both lie within one step are not seen: such minima are
    /// closer together than the slices resolve (docs/performance.md, "Why no branch is
    /// missed"). Each point costs a root on its
    /// slice (Newton from the walk's prediction) and one evaluate(), where an SLSQP point costs
    /// an evaluate() and NLopt's quadratic subproblem, and SLSQP zig-zags across C̄1 = 0.
    std::optional<Point> minimize_on_branch(const Point& q) {
        if (w_.min_separation) return std::nullopt; // SLSQP holds it with its Danskin gradient
        const ThrowEvaluation e0 = eval(q.t_e, q.tau);
        if (!e0.ok) return std::nullopt;
        Walk walk(*this, q, e0);
        // ∂C̄1/∂o, the implicit derivative's denominator, changes sign only across a fold of the
        // branch in s, where the parametrisation fails: a point beyond one is no bracket
        const int o_idx = walk.by_te() ? 1 : 0;
        auto same_side = [&](const ThrowEvaluation& e) {
            return (e.d_c1bar[o_idx] > 0.0) == (e0.d_c1bar[o_idx] > 0.0) && e.d_c1bar[o_idx] != 0.0;
        };
        const double d0 = walk.derivative(e0);
        if (!std::isfinite(d0)) return std::nullopt;
        if (d0 == 0.0) return q;
        const double dir = d0 < 0.0 ? 1.0 : -1.0;
        // [a, b] with Φ' downhill at a (a = 0: q) and not at b
        double a = 0.0, da = d0, b = 0.0, db = 0.0;
        Point pa = q, pb = q;
        double step = period_ / 256.0;
        bool bracketed = false;
        for (int k = 0; k < 40 && !bracketed; ++k) {
            b = a + dir * step;
            ThrowEvaluation eb;
            const std::optional<Point> r = walk.solve(b, &eb);
            if (!r) {
                // q at the window's edge with the branch leaving it downhill: a minimum on the
                // bound (the check along the branch confirms it)
                if (k == 0 && !active_bounds(q).empty() && !walk.solve(dir * 1e-7 * period_))
                    return q;
                // the branch leaves the window between a and b: its point on the edge is the
                // minimum if the objective still falls there, else Φ' = 0 is bracketed before it
                double se = 0.0;
                const std::optional<Point> e = walk.edge_between(a, b, &se, &eb);
                if (!e || !(e->value < pa.value) || !same_side(eb)) return std::nullopt;
                db = walk.derivative(eb);
                if (!std::isfinite(db)) return std::nullopt;
                if (db * dir < 0.0) return e;
                b = se;
                pb = *e;
                bracketed = true;
                break;
            }
            db = walk.derivative(eb);
            if (!std::isfinite(db) || !same_side(eb)) return std::nullopt;
            pb = *r;
            if (db * dir >= 0.0) {
                bracketed = true;
            } else {
                if (!(r->value < pa.value)) return std::nullopt; // not one smooth branch
                // the next step: past the zero of the secant of Φ' through a and b by a quarter,
                // at most 4 times this step and at most 8 slice spacings
                double next = 2.0 * step;
                if (std::abs(db) < std::abs(da))
                    next = std::clamp(1.25 * std::abs(b - a) * db / (da - db), 0.5 * step, 4.0 * step);
                next = std::min(next, 8.0 * period_ / 48.0);
                a = b;
                da = db;
                pa = *r;
                step = next;
            }
        }
        if (!bracketed) return std::nullopt;
        if (db == 0.0) return pb;
        // Illinois: regula falsi, halving the kept end's Φ' when the same end is kept twice
        const double tol = 1e-12 * period_;
        int kept = 0;
        for (int k = 0; k < 60 && std::abs(b - a) > tol; ++k) {
            double s = b - db * (b - a) / (db - da);
            if (!(s > std::min(a, b) && s < std::max(a, b))) s = 0.5 * (a + b);
            ThrowEvaluation es;
            const std::optional<Point> r = walk.solve(s, &es);
            if (!r) return std::nullopt;
            const double ds = walk.derivative(es);
            if (!std::isfinite(ds) || !same_side(es)) return std::nullopt;
            if (ds == 0.0) return r;
            if ((ds < 0.0) == (da < 0.0)) {
                a = s;
                da = ds;
                pa = *r;
                if (kept == -1) db *= 0.5;
                kept = -1;
            } else {
                b = s;
                db = ds;
                pb = *r;
                if (kept == 1) da *= 0.5;
                kept = 1;
            }
        }
        return pa.value <= pb.value ? pa : pb;
    }

    /// Refines a start point along its branch (minimize_on_branch) or, where that does not
    /// apply, with SLSQP, then projects it onto C̄1 = 0; either result is then checked along
    /// the branch.
    std::optional<Point> refine(const Point& start) {
        ++local_solves;
        if (const std::optional<Point> b = minimize_on_branch(start)) {
            ++on_branch;
            const Point v = descend_to_minimum(*b);
            if (v.value < b->value) ++corrected;
            return v;
        }
        const NlpResult r = solve_local(nlp_, nlp_.to_x(start.t_e, start.tau), LocalOptions{});
        evaluations += static_cast<std::size_t>(r.evaluations);
        throw_evaluations += static_cast<std::size_t>(r.evaluations);
        // x → times loses the last bit: snap onto the window, then onto C̄1 = 0
        double t_e = std::clamp(w_.te_lo + r.x[0] / omega_, w_.te_lo, w_.te_hi);
        double tau = std::clamp(r.x[1] / omega_, w_.flight_lo, w_.flight_hi);
        project(t_e, tau);
        std::optional<Point> q = accept(t_e, tau);
        if (!q) return std::nullopt;
        // NLopt 2.7.1's SLSQP can stop at a point that is not a local minimum: check along C̄1 = 0
        // and walk downhill if it is not.
        const Point v = descend_to_minimum(*q);
        if (v.value < q->value) ++corrected;
        return v;
    }

    /// The point if it is feasible and inside the window (a last-bit excursion is snapped);
    /// its evaluation, gradients included, in *out when given.
    std::optional<Point> accept(double t_e, double tau, ThrowEvaluation* out = nullptr) {
        const double tol = 1e-9 * period_;
        if (t_e < w_.te_lo - tol || t_e > w_.te_hi + tol || tau < w_.flight_lo - tol ||
            tau > w_.flight_hi + tol)
            return std::nullopt;
        t_e = std::clamp(t_e, w_.te_lo, w_.te_hi);
        tau = std::clamp(tau, w_.flight_lo, w_.flight_hi);
        const ThrowEvaluation ev = eval(t_e, tau);
        if (!ev.ok || !speed_ok(ev.speed2) || !separation_ok(t_e, tau)) return std::nullopt;
        // C̄1 = 0 to roundoff, allowing for the resolution of t_e as a double
        const double ulp = std::nextafter(std::abs(t_e), INFINITY) - std::abs(t_e);
        if (!(std::abs(ev.c1bar) <= c1_tolerance() + 4.0 * ulp * ev.d_c1bar.cwiseAbs().sum()))
            return std::nullopt;
        if (out) *out = ev;
        return Point{t_e, tau, ev.value, true};
    }

    /// descend() repeated from where it stops until it stops where it started: a walk that ends
    /// at the window, at a jump of branch or at golden section's end is checked again from
    /// there, with the branch's tangent taken anew (at most 32 walks).
    Point descend_to_minimum(const Point& q) {
        Point p = q;
        for (int k = 0; k < 32; ++k) {
            const Point r = descend(p);
            if (!(r.value < p.value)) break;
            p = r;
        }
        return p;
    }

    /// The branch of C̄1 = 0 through q, parametrised by s: the branch is parametrised by t_e
    /// (s = t_e − q.t_e) or by τ (s = τ − q.τ), whichever it is steeper in at q; the other
    /// coordinate follows by root finding on the slice of that s.
    class Walk {
      public:
        Walk(Search& search, const Point& q, const ThrowEvaluation& ev)
            : s_(search), q_(q), by_te_(std::abs(ev.d_c1bar[1]) >= std::abs(ev.d_c1bar[0])),
              slope_(by_te_ ? -ev.d_c1bar[0] / ev.d_c1bar[1] : -ev.d_c1bar[1] / ev.d_c1bar[0]),
              known_{{0.0, by_te_ ? search.omega_ * q.tau : 0.0}} {}

        /// Parametrised by t_e (else by τ).
        [[nodiscard]] bool by_te() const { return by_te_; }

        /// The point of the branch at s, if the branch goes on to s inside the window and the
        /// limits; its evaluation in *ev when given.
        std::optional<Point> solve(double s, ThrowEvaluation* ev = nullptr) {
            const double omega = s_.omega_;
            double t_e = q_.t_e, tau = q_.tau, x;
            const double x0 = predict(s);
            // Newton from the prediction on the slice's closed form first (a few evaluations),
            // then solve_near's bracketing, then the slice's roots near the prediction
            if (by_te_) {
                t_e += s;
                if (const auto r = flight_form_root_near(s_.slices_.at_throw(t_e), x0, near_reach,
                                                         &s_.evaluations)) {
                    x = *r;
                } else if (!solve_near(s_.flight_residual(t_e), x0, x) &&
                           !nearest(s_.flights_near(t_e, x0), x0, x)) {
                    return std::nullopt;
                }
                tau = x / omega;
            } else {
                tau += s;
                const double th = s_.slices_.theta(t_e);
                auto gt = [&, g = s_.throw_residual(tau)](double y) { return g(t_e + y / omega); };
                if (const auto r = sin_linear_root_near(s_.slices_.at(FlightTrig(omega * tau)),
                                                        th + x0, near_reach, &s_.evaluations)) {
                    x = *r - th;
                } else if (!solve_near(gt, x0, x)) {
                    std::vector<double> ys;
                    for (const double r : s_.throws_near(tau, t_e + x0 / omega))
                        ys.push_back(omega * (r - t_e));
                    if (!nearest(ys, x0, x)) return std::nullopt;
                }
                t_e += x / omega;
            }
            std::optional<Point> r = s_.accept(t_e, tau, ev);
            if (r) known_.emplace_back(s, x);
            return r;
        }

        /// Where the branch leaves the window between s = a (on it, inside) and s = b: the
        /// point on the window's edge, exactly, from the slice of that edge, with its s in *s_end
        /// and its evaluation in *ev; nullopt when the branch does not cross an edge there
        /// (it ends at a limit or at a fold instead).
        std::optional<Point> edge_between(double a, double b, double* s_end, ThrowEvaluation* ev) {
            const SearchWindow& w = s_.w_;
            const double omega = s_.omega_;
            const double s_lo = std::min(a, b), s_hi = std::max(a, b);
            // the parameter's own bound
            const double base = by_te_ ? q_.t_e : q_.tau;
            const double p_lo = by_te_ ? w.te_lo : w.flight_lo, p_hi = by_te_ ? w.te_hi : w.flight_hi;
            for (const double edge : {p_lo, p_hi}) {
                const double se = edge - base;
                if (se > s_lo && se < s_hi) {
                    if (auto r = solve(se, ev)) {
                        *s_end = se;
                        return r;
                    }
                }
            }
            // the other coordinate's bound: the roots of the edge's slice with s in (a, b), the
            // one nearest a
            std::optional<Point> best;
            double best_d = INFINITY;
            auto consider = [&](double t_e, double tau) {
                const double se = by_te_ ? t_e - q_.t_e : tau - q_.tau;
                if (!(se >= s_lo && se <= s_hi) || !(std::abs(se - a) < best_d)) return;
                ThrowEvaluation e;
                if (auto r = s_.accept(t_e, tau, &e)) {
                    best = r;
                    best_d = std::abs(se - a);
                    *s_end = se;
                    if (ev) *ev = e;
                }
            };
            if (by_te_) {
                for (const double tau : {w.flight_lo, w.flight_hi}) {
                    if (!(tau > 0.0)) continue;
                    const SinLinear g = s_.slices_.at(FlightTrig(omega * tau));
                    for (const double th :
                         sin_linear_roots(g, s_.slices_.theta(q_.t_e + s_lo),
                                          s_.slices_.theta(q_.t_e + s_hi), true, &s_.evaluations))
                        consider(std::clamp(s_.slices_.time(th), w.te_lo, w.te_hi), tau);
                }
            } else {
                for (const double t_e : {w.te_lo, w.te_hi}) {
                    const double u_lo = omega * std::max(w.flight_lo, q_.tau + s_lo),
                                 u_hi = omega * std::min(w.flight_hi, q_.tau + s_hi);
                    if (!(u_hi >= u_lo) || !(u_hi > 0.0)) continue;
                    for (const double u : flight_form_roots(s_.slices_.at_throw(t_e), u_lo, u_hi,
                                                            u_lo > 0.0, &s_.evaluations))
                        consider(t_e, u / omega);
                }
            }
            return best;
        }

        /// The objective's derivative along the branch, d value / ds, from an evaluation on it.
        [[nodiscard]] double derivative(const ThrowEvaluation& ev) const {
            return by_te_ ? ev.d_value[0] - ev.d_value[1] * ev.d_c1bar[0] / ev.d_c1bar[1]
                         : ev.d_value[1] - ev.d_value[0] * ev.d_c1bar[1] / ev.d_c1bar[0];
        }

      private:
        // Where the prediction is too far off for solve_near, the slice's exact roots stand in:
        // the one nearest the prediction, within link_radians (else the branch has ended), found
        // on that stretch of the slice alone (flights_near, throws_near).
        static bool nearest(const std::vector<double>& roots, double x0, double& x) {
            double d = link_radians;
            bool found = false;
            for (const double r : roots)
                if (std::abs(r - x0) < d) {
                    d = std::abs(r - x0);
                    x = r;
                    found = true;
                }
            return found;
        }
        // The other coordinate is first predicted along the branch's tangent at q, so that
        // solve_near's short reach (1.3e-4 rad) follows the branch over long steps too. The
        // points of the branch solved so far are (s, the other coordinate: u on slices of
        // constant t_e, ω (t_e − q.t_e) on slices of constant τ). Past the first steps the
        // prediction is the secant through the two solved points nearest s, which is far better
        // than q's tangent where the walk has gone far (the bisection for a branch's end).
        [[nodiscard]] double predict(double s) const {
            if (known_.size() < 3) return known_.front().second + s_.omega_ * slope_ * s;
            std::size_t i1 = 0, i2 = 1;
            if (std::abs(known_[i2].first - s) < std::abs(known_[i1].first - s)) std::swap(i1, i2);
            for (std::size_t i = 2; i < known_.size(); ++i) {
                const double d = std::abs(known_[i].first - s);
                if (d < std::abs(known_[i1].first - s)) {
                    i2 = i1;
                    i1 = i;
                } else if (d < std::abs(known_[i2].first - s)) {
                    i2 = i;
                }
            }
            const auto [s1, x1] = known_[i1];
            const auto [s2, x2] = known_[i2];
            return x1 + (x1 - x2) / (s1 - s2) * (s - s1);
        }

        Search& s_;
        Point q_;
        bool by_te_;
        double slope_;
        std::vector<std::pair<double, double>> known_;
    };

    /// One-dimensional descent along the branch through q (Walk), from steps of 1e-7 T.
    Point descend(const Point& q) {
        const ThrowEvaluation ev = eval(q.t_e, q.tau);
        Walk walk(*this, q, ev);
        auto solve = [&](double s) { return walk.solve(s); };
        // at(s) once per s: the walk asks again for points it has (its first steps, the ends of
        // the bisection and of the golden section)
        std::vector<std::pair<double, std::optional<Point>>> seen;
        auto at = [&](double s) -> std::optional<Point> {
            for (const auto& [t, r] : seen)
                if (t == s) return r;
            seen.emplace_back(s, solve(s));
            return seen.back().second;
        };
        auto value = [&](double s) {
            const auto r = at(s);
            return r ? r->value : std::numeric_limits<double>::infinity();
        };
        const double h = 1e-7 * period_, f0 = q.value;
        const double margin = 1e-13 * (1.0 + std::abs(f0));
        double dir = 0.0;
        if (value(h) < f0 - margin) dir = 1.0;
        else if (value(-h) < f0 - margin) dir = -1.0;
        if (dir == 0.0) return q; // verified: no better neighbour on the branch
        // Walk downhill with doubling steps until the value rises or the branch ends (it ends
        // at the latest a window length away).
        const double reach = std::max(w_.te_hi - w_.te_lo, w_.flight_hi - w_.flight_lo);
        double a = 0.0, b = dir * h, fb = value(b);
        double step = h;
        for (int k = 0; k < 80 && std::abs(b) <= reach; ++k) {
            step *= 2.0;
            const double c = b + dir * step, fc = value(c);
            if (!(fc < fb)) {
                if (std::isinf(fc)) {
                    // the branch leaves the window or the speed limit: find where, by bisection
                    double lo = b, hi = c;
                    for (int i = 0; i < 60 && std::abs(hi - lo) > 1e-10 * period_; ++i) {
                        const double m = 0.5 * (lo + hi);
                        (std::isinf(value(m)) ? hi : lo) = m;
                    }
                    if (value(lo) < fb) b = lo;
                    const auto r = at(b);
                    return r && r->value < q.value ? *r : q;
                }
                // minimum bracketed in [a, c]: golden section
                const double s = golden_section_min(value, std::min(a, c), std::max(a, c),
                                                    1e-8 * period_, 80);
                const auto r = at(s);
                return r && r->value < q.value ? *r : q;
            }
            a = b;
            b = c;
            fb = fc;
        }
        const auto r = at(b);
        return r && r->value < q.value ? *r : q;
    }

    /// Moves (t_e, τ) onto g = 0: in τ at fixed t_e, or, on a flight-time bound, in t_e.
    void project(double& t_e, double& tau) {
        const double tol = 1e-9 * period_;
        const bool on_tau_bound =
            std::abs(tau - w_.flight_lo) <= tol || std::abs(tau - w_.flight_hi) <= tol;
        double x;
        // Newton on the slice's closed form first, as in descend, then solve_near's brackets
        if (!on_tau_bound) {
            if (const auto r = flight_form_root_near(slices_.at_throw(t_e), omega_ * tau,
                                                     near_reach, &evaluations)) {
                tau = *r / omega_;
                return;
            }
            if (solve_near(flight_residual(t_e), omega_ * tau, x)) {
                tau = x / omega_;
                return;
            }
        }
        const double th = slices_.theta(t_e);
        if (const auto r = sin_linear_root_near(slices_.at(FlightTrig(omega_ * tau)), th,
                                                near_reach, &evaluations)) {
            t_e += (*r - th) / omega_;
            return;
        }
        auto gt = throw_residual(tau);
        if (solve_near([&](double y) { return gt(t_e + y / omega_); }, 0.0, x)) t_e += x / omega_;
    }

    /// solve_near's reach, and the Newton iteration's that stands in for it, rad.
    static constexpr double near_reach = 1.3e-4;

    /// A zero of f near x0 (within 1.3e-4 rad), bracketed by widening steps.
    template <class F> static bool solve_near(F&& f, double x0, double& root) {
        const double f0 = f(x0);
        if (!std::isfinite(f0)) return false;
        if (f0 == 0.0) {
            root = x0;
            return true;
        }
        double h = 1e-12;
        for (int k = 0; k < 10; ++k, h *= 8.0) { // 1e-12 ... 1.3e-4 rad
            for (const double b : {x0 - h, x0 + h}) {
                const double fb = f(b);
                if ((fb < 0.0) != (f0 < 0.0)) {
                    const double lo = std::min(x0, b), hi = std::max(x0, b);
                    const auto r = refine_bracket(f, lo, hi, lo == x0 ? f0 : fb, lo == x0 ? fb : f0);
                    if (!r) return false; // f turned non-finite in the bracket
                    root = *r;
                    return true;
                }
            }
        }
        return false;
    }

    std::vector<std::string> active_bounds(const Point& q) const {
        std::vector<std::string> out;
        const double tol = 1e-10 * period_; // a refined point on a bound sits on it exactly
        if (std::abs(q.t_e - w_.te_lo) <= tol) out.emplace_back("t_e.lo");
        if (std::abs(q.t_e - w_.te_hi) <= tol) out.emplace_back("t_e.hi");
        if (std::abs(q.tau - w_.flight_lo) <= tol) out.emplace_back("flight_time.lo");
        if (std::abs(q.tau - w_.flight_hi) <= tol) out.emplace_back("flight_time.hi");
        return out;
    }

    std::size_t evaluations = 0;
    std::size_t throw_evaluations = 0; ///< of those, full throws (evaluate(), SLSQP's points)
    std::size_t local_solves = 0;
    std::size_t on_branch = 0; ///< local solves done by minimize_on_branch, not SLSQP
    std::size_t corrected = 0; ///< refined points improved by the descent along the branch
    const ExchangeProblem& p_;
    Objective o_;
    SearchWindow w_;
    double omega_, period_;
    DriftStopSlices slices_;
    DriftStopNlp nlp_;
    ThrowEvaluator evaluator_;
};

/// Samples of one family of slices, linked into branches: next[i] / prev[i] index samples.
struct Family {
    std::vector<Point> points;
    std::vector<std::vector<std::size_t>> slices; // indices into points, sorted along the slice
    std::vector<long> next, prev;
    std::size_t branches = 0;
};

/// Links each sample to the nearest sample of the next slice (mutually nearest, within
/// link_radians of the coordinate `along` measures).
template <class Along> void link(Family& f, Along&& along) {
    f.next.assign(f.points.size(), -1);
    f.prev.assign(f.points.size(), -1);
    for (std::size_t s = 0; s + 1 < f.slices.size(); ++s) {
        const auto& a = f.slices[s];
        const auto& b = f.slices[s + 1];
        auto nearest = [&](double x, const std::vector<std::size_t>& in) {
            long best = -1;
            double d = link_radians;
            for (const std::size_t j : in) {
                const double dj = std::abs(along(f.points[j]) - x);
                if (dj < d) {
                    d = dj;
                    best = static_cast<long>(j);
                }
            }
            return best;
        };
        for (const std::size_t i : a) {
            const long j = nearest(along(f.points[i]), b);
            if (j < 0) continue;
            if (nearest(along(f.points[static_cast<std::size_t>(j)]), a) != static_cast<long>(i))
                continue;
            f.next[i] = j;
            f.prev[static_cast<std::size_t>(j)] = static_cast<long>(i);
        }
    }
    f.branches = 0;
    for (std::size_t i = 0; i < f.points.size(); ++i)
        if (f.prev[i] < 0) ++f.branches;
}

/// Feasible samples no worse than their feasible neighbours along their branch.
void local_minima(const Family& f, std::vector<Point>& out) {
    for (std::size_t i = 0; i < f.points.size(); ++i) {
        const Point& q = f.points[i];
        if (!q.feasible) continue;
        bool minimum = true;
        for (const long j : {f.next[i], f.prev[i]}) {
            if (j < 0) continue;
            const Point& n = f.points[static_cast<std::size_t>(j)];
            if (n.feasible && n.value < q.value) minimum = false;
        }
        if (minimum) out.push_back(q);
    }
}

/// Numbers in messages: 10 significant digits.
std::string num(double v) { return fmt::format("{:.10g}", v); }

} // namespace

Fitness drift_stop_fitness(const ExchangeProblem& p, Objective o, const SearchWindow& w,
                           double t_e, double flight_time) {
    validate(p);
    validate(w);
    return DriftStopNlp(p, o, w).fitness_at(t_e, flight_time);
}

OptimizeResult optimize(const ExchangeProblem& p, Objective o, const SearchWindow& w) {
    validate(p);
    validate(w);
    for (const double len : {w.te_hi - w.te_lo, w.flight_hi - w.flight_lo})
        if (len > max_window_periods * period(p.omega))
            throw std::invalid_argument("optimize: window: longer than " +
                                        std::to_string(static_cast<int>(max_window_periods)) +
                                        " periods");
    OptimizeResult res;
    res.objective = o;
    res.window = w;
    if (in_plane_coincident(p)) {
        res.status = OptimizeStatus::degenerate;
        res.reason = coincident_reason;
        return res;
    }
    Search search(p, o, w);
    const double T = period(p.omega);

    // min-time without a positive lower bound on τ or a speed limit: where the two satellites
    // pass each other along-track, ever shorter flights stop the drift (|δv| ~ 1/τ).
    if (o == Objective::min_time && w.flight_lo == 0.0 && !w.max_throw_speed) {
        auto dx = [&](double t) { return catcher_state(p, t)[0] - thrower_state(p, t)[0]; };
        std::vector<double> pass;
        // level along-track at t_e.lo to roundoff of positions of size L: a pass there,
        // whether or not dx changes sign afterwards (min_time_sees_a_pass_at_the_window_start)
        if (std::abs(dx(w.te_lo)) <= 1e-12 * length_scale(p)) pass.push_back(w.te_lo);
        else pass = find_roots(dx, RootWindow{w.te_lo, w.te_hi, true}, T / 256.0, 1, &search.evaluations);
        if (!pass.empty()) {
            res.status = OptimizeStatus::no_minimum;
            res.reason = "no minimum: at t_e = " + num(pass.front()) +
                         " s the satellites pass each other along-track, so flights as short as "
                         "you like stop the drift (with |dv| growing like 1/flight time)" +
                         std::string(w.min_separation ? " and whether such throws keep min_separation is "
                                                        "not decided"
                                                      : "") +
                         "; bound search.flight_time from below or set search.max_throw_speed";
            res.evaluations = search.evaluations;
            res.throw_evaluations = search.throw_evaluations;
            return res;
        }
    }

    // Slices of constant t_e (window edges included) and of constant τ, each solved exactly
    // (slice.hpp): no grid along a slice.
    Family by_te, by_tau;
    const double le = w.te_hi - w.te_lo, lt = w.flight_hi - w.flight_lo;
    const auto ne = static_cast<std::size_t>(std::max(24.0, std::ceil(48.0 * le / T)));
    const auto nt = static_cast<std::size_t>(std::max(24.0, std::ceil(48.0 * lt / T)));
    for (std::size_t i = 0; i <= ne; ++i) {
        const double t_e = i == ne ? w.te_hi : w.te_lo + le * static_cast<double>(i) / ne;
        std::vector<std::size_t> slice;
        for (const double u : search.flights_at(t_e)) {
            slice.push_back(by_te.points.size());
            by_te.points.push_back(search.make_point(t_e, u / p.omega));
        }
        by_te.slices.push_back(std::move(slice));
    }
    for (std::size_t j = 0; j <= nt; ++j) {
        const double tau = j == nt ? w.flight_hi : w.flight_lo + lt * static_cast<double>(j) / nt;
        if (!(tau > 0.0)) continue;
        std::vector<std::size_t> slice;
        for (const double t_e : search.throws_at(tau)) {
            slice.push_back(by_tau.points.size());
            by_tau.points.push_back(search.make_point(t_e, tau));
        }
        by_tau.slices.push_back(std::move(slice));
    }
    link(by_te, [&](const Point& q) { return p.omega * q.tau; });
    link(by_tau, [&](const Point& q) { return p.omega * q.t_e; });
    res.branches = by_te.branches;

    std::vector<Point> starts;
    local_minima(by_te, starts);
    local_minima(by_tau, starts);
    for (const auto* f : {&by_te, &by_tau})
        for (const Point& q : f->points) res.samples += q.feasible ? 1 : 0;

    // Refine each start, best first.
    std::sort(starts.begin(), starts.end(),
              [](const Point& a, const Point& b) { return a.value < b.value; });
    std::vector<Point> found;
    // Starts are refined best sample first. A window of one period has up to ~12 starts (the
    // 360 random windows of optimize_test); paper-3 has 5 in one period, 14 in 2, 31 in 4, and
    // from 5 periods on the cap binds: only the 32 best samples are refined and the list of
    // local optima is incomplete. A start costs 5-20 points along its branch (10-100 SLSQP
    // points where SLSQP refines it) and a descent. With 2,
    // optimize_test's brute-force and time-shift tests fail.
    constexpr std::size_t max_starts = 32;
    for (std::size_t i = 0; i < starts.size() && i < max_starts; ++i) {
        // A sample is exactly on C̄1 = 0: should its refinement fail, the walk along the branch
        // from the sample itself stands in.
        auto r = search.refine(starts[i]);
        found.push_back(r && r->value <= starts[i].value ? *r : search.descend_to_minimum(starts[i]));
    }

    if (found.empty()) {
        res.status = OptimizeStatus::infeasible;
        res.reason = "no throw in the window stops the relative drift";
        if (w.max_throw_speed) res.reason += " within |dv| <= " + num(*w.max_throw_speed) + " m/s";
        if (w.min_separation)
            res.reason += std::string(w.max_throw_speed ? " and" : "") +
                          " keeping the satellites at least " + num(*w.min_separation) + " m apart (over " +
                          num(w.separation_revs) + " revolutions after the catch)";
        res.evaluations = search.evaluations;
        res.throw_evaluations = search.throw_evaluations;
        return res;
    }
    std::sort(found.begin(), found.end(),
              [](const Point& a, const Point& b) { return a.value < b.value; });
    std::vector<Point> distinct;
    for (const Point& q : found) {
        bool seen = false;
        for (const Point& d : distinct)
            if (std::abs(d.t_e - q.t_e) <= 1e-5 * T && std::abs(d.tau - q.tau) <= 1e-5 * T)
                seen = true;
        if (!seen) distinct.push_back(q);
    }
    for (const Point& q : distinct) {
        Optimum opt;
        opt.exchange = exchange(p, q.t_e, q.t_e + q.tau);
        // verified once more on the full exchange, as returned
        if (!opt.exchange.ok() ||
            !(std::abs(opt.exchange.relative[0]) <=
              search.c1_tolerance() + c1bar_time_resolution(p, opt.exchange)))
            continue;
        const double sep =
            w.min_separation ? min_thrower_catcher(p, opt.exchange, w.separation_revs).distance : 0.0;
        if (w.min_separation && !(sep >= *w.min_separation * (1.0 - 1e-9))) continue;
        opt.value = q.value;
        opt.constraint_violation = std::abs(opt.exchange.relative[0]);
        opt.active_bounds = search.active_bounds(q);
        if (w.max_throw_speed &&
            std::abs(opt.exchange.thrown.dv.norm() - *w.max_throw_speed) <= 1e-7 * *w.max_throw_speed)
            opt.active_bounds.emplace_back("max_throw_speed");
        if (w.min_separation && std::abs(sep - *w.min_separation) <= 1e-7 * *w.min_separation)
            opt.active_bounds.emplace_back("min_separation");
        res.optima.push_back(std::move(opt));
    }
    if (res.optima.empty()) {
        res.status = OptimizeStatus::infeasible;
        res.reason = "no throw in the window stops the relative drift to the required precision";
    }
    res.evaluations = search.evaluations;
    res.throw_evaluations = search.throw_evaluations;
    res.local_solves = search.local_solves;
    res.slsqp_solves = search.local_solves - search.on_branch;
    res.corrected = search.corrected;
    return res;
}

} // namespace massx
