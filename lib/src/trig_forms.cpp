#include "massx/trig_forms.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace massx {

namespace {

/// f and f' at one point (one sincos for both on the slices' closed forms).
struct ValueSlope {
    double f, df;
};

/// The root of f in the bracket [a, b] (fa = f(a), fb = f(b) of opposite signs, neither 0) on
/// which f is strictly monotone, to full precision: safeguarded Newton (rtsafe, Numerical
/// Recipes §9.4) with f' from fd, from the secant point of the bracket. A Newton step that leaves
/// the bracket, or that would not halve the last step, is replaced by a bisection, so the
/// bracket always holds the root and shrinks. Stops when the step or the bracket is within 4 ulps
/// of x, as TOMS 748 with eps_tolerance<double> did, in fewer evaluations (3-5 against 6-10) and
/// without its bookkeeping. nullopt when f or f' turns non-finite. Adds the evaluations of fd
/// to n.
template <class FD>
std::optional<double> newton_in_bracket(FD&& fd, double a, double b, double fa, double fb,
                                        std::size_t& n) {
    double lo = fa < 0.0 ? a : b, hi = fa < 0.0 ? b : a; // f(lo) < 0 < f(hi)
    double x = a - fa * (b - a) / (fb - fa);
    if (!(x > std::min(a, b) && x < std::max(a, b))) x = 0.5 * (a + b);
    double step_old = std::abs(b - a), step = step_old;
    constexpr double eps4 = 4.0 * std::numeric_limits<double>::epsilon();
    for (int i = 0; i < 200; ++i) {
        const ValueSlope v = fd(x);
        ++n;
        if (!std::isfinite(v.f) || !std::isfinite(v.df)) return std::nullopt;
        if (v.f == 0.0) return x;
        (v.f < 0.0 ? lo : hi) = x;
        const double left = std::min(lo, hi), right = std::max(lo, hi);
        const double dx = v.f / v.df;
        double next = x - dx;
        // converged: the Newton step is below rounding (it may land on the bracket's end)
        if (std::abs(dx) <= eps4 * std::abs(x)) return std::clamp(next, left, right);
        if (!(next > left && next < right) || std::abs(2.0 * v.f) > std::abs(step_old * v.df))
            next = 0.5 * (left + right);
        step_old = step;
        step = std::abs(next - x);
        if (right - left <= eps4 * std::abs(next)) return next;
        x = next;
    }
    return 0.5 * (lo + hi);
}

/// f and f' of a SinLinear at θ, from one sincos.
ValueSlope sin_linear_value_slope(const SinLinear& f, double th) {
    const double s = std::sin(th), c = std::cos(th);
    return {f.a + f.b * s + f.c * c + f.d * th, f.b * c - f.c * s + f.d};
}

/// f and f' of a FlightForm at u from sin and cos of u/2, f as FlightForm::operator() has it.
ValueSlope flight_form_value_slope(const FlightForm& f, double u) {
    const double sh = std::sin(0.5 * u), ch = std::cos(0.5 * u), k = f.beta + f.gamma * u;
    return {2.0 * sh * (f.alpha * sh + k * ch),
            (f.alpha + f.gamma) * (2.0 * sh * ch) + k * (ch - sh) * (ch + sh)};
}

/// Whether fa and fb are finite, not 0 and of opposite signs: a bracket.
bool opposite_signs(double fa, double fb) {
    return std::isfinite(fa) && std::isfinite(fb) && fa != 0.0 && fb != 0.0 &&
           (fa < 0.0) != (fb < 0.0);
}

/// Roots as they are found, in increasing order, each once; one at lo only when include_lo.
struct RootList {
    double lo;
    bool include_lo;
    std::vector<double> roots;
    void emit(double x) {
        if (!include_lo && x <= lo) return;
        if (roots.empty() || x > roots.back()) roots.push_back(x);
    }
};

/// f at every point of xs, counted in n.
template <class F> auto values_at(F&& f, const std::vector<double>& xs, std::size_t& n) {
    std::vector<decltype(f(0.0))> out;
    out.reserve(xs.size());
    for (const double x : xs) out.push_back(f(x));
    n += xs.size();
    return out;
}

/// Newton's method from x0 while it stays within reach of x0, at most 8 steps: the root where a
/// step falls below 4 ulps, else nullopt (see sin_linear_root_near). Adds its evaluations to
/// *evaluations when given.
template <class FD>
std::optional<double> newton_near(FD&& fd, double x0, double reach, std::size_t* evaluations) {
    constexpr double eps4 = 4.0 * std::numeric_limits<double>::epsilon();
    double x = x0;
    for (int i = 0; i < 8; ++i) {
        const ValueSlope v = fd(x);
        if (evaluations) ++*evaluations;
        if (!std::isfinite(v.f) || !std::isfinite(v.df)) return std::nullopt;
        if (v.f == 0.0) return x;
        const double dx = v.f / v.df, next = x - dx;
        if (!(std::abs(next - x0) <= reach)) return std::nullopt;
        if (std::abs(dx) <= eps4 * std::abs(x)) return next;
        x = next;
    }
    return std::nullopt;
}

/// Roots of f on [xs.front(), xs.back()] where f is monotone between neighbouring points of xs
/// (increasing): a root at a point of xs where f is 0, or one per sign-changing piece, refined by
/// newton_in_bracket with fd (f and f' in closed form).
template <class F, class FD>
std::vector<double> roots_of_monotone_pieces(F&& f, FD&& fd, const std::vector<double>& xs,
                                             bool include_lo, std::size_t* evaluations) {
    std::size_t n = 0;
    const std::vector<double> fs = values_at(f, xs, n);
    RootList out{xs.front(), include_lo, {}};
    for (std::size_t i = 0; i < xs.size(); ++i) {
        if (fs[i] == 0.0) out.emit(xs[i]);
        if (i + 1 == xs.size()) break;
        const double fa = fs[i], fb = fs[i + 1];
        if (!opposite_signs(fa, fb)) continue;
        // f is monotone on [xs[i], xs[i+1]]: exactly one root inside
        if (const auto r = newton_in_bracket(fd, xs[i], xs[i + 1], fa, fb, n)) out.emit(*r);
    }
    if (evaluations) *evaluations += n;
    return std::move(out.roots);
}

/// lo, the points of `inner` strictly inside (lo, hi), hi: sorted, without repeats.
std::vector<double> breakpoints(double lo, double hi, std::vector<double> inner) {
    std::sort(inner.begin(), inner.end());
    std::vector<double> xs{lo};
    for (const double x : inner)
        if (x > xs.back() && x < hi) xs.push_back(x);
    if (hi > lo) xs.push_back(hi);
    return xs;
}

/// Appends the points base + k·period (k integer) of [lo, hi].
void lattice(double base, double period, double lo, double hi, std::vector<double>& out) {
    const double k0 = std::ceil((lo - base) / period), k1 = std::floor((hi - base) / period);
    for (double k = k0; k <= k1; k += 1.0) out.push_back(base + period * k);
}

} // namespace

