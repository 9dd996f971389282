#include "massx/optimize.hpp"

#include "massx/implicit_curve.hpp"
#include "massx/nlp.hpp"
#include "massx/slice.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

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
    if (w.max_miss_sensitivity && (!std::isfinite(*w.max_miss_sensitivity) || !(*w.max_miss_sensitivity > 0.0)))
        bad("max_miss_sensitivity must be positive and finite");
    if (!(w.separation_revs > 0.0) || !(w.separation_revs <= max_safety_revs))
        bad(fmt::format("the separation horizon must be in (0, {}] revolutions, got {}", max_safety_revs,
                        w.separation_revs));
    if (w.closest_target && (!std::isfinite(w.closest_target->A) || !std::isfinite(w.closest_target->B) ||
                             !(w.closest_target->A >= 0.0) || !(w.closest_target->B >= 0.0)))
        bad(fmt::format("closest_target: A and B must be finite and >= 0, got {}, {}", w.closest_target->A,
                        w.closest_target->B));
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
/// The sizes closest measures from: the target's, else those of the initial relative orbit dc0.
ShapeTarget closest_sizes(const Constants& dc0, const std::optional<ShapeTarget>& target) {
    if (target) return *target;
    const Shape s = shape(dc0);
    return {s.A, s.B};
}

