#pragma once
/// Following an implicit curve c(x, y) = 0 in a box, and minimising an objective f along it.
///
/// Generic numerics (it knows nothing of orbits), in the manner of roots.hpp: the optimiser
/// (optimize.hpp) walks the drift-stop curve C̄1(t_e, τ) = 0 this way, and
/// tests/implicit_curve_test.cpp walks a circle, a curve with a fold and one leaving its box.
///
/// The curve is seen through slices: the lines where one coordinate is fixed. On the slice of
/// fixed x (or y) the other coordinate o is measured by the slice variable
/// σ = scale·(o − origin), where the curve chooses the origin (origin<axis>). A branch through a
/// point q is parametrised by s, the offset from q of the coordinate in which the branch is
/// steeper (|∂c/∂y| ≥ |∂c/∂x|: x, else y); the other coordinate follows by implicit
/// differentiation, do/ds = −(∂c/∂s)/(∂c/∂o), as a prediction that a root on the slice of that
/// s then corrects (a Newton projection back onto c = 0). Along the branch
///   f'(s) = ∂f/∂s + ∂f/∂o · do/ds.
/// ImplicitCurveWalker minimises f along a branch from a start (minimize_on_branch: f' bracketed
/// by a walk downhill, then regula falsi), verifies a point by stepping to both sides of it and
/// walking downhill while that improves it (descend, descend_to_minimum), and projects a point
/// near the curve onto it (project).
///
/// What the curve provides (ImplicitCurve), for A = CurveAxis::x or y, the slice of fixed A:
///   domain()                     the box, the length unit and the slice variable's scale;
///   evaluate(x, y)               c, f and their gradients (ok = false where undefined);
///   accept(x, y, out)            the point if it lies in the box (to rounding: it snaps onto
///                                the box), on the curve to the curve's own tolerance and
///                                within the curve's own limits, with its evaluation in *out;
///   origin<A>(o)                 the origin of σ on slices of fixed A through a point whose
///                                other coordinate is o;
///   root_near<A>(at, origin, σ0, reach)
///                                a root σ near σ0 of the slice A = at (a Newton iteration, or
///                                nullopt where it does not converge within reach);
///   residual<A>(at, origin)      c on that slice as a function of σ;
///   roots_near<A>(at, origin, σ0, radius)
///                                the slice's roots σ within radius of σ0 (inside the box);
///   roots_between<A>(at, lo, hi) the slice's roots, as the other coordinate, with that
///                                coordinate in [lo, hi] (and inside the box).

#include "massx/roots.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