double SinLinear::operator()(double theta) const {
    return a + b * std::sin(theta) + c * std::cos(theta) + d * theta;
}

double SinLinear::slope(double theta) const {
    return b * std::cos(theta) - c * std::sin(theta) + d;
}

std::vector<double> sin_linear_extrema(const SinLinear& f, double lo, double hi) {
    std::vector<double> out;
    // f' = R cos(θ + φ) + d with R cos φ = b, R sin φ = c
    const double r = std::hypot(f.b, f.c);
    if (!(std::abs(f.d) < r) || !(hi > lo)) return out; // monotone (or not finite)
    const double phi = std::atan2(f.c, f.b), alpha = std::acos(-f.d / r); // α in (0, π)
    lattice(-phi - alpha, 2.0 * pi, lo, hi, out);
    lattice(-phi + alpha, 2.0 * pi, lo, hi, out);
    std::sort(out.begin(), out.end());
    out.erase(std::remove_if(out.begin(), out.end(), [&](double x) { return !(x > lo && x < hi); }),
              out.end());
    return out;
}

std::vector<double> sin_linear_roots(const SinLinear& f, double lo, double hi, bool include_lo,
                                     std::size_t* evaluations) {
    auto fd = [&](double th) { return sin_linear_value_slope(f, th); };
    return roots_of_monotone_pieces(f, fd, breakpoints(lo, hi, sin_linear_extrema(f, lo, hi)),
                                    include_lo, evaluations);
}

std::optional<double> sin_linear_root_near(const SinLinear& f, double x0, double reach,
                                           std::size_t* evaluations) {
    return newton_near([&](double th) { return sin_linear_value_slope(f, th); }, x0, reach,
                       evaluations);
}

double FlightForm::operator()(double u) const {
    // one sin and cos of u/2: 1 − cos u = 2 sin²(u/2) keeps its precision near u = 0
    const double sh = std::sin(0.5 * u), ch = std::cos(0.5 * u);
    return 2.0 * sh * (alpha * sh + (beta + gamma * u) * ch);
}

double FlightForm::slope(double u) const {
    return (alpha + gamma) * std::sin(u) + (beta + gamma * u) * std::cos(u);
}