class ThrowEvaluator {
  public:
    ThrowEvaluator(const ExchangeProblem& p, Objective o, const std::optional<ShapeTarget>& target = {})
        : p_(p), o_(o), dc0_(thrower_constants(p) - catcher_constants(p)) {
        const double m = p.payload_mass;
        mu_ = m / (p.catcher.mass + m);
        kick_ = m / p.thrower.mass + mu_;
        if (o == Objective::closest) s0_ = closest_sizes(dc0_, target);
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
    ShapeTarget s0_{};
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

/// σ_max(Φ_rv(τ)), m per m/s: the miss sensitivity search.max_miss_sensitivity bounds (it does
/// not depend on δv).
double miss_per_dv(double omega, double tau) { return throw_conditioning(tau, omega, Vec3::Zero()).miss_per_dv; }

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
        const ShapeTarget s0 = closest_sizes(ct - cc, w.closest_target);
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
        return (w_.max_throw_speed ? 1 : 0) + (w_.min_separation ? 1 : 0) + (w_.max_miss_sensitivity ? 1 : 0);
    }
    [[nodiscard]] std::vector<double> tolerances() const override {
        std::vector<double> tol{nlp_c1_tol};
        if (w_.max_throw_speed) tol.push_back(nlp_speed_tol);
        if (w_.min_separation) tol.push_back(nlp_separation_tol);
        if (w_.max_miss_sensitivity) tol.push_back(nlp_speed_tol);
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
        if (w_.max_miss_sensitivity) {
            const double k = *w_.max_miss_sensitivity;
            fit.ineq.push_back(miss_per_dv(omega_, tau) / k - 1.0);
            fit.grad_ineq.push_back(0.0);
            fit.grad_ineq.push_back(miss_per_dv_rate(tau, omega_) / (k * omega_));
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
    ThrowEvaluator evaluator_{p_, o_, w_.closest_target};
};

/// A sample or a refined point: x = t_e (absolute s), y = τ (s); feasible when the throw exists
/// within the speed limit and the separation bound.
using Point = CurvePoint;

/// The drift-stop curve C̄1(t_e, τ) = 0 over the window, for the walker (implicit_curve.hpp),
/// with the search's counters: x = t_e, y = τ, the unit the period, σ radians. On slices of
/// constant t_e, σ = u = ωτ (the flight form's variable: origin 0); on slices of constant τ,
/// σ = ω (t_e − origin) = θ(t_e) − θ(origin) (the slice's SinLinear in θ).
class DriftStopCurve {
  public:
    DriftStopCurve(const ExchangeProblem& p, Objective o, const SearchWindow& w)
        : p_(p), w_(w), omega_(p.omega), period_(period(p.omega)), slices_(p), nlp_(p, o, w),
          evaluator_(p, o, w.closest_target) {}

    [[nodiscard]] double c1_tolerance() const { return 1e-9 * nlp_.len_scale(); }
    [[nodiscard]] const DriftStopNlp& nlp() const { return nlp_; }
    [[nodiscard]] const SearchWindow& window() const { return w_; }

    [[nodiscard]] CurveDomain domain() const {
        return {w_.te_lo, w_.te_hi, w_.flight_lo, w_.flight_hi, period_, omega_, link_radians};
    }

    /// The full throw at (t_e, τ), counted.
    ThrowEvaluation eval(double t_e, double tau) {
        ++evaluations;
        ++throw_evaluations;
        return evaluator_(t_e, tau);
    }

    CurveEval evaluate(double t_e, double tau) { return as_curve(eval(t_e, tau)); }

    static CurveEval as_curve(const ThrowEvaluation& ev) {
        return {ev.ok, ev.c1bar, ev.value, ev.d_c1bar, ev.d_value};
    }

    [[nodiscard]] bool speed_ok(double speed2, double rel = 1e-9) const {
        if (!w_.max_throw_speed) return true;
        const double v = *w_.max_throw_speed;
        return speed2 <= v * v * (1.0 + rel);
    }

    /// Within the miss-sensitivity bound (to `rel`), or no bound.
    [[nodiscard]] bool sensitivity_ok(double tau, double rel = 1e-9) const {
        return !w_.max_miss_sensitivity || miss_per_dv(omega_, tau) <= *w_.max_miss_sensitivity * (1.0 + rel);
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
                ev.ok && speed_ok(ev.speed2) && sensitivity_ok(tau) && separation_ok(t_e, tau)};
    }

    /// The point if it is feasible and inside the window (a last-bit excursion is snapped);
    /// its evaluation, gradients included, in *out when given.
    std::optional<Point> accept(double t_e, double tau, CurveEval* out = nullptr) {
        const double tol = 1e-9 * period_;
        if (t_e < w_.te_lo - tol || t_e > w_.te_hi + tol || tau < w_.flight_lo - tol ||
            tau > w_.flight_hi + tol)
            return std::nullopt;
        t_e = std::clamp(t_e, w_.te_lo, w_.te_hi);
        tau = std::clamp(tau, w_.flight_lo, w_.flight_hi);
        const ThrowEvaluation ev = eval(t_e, tau);
        if (!ev.ok || !speed_ok(ev.speed2) || !sensitivity_ok(tau) || !separation_ok(t_e, tau))
            return std::nullopt;
        // C̄1 = 0 to roundoff, allowing for the resolution of t_e as a double
        const double ulp = std::nextafter(std::abs(t_e), INFINITY) - std::abs(t_e);
        if (!(std::abs(ev.c1bar) <= c1_tolerance() + 4.0 * ulp * ev.d_c1bar.cwiseAbs().sum()))
            return std::nullopt;
        if (out) *out = as_curve(ev);
        return Point{t_e, tau, ev.value, true};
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
    std::vector<double> throws_at(double tau) { return throws_in(tau, w_.te_lo, w_.te_hi); }

    // The slices for the walker (implicit_curve.hpp). Each residual call counts as an
    // evaluation, and so does each point of a closed form's root finding.

    template <CurveAxis A> [[nodiscard]] double origin(double other) const {
        return A == CurveAxis::x ? 0.0 : other;
    }

    template <CurveAxis A>
    std::optional<double> root_near(double at, double origin, double sigma0, double reach) {
        if constexpr (A == CurveAxis::x) {
            return flight_form_root_near(slices_.at_throw(at), sigma0, reach, &evaluations);
        } else {
            const double th = slices_.theta(origin);
            const auto r = sin_linear_root_near(slices_.at(FlightTrig(omega_ * at)), th + sigma0,
                                                reach, &evaluations);
            if (!r) return std::nullopt;
            return *r - th;
        }
    }

    template <CurveAxis A> auto residual(double at, double origin) {
        if constexpr (A == CurveAxis::x) {
            return [this, g = slices_.at_throw(at)](double u) {
                ++evaluations;
                return g(u);
            };
        } else {
            return [this, g = slices_.at(FlightTrig(omega_ * at)), origin](double y) {
                ++evaluations;
                return g(slices_.theta(origin + y / omega_));
            };
        }
    }

    /// The roots of the slice within `radius` of σ0, exactly: those of flights_at or
    /// throws_at that the walk along a branch may link to, found on that part of the slice
    /// only (its monotone pieces are bracketed the same way, and there are fewer of them).
    template <CurveAxis A>
    std::vector<double> roots_near(double at, double origin, double sigma0, double radius) {
        if constexpr (A == CurveAxis::x) {
            const double u_lo = omega_ * w_.flight_lo, u_hi = omega_ * w_.flight_hi;
            const double lo = std::max(u_lo, sigma0 - radius), hi = std::min(u_hi, sigma0 + radius);
            if (!(hi >= lo)) return {};
            // as in flights_at: u = 0 is no flight
            return flight_form_roots(slices_.at_throw(at), lo, hi, lo > u_lo || u_lo > 0.0,
                                     &evaluations);
        } else {
            const double th0 = slices_.theta(origin + sigma0 / omega_);
            std::vector<double> out;
            const double lo = std::max(slices_.theta(w_.te_lo), th0 - radius),
                         hi = std::min(slices_.theta(w_.te_hi), th0 + radius);
            if (!(hi >= lo)) return out;
            for (const double th : sin_linear_roots(slices_.at(FlightTrig(omega_ * at)), lo, hi,
                                                    true, &evaluations))
                out.push_back(omega_ * (std::clamp(slices_.time(th), w_.te_lo, w_.te_hi) - origin));
            return out;
        }
    }

    /// The roots of the slice with the other coordinate in [lo, hi], as that coordinate.
    template <CurveAxis A> std::vector<double> roots_between(double at, double lo, double hi) {
        if constexpr (A == CurveAxis::x) {
            const double u_lo = omega_ * std::max(w_.flight_lo, lo),
                         u_hi = omega_ * std::min(w_.flight_hi, hi);
            if (!(u_hi >= u_lo) || !(u_hi > 0.0)) return {};
            std::vector<double> out;
            for (const double u :
                 flight_form_roots(slices_.at_throw(at), u_lo, u_hi, u_lo > 0.0, &evaluations))
                out.push_back(u / omega_);
            return out;
        } else {
            if (!(at > 0.0)) return {};
            return throws_in(at, lo, hi);
        }
    }

    std::vector<std::string> active_bounds(const Point& q) const {
        std::vector<std::string> out;
        const double tol = 1e-10 * period_; // a refined point on a bound sits on it exactly
        if (std::abs(q.x - w_.te_lo) <= tol) out.emplace_back("t_e.lo");
        if (std::abs(q.x - w_.te_hi) <= tol) out.emplace_back("t_e.hi");
        if (std::abs(q.y - w_.flight_lo) <= tol) out.emplace_back("flight_time.lo");
        if (std::abs(q.y - w_.flight_hi) <= tol) out.emplace_back("flight_time.hi");
        return out;
    }

    std::size_t evaluations = 0;
    std::size_t throw_evaluations = 0; ///< of those, full throws (evaluate(), SLSQP's points)
    std::size_t local_solves = 0;
    std::size_t on_branch = 0; ///< local solves done by minimize_on_branch, not SLSQP
    std::size_t corrected = 0; ///< refined points improved by the descent along the branch

  private:
    /// The roots t_e of the slice of flight time τ with t_e in [lo, hi] (a root at either end
    /// counts), snapped onto the window.
    std::vector<double> throws_in(double tau, double lo, double hi) {
        const SinLinear g = slices_.at(FlightTrig(omega_ * tau));
        std::vector<double> out;
        for (const double th :
             sin_linear_roots(g, slices_.theta(lo), slices_.theta(hi), true, &evaluations))
            out.push_back(std::clamp(slices_.time(th), w_.te_lo, w_.te_hi));
        return out;
    }

    const ExchangeProblem& p_;
    SearchWindow w_;
    double omega_, period_;
    DriftStopSlices slices_;
    DriftStopNlp nlp_;
    ThrowEvaluator evaluator_;
};

using Walker = ImplicitCurveWalker<DriftStopCurve>;

/// Refines a start point along its branch (minimize_on_branch; not with a separation bound,
/// which SLSQP holds with its Danskin gradient) or, where that does not apply, with SLSQP, then
/// projects it onto C̄1 = 0; either result is then checked along the branch.
std::optional<Point> refine(DriftStopCurve& curve, Walker& walker, const Point& start) {
    ++curve.local_solves;
    const SearchWindow& w = curve.window();
    if (!w.min_separation) {
        if (const std::optional<Point> b = walker.minimize_on_branch(start)) {
            ++curve.on_branch;
            const Point v = walker.descend_to_minimum(*b);
            if (v.value < b->value) ++curve.corrected;
            return v;
        }
    }
    const DriftStopNlp& nlp = curve.nlp();
    const NlpResult r = solve_local(nlp, nlp.to_x(start.x, start.y), LocalOptions{});
    curve.evaluations += static_cast<std::size_t>(r.evaluations);
    curve.throw_evaluations += static_cast<std::size_t>(r.evaluations);
    // x → times loses the last bit: snap onto the window, then onto C̄1 = 0
    const double omega = curve.domain().scale;
    double t_e = std::clamp(w.te_lo + r.x[0] / omega, w.te_lo, w.te_hi);
    double tau = std::clamp(r.x[1] / omega, w.flight_lo, w.flight_hi);
    walker.project(t_e, tau);
    std::optional<Point> q = curve.accept(t_e, tau);
    if (!q) return std::nullopt;
    // NLopt 2.7.1's SLSQP can stop at a point that is not a local minimum: check along C̄1 = 0
    // and walk downhill if it is not.
    const Point v = walker.descend_to_minimum(*q);
    if (v.value < q->value) ++curve.corrected;
    return v;
}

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

/// min-time without a positive lower bound on τ or a speed limit: where the two satellites
/// pass each other along-track, ever shorter flights stop the drift (|δv| ~ 1/τ). The reason
/// when they do in the window, else empty.
std::string min_time_unbounded(const ExchangeProblem& p, const SearchWindow& w,
                               std::size_t* evaluations) {
    auto dx = [&](double t) { return catcher_state(p, t)[0] - thrower_state(p, t)[0]; };
    std::vector<double> pass;
    // level along-track at t_e.lo to roundoff of positions of size L: a pass there,
    // whether or not dx changes sign afterwards (min_time_sees_a_pass_at_the_window_start)
    if (std::abs(dx(w.te_lo)) <= 1e-12 * length_scale(p)) pass.push_back(w.te_lo);
    else pass = find_roots(dx, RootWindow{w.te_lo, w.te_hi, true}, period(p.omega) / 256.0, 1, evaluations);
    if (pass.empty()) return {};
    return "no minimum: at t_e = " + num(pass.front()) +
           " s the satellites pass each other along-track, so flights as short as "
           "you like stop the drift (with |dv| growing like 1/flight time)" +
           std::string(w.min_separation ? " and whether such throws keep min_separation is "
                                          "not decided"
                                        : "") +
           "; bound search.flight_time from below or set search.max_throw_speed";
}

/// Samples C̄1 = 0 on slices of constant t_e (window edges included) and of constant τ, each
/// solved exactly (slice.hpp: no grid along a slice), links each family into branches and
/// returns the discrete local minima along them (the starts); res.branches and res.samples.
std::vector<Point> sample_starts(DriftStopCurve& curve, const ExchangeProblem& p,
                                 const SearchWindow& w, OptimizeResult& res) {
    const double T = period(p.omega);
    Family by_te, by_tau;
    const double le = w.te_hi - w.te_lo, lt = w.flight_hi - w.flight_lo;
    const auto ne = static_cast<std::size_t>(std::max(24.0, std::ceil(48.0 * le / T)));
    const auto nt = static_cast<std::size_t>(std::max(24.0, std::ceil(48.0 * lt / T)));
    for (std::size_t i = 0; i <= ne; ++i) {
        const double t_e = i == ne ? w.te_hi : w.te_lo + le * static_cast<double>(i) / ne;
        std::vector<std::size_t> slice;
        for (const double u : curve.flights_at(t_e)) {
            slice.push_back(by_te.points.size());
            by_te.points.push_back(curve.make_point(t_e, u / p.omega));
        }
        by_te.slices.push_back(std::move(slice));
    }
    for (std::size_t j = 0; j <= nt; ++j) {
        const double tau = j == nt ? w.flight_hi : w.flight_lo + lt * static_cast<double>(j) / nt;
        if (!(tau > 0.0)) continue;
        std::vector<std::size_t> slice;
        for (const double t_e : curve.throws_at(tau)) {
            slice.push_back(by_tau.points.size());
            by_tau.points.push_back(curve.make_point(t_e, tau));
        }
        by_tau.slices.push_back(std::move(slice));
    }
    link(by_te, [&](const Point& q) { return p.omega * q.y; });
    link(by_tau, [&](const Point& q) { return p.omega * q.x; });
    res.branches = by_te.branches;

    std::vector<Point> starts;
    local_minima(by_te, starts);
    local_minima(by_tau, starts);
    for (const auto* f : {&by_te, &by_tau})
        for (const Point& q : f->points) res.samples += q.feasible ? 1 : 0;
    return starts;
}

/// The refined points, verified once more on the full exchange as returned, de-duplicated
/// (within 1e-5 T in both times), best first.
void collect_optima(const DriftStopCurve& curve, const ExchangeProblem& p, const SearchWindow& w,
                    std::vector<Point> found, OptimizeResult& res) {
    const double T = period(p.omega);
    std::sort(found.begin(), found.end(),
              [](const Point& a, const Point& b) { return a.value < b.value; });
    std::vector<Point> distinct;
    for (const Point& q : found) {
        bool seen = false;
        for (const Point& d : distinct)
            if (std::abs(d.x - q.x) <= 1e-5 * T && std::abs(d.y - q.y) <= 1e-5 * T) seen = true;
        if (!seen) distinct.push_back(q);
    }
    for (const Point& q : distinct) {
        Optimum opt;
        opt.exchange = exchange(p, q.x, q.x + q.y);
        // verified once more on the full exchange, as returned
        if (!opt.exchange.ok() ||
            !(std::abs(opt.exchange.relative[0]) <=
              curve.c1_tolerance() + c1bar_time_resolution(p, opt.exchange)))
            continue;
        const double sep =
            w.min_separation ? min_thrower_catcher(p, opt.exchange, w.separation_revs).distance : 0.0;
        if (w.min_separation && !(sep >= *w.min_separation * (1.0 - 1e-9))) continue;
        opt.value = q.value;
        opt.constraint_violation = std::abs(opt.exchange.relative[0]);
        opt.active_bounds = curve.active_bounds(q);
        if (w.max_throw_speed &&
            std::abs(opt.exchange.thrown.dv.norm() - *w.max_throw_speed) <= 1e-7 * *w.max_throw_speed)
            opt.active_bounds.emplace_back("max_throw_speed");
        if (w.min_separation && std::abs(sep - *w.min_separation) <= 1e-7 * *w.min_separation)
            opt.active_bounds.emplace_back("min_separation");
        if (w.max_miss_sensitivity && std::abs(opt.exchange.thrown.conditioning.miss_per_dv - *w.max_miss_sensitivity) <=
                                          1e-7 * *w.max_miss_sensitivity)
            opt.active_bounds.emplace_back("max_miss_sensitivity");
        res.optima.push_back(std::move(opt));
    }
    if (res.optima.empty()) {
        res.status = OptimizeStatus::infeasible;
        res.reason = "no throw in the window stops the relative drift to the required precision";
    }
}

} // namespace

Fitness drift_stop_fitness(const ExchangeProblem& p, Objective o, const SearchWindow& w,
                           double t_e, double flight_time) {
    validate(p);
    validate(w);
    return DriftStopNlp(p, o, w).fitness_at(t_e, flight_time);
}

namespace {

OptimizeResult optimize_in(const ExchangeProblem& p, Objective o, const SearchWindow& w, bool diagnose);

/// The drift-stopping throws (t_e, τ) on the slices of constant t_e and of constant τ of w, as
/// sample_starts finds them (48 per period, edges included), with their |δv|; w's speed limit
/// and separation bound are not applied.
struct SliceRoot {
    double t_e, tau, speed;
};
std::vector<SliceRoot> slice_roots(const ExchangeProblem& p, const SearchWindow& w) {
    SearchWindow free = w;
    free.max_throw_speed.reset();
    free.min_separation.reset();
    DriftStopCurve curve(p, Objective::min_dv, free);
    const double T = period(p.omega);
    std::vector<SliceRoot> out;
    auto add = [&](double t_e, double tau) {
        const ThrowEvaluation ev = curve.eval(t_e, tau);
        if (ev.ok) out.push_back({t_e, tau, std::sqrt(ev.speed2)});
    };
    const double le = w.te_hi - w.te_lo, lt = w.flight_hi - w.flight_lo;
    const auto ne = static_cast<std::size_t>(std::max(24.0, std::ceil(48.0 * le / T)));
    const auto nt = static_cast<std::size_t>(std::max(24.0, std::ceil(48.0 * lt / T)));
    for (std::size_t i = 0; i <= ne; ++i) {
        const double t_e = i == ne ? w.te_hi : w.te_lo + le * static_cast<double>(i) / ne;
        for (const double u : curve.flights_at(t_e)) add(t_e, u / p.omega);
    }
    for (std::size_t j = 0; j <= nt; ++j) {
        const double tau = j == nt ? w.flight_hi : w.flight_lo + lt * static_cast<double>(j) / nt;
        if (tau > 0.0)
            for (const double t_e : curve.throws_at(tau)) add(t_e, tau);
    }
    return out;
}

/// What binds in a window that optimize found infeasible (Infeasibility).
Infeasibility diagnose_window(const ExchangeProblem& p, const SearchWindow& w) {
    Infeasibility d;
    const double T = period(p.omega);
    SearchWindow free = w;
    free.max_throw_speed.reset();
    free.min_separation.reset();
    free.max_miss_sensitivity.reset();
    const std::vector<SliceRoot> roots = slice_roots(p, w);
    if (roots.empty()) {
        // the window itself: its throw times with flights up to a longer horizon
        SearchWindow wide = free;
        wide.flight_lo = 0.0;
        wide.flight_hi = std::min(max_window_periods * T, std::max(w.flight_hi + 2.0 * T, 2.0 * w.flight_hi));
        d.flight_horizon = wide.flight_hi;
        for (const SliceRoot& r : slice_roots(p, wide)) {
            if (r.tau < w.flight_lo && (!d.flight_below || r.tau > *d.flight_below)) d.flight_below = r.tau;
            if (r.tau > w.flight_hi && (!d.flight_above || r.tau < *d.flight_above)) d.flight_above = r.tau;
        }
        if (d.flight_below || d.flight_above) {
            d.binding.emplace_back("flight_time");
            return d;
        }
        // no flight at all from these throw times: the first later throw time with one
        SearchWindow later = wide;
        later.te_lo = w.te_hi;
        later.te_hi = w.te_hi + std::min(max_window_periods * T, std::max(2.0 * T, w.te_hi - w.te_lo));
        for (const SliceRoot& r : slice_roots(p, later))
            if (!d.t_e_from || r.t_e < *d.t_e_from) d.t_e_from = r.t_e;
        d.binding.emplace_back("t_e");
        if (!d.t_e_from) d.binding.emplace_back("flight_time");
        return d;
    }
    // the window holds drift-stopping throws: the speed limit and the separation, each alone
    auto cheapest = [&](const SearchWindow& v) -> std::optional<double> {
        const OptimizeResult r = optimize_in(p, Objective::min_dv, v, false);
        if (r.optima.empty()) return std::nullopt;
        return r.optima.front().exchange.thrown.dv.norm();
    };
    const std::optional<double> c_free = cheapest(free);
    std::optional<double> c_sep;
    if (w.min_separation) {
        SearchWindow v = free;
        v.min_separation = w.min_separation;
        v.separation_revs = w.separation_revs;
        c_sep = cheapest(v);
    }
    const bool speed_alone = w.max_throw_speed && c_free && *c_free > *w.max_throw_speed;
    const bool sep_alone = w.min_separation && !c_sep;
    if (w.max_throw_speed) {
        d.cheapest_keeps_separation = c_sep.has_value();
        d.cheapest_speed = c_sep ? c_sep : c_free;
    }
    if (w.min_separation) {
        // the widest sampled throw, within the speed limit when one is
        for (const bool within : {true, false}) {
            if (within && !w.max_throw_speed) continue;
            for (const SliceRoot& r : roots) {
                if (within && !(r.speed <= *w.max_throw_speed)) continue;
                const ExchangeResult e = exchange(p, r.t_e, r.t_e + r.tau);
                if (!e.ok()) continue;
                const double s = min_thrower_catcher(p, e, w.separation_revs).distance;
                if (std::isfinite(s) && (!d.widest_separation || s > *d.widest_separation)) d.widest_separation = s;
            }
            d.widest_within_speed = within;
            if (d.widest_separation) break;
        }
    }
    if (speed_alone) d.binding.emplace_back("max_throw_speed");
    if (sep_alone) d.binding.emplace_back("min_separation");
    if (w.max_miss_sensitivity) {
        // σ_max depends on the flight alone: the least among the sampled flights of the window
        for (const SliceRoot& r : roots) {
            const double k = miss_per_dv(p.omega, r.tau);
            if (!d.least_miss_sensitivity || k < *d.least_miss_sensitivity) d.least_miss_sensitivity = k;
        }
        if (d.least_miss_sensitivity && *d.least_miss_sensitivity > *w.max_miss_sensitivity)
            d.binding.emplace_back("max_miss_sensitivity");
    }
    if (!speed_alone && !sep_alone && w.max_throw_speed && w.min_separation) {
        d.binding.emplace_back("max_throw_speed");
        d.binding.emplace_back("min_separation");
    }
    return d;
}

/// The key to change, or without one (not the user's) what it bounds.
std::string key_or(const std::string& key, const std::string& what) { return key.empty() ? what : key; }

} // namespace

std::string describe(const Infeasibility& d, const SearchWindow& w, const BoundNames& names) {
    std::string out = "no throw in the window stops the relative drift";
    if (w.max_throw_speed) out += " within |dv| <= " + num(*w.max_throw_speed) + " m/s";
    if (w.min_separation)
        out += std::string(w.max_throw_speed ? " and" : "") + " keeping the satellites at least " +
               num(*w.min_separation) + " m apart (over " + num(w.separation_revs) +
               " revolutions after the catch)";
    if (w.max_miss_sensitivity)
        out += " with a miss sensitivity of at most " + num(*w.max_miss_sensitivity) + " m per m/s";
    if (d.binds("max_miss_sensitivity") && d.least_miss_sensitivity)
        return out + ": the miss sensitivity binds (the least of the drift-stopping throws found in the window "
                     "is " + num(*d.least_miss_sensitivity) + " m per m/s: raise " +
               key_or(names.max_miss_sensitivity, "the sensitivity bound") + " to at least that, or allow shorter "
               "flights)";
    const std::string flights = "[" + num(w.flight_lo) + ", " + num(w.flight_hi) + "] s";
    const std::string throws = "[" + num(w.te_lo) + ", " + num(w.te_hi) + "] s";
    if (d.binds("flight_time") && !d.binds("t_e")) {
        out += ": the flight window binds";
        if (w.max_throw_speed || w.min_separation)
            out += std::string(", not the ") +
                   (w.max_throw_speed && w.min_separation ? "speed limit or the separation"
                    : w.max_throw_speed                   ? "speed limit"
                                                          : "separation");
        out += " (no drift-stopping throw has its flight time in " + flights + "; from the same throw times ";
        std::vector<std::string> near;
        if (d.flight_below) near.push_back("the longest flight below it is " + num(*d.flight_below) + " s");
        if (d.flight_above) near.push_back("the shortest above it is " + num(*d.flight_above) + " s");
        out += fmt::format("{}", fmt::join(near, " and ")) + "): widen " +
               key_or(names.flight_time, "the flight window") + " to include it";
        return out;
    }
    if (d.binds("t_e")) {
        out += ": no throw time in " + throws + " has a drift-stopping flight up to " +
               num(d.flight_horizon) + " s";
        if (d.t_e_from)
            out += "; throws from t_e = " + num(*d.t_e_from) + " s have one: move " +
                   key_or(names.t_e, "the throw window");
        return out;
    }
    const bool speed = d.binds("max_throw_speed"), sep = d.binds("min_separation");
    std::vector<std::string> parts;
    if (speed && d.cheapest_speed)
        parts.push_back("the cheapest drift-stopping throw in the window" +
                        std::string(d.cheapest_keeps_separation && w.min_separation ? " that keeps the separation" : "") +
                        " needs |dv| = " + num(*d.cheapest_speed) + " m/s: raise " +
                        key_or(names.max_throw_speed, "the speed limit") + " to at least that");
    if (sep && d.widest_separation)
        parts.push_back("the widest drift-stopping throw found in the window" +
                        std::string(d.widest_within_speed && w.max_throw_speed ? " within the speed limit" : "") +
                        " keeps " + num(*d.widest_separation) + " m: lower " +
                        key_or(names.min_separation, "the separation") + " to at most that");
    if (speed && sep && !parts.empty())
        out += d.binding.size() == 2 && d.cheapest_keeps_separation
                   ? ": the speed limit and the separation bind together, each alone can be met ("
                   : ": the speed limit and the separation both bind (";
    else if (speed)
        out += ": the speed limit binds (";
    else if (sep)
        out += ": the separation binds (";
    if (parts.empty()) return out;
    out += fmt::format("{}", fmt::join(parts, "; ")) + "), or widen the window";
    return out;
}

OptimizeResult optimize(const ExchangeProblem& p, Objective o, const SearchWindow& w) {
    return optimize_in(p, o, w, true);
}

namespace {

OptimizeResult optimize_in(const ExchangeProblem& p, Objective o, const SearchWindow& w, bool diagnose) {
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
    DriftStopCurve curve(p, o, w);
    Walker walker(curve);
    auto counted = [&](OptimizeResult& r) {
        r.evaluations = curve.evaluations;
        r.throw_evaluations = curve.throw_evaluations;
        return r;
    };
    if (o == Objective::min_time && w.flight_lo == 0.0 && !w.max_throw_speed) {
        std::string reason = min_time_unbounded(p, w, &curve.evaluations);
        if (!reason.empty()) {
            res.status = OptimizeStatus::no_minimum;
            res.reason = std::move(reason);
            return counted(res);
        }
    }
    std::vector<Point> starts = sample_starts(curve, p, w, res);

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
        auto r = refine(curve, walker, starts[i]);
        found.push_back(r && r->value <= starts[i].value ? *r : walker.descend_to_minimum(starts[i]));
    }