namespace massx {

enum class CurveAxis { x, y };

/// A point of the plane with the objective there; feasible when the curve accepts it.
struct CurvePoint {
    double x = 0.0, y = 0.0;
    double value = 0.0;
    bool feasible = false;
};

/// The curve c and the objective f at one point, with their gradients in (x, y).
struct CurveEval {
    bool ok = false; ///< c and f are defined here
    double c = 0.0, f = 0.0;
    Eigen::Vector2d dc = Eigen::Vector2d::Zero(), df = Eigen::Vector2d::Zero();
};

/// Where and at what scale the curve is walked.
struct CurveDomain {
    double x_lo = 0.0, x_hi = 0.0, y_lo = 0.0, y_hi = 0.0; ///< the box
    /// The length of the curve's features: steps and tolerances are fractions of it (the first
    /// step T/256, steps at most 8 T/48, the edge tolerance 1e-10 T, ...).
    double unit = 1.0;
    double scale = 1.0; ///< σ per unit of coordinate
    /// A slice's root within this of the prediction (in σ) continues the branch; beyond it the
    /// branch has ended.
    double link = 0.35;
};

template <class C>
concept ImplicitCurve = requires(C& c, double v, CurveEval* e) {
    { c.domain() } -> std::convertible_to<CurveDomain>;
    { c.evaluate(v, v) } -> std::same_as<CurveEval>;
    { c.accept(v, v, e) } -> std::same_as<std::optional<CurvePoint>>;
    { c.template origin<CurveAxis::x>(v) } -> std::convertible_to<double>;
    { c.template origin<CurveAxis::y>(v) } -> std::convertible_to<double>;
    { c.template root_near<CurveAxis::x>(v, v, v, v) } -> std::same_as<std::optional<double>>;
    { c.template root_near<CurveAxis::y>(v, v, v, v) } -> std::same_as<std::optional<double>>;
    { c.template residual<CurveAxis::x>(v, v)(v) } -> std::convertible_to<double>;
    { c.template residual<CurveAxis::y>(v, v)(v) } -> std::convertible_to<double>;
    { c.template roots_near<CurveAxis::x>(v, v, v, v) } -> std::same_as<std::vector<double>>;
    { c.template roots_near<CurveAxis::y>(v, v, v, v) } -> std::same_as<std::vector<double>>;
    { c.template roots_between<CurveAxis::x>(v, v, v) } -> std::same_as<std::vector<double>>;
    { c.template roots_between<CurveAxis::y>(v, v, v) } -> std::same_as<std::vector<double>>;
};

/// solve_near's reach, and that of the curve's Newton iteration that stands in for it (σ).
inline constexpr double curve_near_reach = 1.3e-4;

/// A zero of f near x0 (within curve_near_reach), bracketed by widening steps from 1e-12.
template <class F> bool solve_near(F&& f, double x0, double& root) {
    const double f0 = f(x0);
    if (!std::isfinite(f0)) return false;
    if (f0 == 0.0) {
        root = x0;
        return true;
    }
    double h = 1e-12;
    for (int k = 0; k < 10; ++k, h *= 8.0) { // 1e-12 ... 1.3e-4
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

/// The branch of c = 0 through q, parametrised by s (the offset from q of x or of y, whichever
/// the branch is steeper in at q); the other coordinate follows by root finding on the slice of
/// that s, from a prediction along the branch.
template <ImplicitCurve C> class CurveBranch {
  public:
    CurveBranch(C& curve, const CurvePoint& q, const CurveEval& ev)
        : c_(curve), d_(curve.domain()), q_(q), by_x_(std::abs(ev.dc[1]) >= std::abs(ev.dc[0])),
          slope_(by_x_ ? -ev.dc[0] / ev.dc[1] : -ev.dc[1] / ev.dc[0]),
          origin_(by_x_ ? curve.template origin<CurveAxis::x>(q.y)
                        : curve.template origin<CurveAxis::y>(q.x)),
          known_{{0.0, d_.scale * ((by_x_ ? q.y : q.x) - origin_)}} {}

    /// Parametrised by x (else by y).
    [[nodiscard]] bool by_x() const { return by_x_; }

    /// The point of the branch at s, if the branch goes on to s inside the box and the curve's
    /// limits; its evaluation in *ev when given.
    std::optional<CurvePoint> solve(double s, CurveEval* ev = nullptr) {
        return by_x_ ? solve_on<CurveAxis::x>(s, ev) : solve_on<CurveAxis::y>(s, ev);
    }

    /// Where the branch leaves the box between s = a (on it, inside) and s = b: the point on
    /// the box's edge, exactly, from the slice of that edge, with its s in *s_end and its
    /// evaluation in *ev; nullopt when the branch does not cross an edge there (it ends at a
    /// limit or at a fold instead).
    std::optional<CurvePoint> edge_between(double a, double b, double* s_end, CurveEval* ev) {
        const double s_lo = std::min(a, b), s_hi = std::max(a, b);
        // the parameter's own bound
        const double base = by_x_ ? q_.x : q_.y;
        const double p_lo = by_x_ ? d_.x_lo : d_.y_lo, p_hi = by_x_ ? d_.x_hi : d_.y_hi;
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
        std::optional<CurvePoint> best;
        double best_d = INFINITY;
        auto consider = [&](double x, double y) {
            const double se = by_x_ ? x - q_.x : y - q_.y;
            if (!(se >= s_lo && se <= s_hi) || !(std::abs(se - a) < best_d)) return;
            CurveEval e;
            if (auto r = c_.accept(x, y, &e)) {
                best = r;
                best_d = std::abs(se - a);
                *s_end = se;
                if (ev) *ev = e;
            }
        };
        if (by_x_) {
            for (const double y : {d_.y_lo, d_.y_hi})
                for (const double x :
                     c_.template roots_between<CurveAxis::y>(y, q_.x + s_lo, q_.x + s_hi))
                    consider(x, y);
        } else {
            for (const double x : {d_.x_lo, d_.x_hi})
                for (const double y :
                     c_.template roots_between<CurveAxis::x>(x, q_.y + s_lo, q_.y + s_hi))
                    consider(x, y);
        }
        return best;
    }

    /// The objective's derivative along the branch, df/ds, from an evaluation on it.
    [[nodiscard]] double derivative(const CurveEval& ev) const {
        return by_x_ ? ev.df[0] - ev.df[1] * ev.dc[0] / ev.dc[1]
                     : ev.df[1] - ev.df[0] * ev.dc[1] / ev.dc[0];
    }

  private:
    /// solve() on the slices of fixed A (the parameter's axis).
    template <CurveAxis A> std::optional<CurvePoint> solve_on(double s, CurveEval* ev) {
        const double at = (A == CurveAxis::x ? q_.x : q_.y) + s;
        const double x0 = predict(s);
        double x;
        // Newton from the prediction first (a few evaluations), then solve_near's bracketing,
        // then the slice's roots near the prediction
        if (const auto r = c_.template root_near<A>(at, origin_, x0, curve_near_reach)) {
            x = *r;
        } else if (!solve_near(c_.template residual<A>(at, origin_), x0, x) &&
                   !nearest(c_.template roots_near<A>(at, origin_, x0, d_.link), x0, x)) {
            return std::nullopt;
        }
        const double other = origin_ + x / d_.scale;
        std::optional<CurvePoint> r =
            A == CurveAxis::x ? c_.accept(at, other, ev) : c_.accept(other, at, ev);
        if (r) known_.emplace_back(s, x);
        return r;
    }

    // Where the prediction is too far off for solve_near, the slice's exact roots stand in:
    // the one nearest the prediction, within the link radius (else the branch has ended).
    [[nodiscard]] bool nearest(const std::vector<double>& roots, double x0, double& x) const {
        double d = d_.link;
        bool found = false;
        for (const double r : roots)
            if (std::abs(r - x0) < d) {
                d = std::abs(r - x0);
                x = r;
                found = true;
            }
        return found;
    }

    // The other coordinate (σ) is first predicted along the branch's tangent at q, so that
    // solve_near's short reach follows the branch over long steps too. Past the first steps
    // the prediction is the secant through the two solved points nearest s, which is far
    // better than q's tangent where the walk has gone far (the bisection for a branch's end).
    [[nodiscard]] double predict(double s) const {
        if (known_.size() < 3) return known_.front().second + d_.scale * slope_ * s;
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

    C& c_;
    CurveDomain d_;
    CurvePoint q_;
    bool by_x_;
    double slope_;
    double origin_; ///< of σ on the slices of the parameter's axis through q
    std::vector<std::pair<double, double>> known_; ///< (s, σ) of the points solved so far
};

/// Minimises the objective along the branches of a curve: see the top of this file.
template <ImplicitCurve C> class ImplicitCurveWalker {
  public:
    explicit ImplicitCurveWalker(C& curve) : c_(curve), d_(curve.domain()) {}

    /// The local minimum of f along the branch through q, near q, or nullopt where this
    /// refinement does not apply: where the walk leaves the box or a limit before f' changes
    /// sign, or where the branch does not behave as one smooth curve over the walk (the value
    /// rises while the derivative says downhill).
    ///
    /// From q the walk steps downhill (a first step of T/256, T the unit; each next one a
    /// quarter past the zero of the secant of f' through the last two points, at most 4 times
    /// the last and at most 8 T/48) until f' changes sign, then solves f' = 0 in that bracket by
    /// regula falsi (Illinois), to 1e-12 T in s. The values must fall at every step. A minimum
    /// and the maximum after it that both lie within one step are not seen. Each point costs a
    /// root on its slice (Newton from the walk's prediction) and one evaluate().
    std::optional<CurvePoint> minimize_on_branch(const CurvePoint& q) {
        const double period = d_.unit;
        const CurveEval e0 = c_.evaluate(q.x, q.y);
        if (!e0.ok) return std::nullopt;
        CurveBranch<C> walk(c_, q, e0);
        // ∂c/∂o, the implicit derivative's denominator, changes sign only across a fold of the
        // branch in s, where the parametrisation fails: a point beyond one is no bracket
        const int o_idx = walk.by_x() ? 1 : 0;
        auto same_side = [&](const CurveEval& e) {
            return (e.dc[o_idx] > 0.0) == (e0.dc[o_idx] > 0.0) && e.dc[o_idx] != 0.0;
        };
        const double d0 = walk.derivative(e0);
        if (!std::isfinite(d0)) return std::nullopt;
        if (d0 == 0.0) return q;
        const double dir = d0 < 0.0 ? 1.0 : -1.0;
        // [a, b] with f' downhill at a (a = 0: q) and not at b
        double a = 0.0, da = d0, b = 0.0, db = 0.0;
        CurvePoint pa = q, pb = q;
        double step = period / 256.0;
        bool bracketed = false;
        for (int k = 0; k < 40 && !bracketed; ++k) {
            b = a + dir * step;
            CurveEval eb;
            const std::optional<CurvePoint> r = walk.solve(b, &eb);
            if (!r) {
                // q at the box's edge with the branch leaving it downhill: a minimum on the
                // bound (the check along the branch confirms it)
                if (k == 0 && on_edge(q) && !walk.solve(dir * 1e-7 * period)) return q;
                // the branch leaves the box between a and b: its point on the edge is the
                // minimum if the objective still falls there, else f' = 0 is bracketed before it
                double se = 0.0;
                const std::optional<CurvePoint> e = walk.edge_between(a, b, &se, &eb);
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
                // the next step: past the zero of the secant of f' through a and b by a quarter,
                // at most 4 times this step and at most 8 T/48
                double next = 2.0 * step;
                if (std::abs(db) < std::abs(da))
                    next = std::clamp(1.25 * std::abs(b - a) * db / (da - db), 0.5 * step, 4.0 * step);
                next = std::min(next, 8.0 * period / 48.0);
                a = b;
                da = db;
                pa = *r;
                step = next;
            }
        }
        if (!bracketed) return std::nullopt;
        if (db == 0.0) return pb;
        return falsi(walk, a, da, pa, b, db, pb, same_side);
    }

    /// descend() repeated from where it stops until it stops where it started: a walk that ends
    /// at the box, at a jump of branch or at golden section's end is checked again from there,
    /// with the branch's tangent taken anew (at most 32 walks).
    CurvePoint descend_to_minimum(const CurvePoint& q) {
        CurvePoint p = q;
        for (int k = 0; k < 32; ++k) {
            const CurvePoint r = descend(p);
            if (!(r.value < p.value)) break;
            p = r;
        }
        return p;
    }

    /// One-dimensional descent along the branch through q, from steps of 1e-7 T to both sides:
    /// q itself when neither side is lower (q verified), else the lowest point of a walk
    /// downhill with doubling steps (golden section where the value rises again, bisection
    /// for where the branch ends where it ends).
    CurvePoint descend(const CurvePoint& q) {
        const CurveEval ev = c_.evaluate(q.x, q.y);
        CurveBranch<C> walk(c_, q, ev);
        // at(s) once per s: the walk asks again for points it has (its first steps, the ends of
        // the bisection and of the golden section)
        std::vector<std::pair<double, std::optional<CurvePoint>>> seen;
        auto at = [&](double s) -> std::optional<CurvePoint> {
            for (const auto& [t, r] : seen)
                if (t == s) return r;
            seen.emplace_back(s, walk.solve(s));
            return seen.back().second;
        };
        auto value = [&](double s) {
            const auto r = at(s);
            return r ? r->value : std::numeric_limits<double>::infinity();
        };
        const double period = d_.unit;
        const double h = 1e-7 * period, f0 = q.value;
        const double margin = 1e-13 * (1.0 + std::abs(f0));
        double dir = 0.0;
        if (value(h) < f0 - margin) dir = 1.0;
        else if (value(-h) < f0 - margin) dir = -1.0;
        if (dir == 0.0) return q; // verified: no better neighbour on the branch
        // Walk downhill with doubling steps until the value rises or the branch ends (it ends
        // at the latest a box length away).
        const double reach = std::max(d_.x_hi - d_.x_lo, d_.y_hi - d_.y_lo);
        double a = 0.0, b = dir * h, fb = value(b);
        double step = h;
        for (int k = 0; k < 80 && std::abs(b) <= reach; ++k) {
            step *= 2.0;
            const double c = b + dir * step, fc = value(c);
            if (!(fc < fb)) {
                if (std::isinf(fc)) {
                    // the branch leaves the box or a limit: find where, by bisection
                    double lo = b, hi = c;
                    for (int i = 0; i < 60 && std::abs(hi - lo) > 1e-10 * period; ++i) {
                        const double m = 0.5 * (lo + hi);
                        (std::isinf(value(m)) ? hi : lo) = m;
                    }
                    if (value(lo) < fb) b = lo;
                    const auto r = at(b);
                    return r && r->value < q.value ? *r : q;
                }
                // minimum bracketed in [a, c]: golden section
                const double s =
                    golden_section_min(value, std::min(a, c), std::max(a, c), 1e-8 * period, 80);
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

    /// Moves (x, y) onto c = 0: in y at fixed x, or, on a y bound of the box (or where that
    /// fails), in x at fixed y. Leaves it where neither slice has a root near it.
    void project(double& x, double& y) {
        const double tol = 1e-9 * d_.unit;
        const bool on_y_bound = std::abs(y - d_.y_lo) <= tol || std::abs(y - d_.y_hi) <= tol;
        double r;
        // Newton on the slice first, then solve_near's brackets
        if (!on_y_bound) {
            const double o = c_.template origin<CurveAxis::x>(y);
            const double y0 = d_.scale * (y - o);
            if (const auto n = c_.template root_near<CurveAxis::x>(x, o, y0, curve_near_reach)) {
                y = o + *n / d_.scale;
                return;
            }
            if (solve_near(c_.template residual<CurveAxis::x>(x, o), y0, r)) {
                y = o + r / d_.scale;
                return;
            }
        }
        const double o = c_.template origin<CurveAxis::y>(x);
        const double x0 = d_.scale * (x - o);
        if (const auto n = c_.template root_near<CurveAxis::y>(y, o, x0, curve_near_reach)) {
            x = o + *n / d_.scale;
            return;
        }
        if (solve_near(c_.template residual<CurveAxis::y>(y, o), x0, r)) x = o + r / d_.scale;
    }

    /// On an edge of the box, to 1e-10 T (a refined point on a bound sits on it exactly).
    [[nodiscard]] bool on_edge(const CurvePoint& q) const {
        const double tol = 1e-10 * d_.unit;
        return std::abs(q.x - d_.x_lo) <= tol || std::abs(q.x - d_.x_hi) <= tol ||
               std::abs(q.y - d_.y_lo) <= tol || std::abs(q.y - d_.y_hi) <= tol;
    }

  private:
    /// Illinois: regula falsi on f' over [a, b] (f' of opposite signs there, da and db),
    /// halving the kept end's f' when the same end is kept twice; the better end when the
    /// bracket is below 1e-12 T.
    template <class SameSide>
    std::optional<CurvePoint> falsi(CurveBranch<C>& walk, double a, double da, CurvePoint pa,
                                    double b, double db, CurvePoint pb, SameSide&& same_side) {
        const double tol = 1e-12 * d_.unit;
        int kept = 0;
        for (int k = 0; k < 60 && std::abs(b - a) > tol; ++k) {
            double s = b - db * (b - a) / (db - da);
            if (!(s > std::min(a, b) && s < std::max(a, b))) s = 0.5 * (a + b);
            CurveEval es;
            const std::optional<CurvePoint> r = walk.solve(s, &es);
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

    C& c_;
    CurveDomain d_;
};

} // namespace massx