namespace {

/// lo, hi and the points between them that split [lo, hi] into the pieces of level 2: the poles
/// of tan u and the zeros of h' = A/cos² u + γ (cos² u = −A/γ), A = α + γ, where
/// h = f'/cos u is monotone, so that f' has at most one zero on each piece.
std::vector<double> flight_form_pieces(const FlightForm& f, double lo, double hi) {
    std::vector<double> inner;
    lattice(0.5 * pi, pi, lo, hi, inner);
    const double a = f.alpha + f.gamma;
    if (f.gamma != 0.0) {
        const double c2 = -a / f.gamma;
        if (c2 > 0.0 && c2 <= 1.0) {
            const double x = std::acos(std::sqrt(c2)); // cos² u = c2 at u = kπ ± x
            lattice(x, pi, lo, hi, inner);
            lattice(-x, pi, lo, hi, inner);
        }
    }
    return breakpoints(lo, hi, std::move(inner));
}

/// f' and f'' = (α + 2γ) cos u − (β + γ u) sin u, from one sincos.
ValueSlope flight_form_slope_curvature(const FlightForm& f, double u) {
    const double s = std::sin(u), c = std::cos(u), k = f.beta + f.gamma * u;
    return {(f.alpha + f.gamma) * s + k * c, (f.alpha + 2.0 * f.gamma) * c - k * s};
}

} // namespace

std::vector<double> flight_form_extrema(const FlightForm& f, double lo, double hi,
                                        std::size_t* evaluations) {
    if (!(hi > lo)) return {};
    // level 2: on each piece f' has at most one zero, bracketed by a sign change
    std::vector<double> out = roots_of_monotone_pieces(
        [&](double u) { return f.slope(u); },
        [&](double u) { return flight_form_slope_curvature(f, u); }, flight_form_pieces(f, lo, hi),
        true, evaluations);
    // only those strictly inside the window
    out.erase(std::remove_if(out.begin(), out.end(), [&](double u) { return !(u > lo && u < hi); }),
              out.end());
    return out;
}

std::vector<double> flight_form_roots(const FlightForm& f, double lo, double hi, bool include_lo,
                                      std::size_t* evaluations) {
    auto fd = [&](double u) { return flight_form_value_slope(f, u); };
    // On each piece of level 2, f' has at most one zero u*, where f' changes sign. f is monotone
    // on either side of u*, so only three cases need u* itself (found by Newton on f'): f is 0
    // at an end of the piece, or f has the same sign at both ends and u* is an extremum towards
    // 0 (a minimum of a positive f, a maximum of a negative one), where there are two roots or
    // none. Where f changes sign over the piece, it has exactly one root there (f is monotone
    // on each side of u*); where u* is an extremum away from 0, none. This finds the roots of
    // flight_form_extrema's monotone pieces without refining every extremum.
    const std::vector<double> xs = hi > lo ? flight_form_pieces(f, lo, hi) : std::vector<double>{lo};
    std::size_t n = 0;
    const std::vector<ValueSlope> vs = values_at(fd, xs, n);
    RootList out{xs.front(), include_lo, {}};
    // one root in [a, b] where fa and fb have opposite signs and f has at most one extremum
    auto refine = [&](double a, double b, double fa, double fb) {
        if (!opposite_signs(fa, fb)) return;
        if (const auto r = newton_in_bracket(fd, a, b, fa, fb, n)) out.emit(*r);
    };
    for (std::size_t i = 0; i < xs.size(); ++i) {
        if (vs[i].f == 0.0) out.emit(xs[i]);
        if (i + 1 == xs.size()) break;
        const double a = xs[i], b = xs[i + 1], fa = vs[i].f, fb = vs[i + 1].f;
        const double da = vs[i].df, db = vs[i + 1].df;
        if (!opposite_signs(da, db) || opposite_signs(fa, fb)) { // monotone, or one root
            refine(a, b, fa, fb);
            continue;
        }
        if (fa != 0.0 && fb != 0.0 && (fa > 0.0) == (da > 0.0)) continue; // extremum away from 0
        const auto us = newton_in_bracket(
            [&](double u) { return flight_form_slope_curvature(f, u); }, a, b, da, db, n);
        if (!us || !(*us > a && *us < b)) {
            refine(a, b, fa, fb);
            continue;
        }
        ++n;
        const double fu = f(*us);
        refine(a, *us, fa, fu);
        if (fu == 0.0) out.emit(*us);
        refine(*us, b, fu, fb);
    }
    if (evaluations) *evaluations += n;
    return std::move(out.roots);
}

std::optional<double> flight_form_root_near(const FlightForm& f, double x0, double reach,
                                            std::size_t* evaluations) {
    return newton_near([&](double u) { return flight_form_value_slope(f, u); }, x0, reach,
                       evaluations);
}

} // namespace massx