    if (found.empty() && w.max_throw_speed) {
        // Within a speed limit the feasible part of C̄1 = 0 can be an arc shorter than the
        // slices' spacing, which no sample lands on (a pair 200 m apart, |dv| <= 0.0598 m/s and
        // 192 m of separation). The cheapest throw without the limit (keeping the separation),
        // found exactly, is feasible when it is within the limit: a start (for min-dv, the
        // optimum).
        SearchWindow v = w;
        v.max_throw_speed.reset();
        const OptimizeResult c = optimize_in(p, Objective::min_dv, v, false);
        if (!c.optima.empty()) {
            const ExchangeResult& e = c.optima.front().exchange;
            if (const std::optional<Point> q = curve.accept(e.t_e, e.t_m - e.t_e)) {
                auto r = refine(curve, walker, *q);
                found.push_back(r && r->value <= q->value ? *r : walker.descend_to_minimum(*q));
            }
        }
    }
    if (found.empty()) {
        res.status = OptimizeStatus::infeasible;
        if (diagnose) {
            res.infeasibility = diagnose_window(p, w);
            res.reason = describe(*res.infeasibility, w);
        } else {
            res.reason = "no throw in the window stops the relative drift";
        }
        return counted(res);
    }
    collect_optima(curve, p, w, std::move(found), res);
    counted(res);
    res.local_solves = curve.local_solves;
    res.slsqp_solves = curve.local_solves - curve.on_branch;
    res.corrected = curve.corrected;
    return res;
}

} // namespace

} // namespace massx
