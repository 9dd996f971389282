// The implicit-curve walker (implicit_curve.hpp) on toy curves whose answers have closed forms,
// the way pagmo2 tests its algorithms on HS71: a circle (a linear function's minimum on it), a
// parabola with a fold (the walk must turn round its turning point in x) and arcs that leave
// their box (the minimum sits where the branch crosses the box's edge). No satellites here.

#include "massx/implicit_curve.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

using namespace massx;

namespace {

/// x² + y² = 1.
struct Circle {
    static double c(double x, double y) { return x * x + y * y - 1.0; }
    static Eigen::Vector2d dc(double x, double y) { return {2.0 * x, 2.0 * y}; }
    /// The roots in the other coordinate on the slice where one coordinate is v.
    static std::vector<double> other(CurveAxis, double v) {
        if (!(v * v <= 1.0)) return {};
        const double r = std::sqrt(1.0 - v * v);
        return {-r, r};
    }
};

/// x = y²: a fold at the origin, where the curve turns back in x.
struct Parabola {
    static double c(double x, double y) { return x - y * y; }
    static Eigen::Vector2d dc(double, double y) { return {1.0, -2.0 * y}; }
    static std::vector<double> other(CurveAxis fixed, double v) {
        if (fixed == CurveAxis::y) return {v * v};
        if (!(v >= 0.0)) return {};
        return {-std::sqrt(v), std::sqrt(v)};
    }
};

/// A shape's curve with the objective f = a x + b y, in the box of `d`; σ measured from 0 on
/// slices of fixed x and from the point's own x on slices of fixed y (both conventions of
/// origin<A> exercised). Newton on the slice for root_near, the shape's closed forms for the
/// slice's roots.
template <class Shape> class ToyCurve {
  public:
    ToyCurve(CurveDomain d, double a, double b) : d_(d), a_(a), b_(b) {}

    [[nodiscard]] CurveDomain domain() const { return d_; }

    CurveEval evaluate(double x, double y) {
        ++evaluations;
        return {true, Shape::c(x, y), a_ * x + b_ * y, Shape::dc(x, y), {a_, b_}};
    }

    std::optional<CurvePoint> accept(double x, double y, CurveEval* out) {
        const double tol = 1e-9 * d_.unit;
        if (x < d_.x_lo - tol || x > d_.x_hi + tol || y < d_.y_lo - tol || y > d_.y_hi + tol)
            return std::nullopt;
        x = std::clamp(x, d_.x_lo, d_.x_hi);
        y = std::clamp(y, d_.y_lo, d_.y_hi);
        const CurveEval ev = evaluate(x, y);
        if (!(std::abs(ev.c) <= 1e-12)) return std::nullopt;
        if (out) *out = ev;
        return CurvePoint{x, y, ev.f, true};
    }

    template <CurveAxis A> [[nodiscard]] double origin(double other) const {
        return A == CurveAxis::x ? 0.0 : other;
    }

    template <CurveAxis A>
    std::optional<double> root_near(double at, double origin, double sigma0, double reach) {
        const double o0 = origin + sigma0 / d_.scale;
        double o = o0;
        for (int k = 0; k < 40; ++k) {
            const double r = c_at<A>(at, o);
            const Eigen::Vector2d g = A == CurveAxis::x ? Shape::dc(at, o) : Shape::dc(o, at);
            const double d = A == CurveAxis::x ? g[1] : g[0];
            if (d == 0.0) return std::nullopt;
            const double step = r / d;
            o -= step;
            if (std::abs(step) <= 1e-15 * (1.0 + std::abs(o))) {
                if (!(std::abs(o - o0) * d_.scale <= reach)) return std::nullopt;
                return d_.scale * (o - origin);
            }
        }
        return std::nullopt;
    }

    template <CurveAxis A> auto residual(double at, double origin) {
        return [this, at, origin](double s) { return c_at<A>(at, origin + s / d_.scale); };
    }

    template <CurveAxis A>
    std::vector<double> roots_near(double at, double origin, double sigma0, double radius) {
        std::vector<double> out;
        for (const double o : in_box<A>(Shape::other(A, at))) {
            const double s = d_.scale * (o - origin);
            if (std::abs(s - sigma0) <= radius) out.push_back(s);
        }
        return out;
    }

    template <CurveAxis A> std::vector<double> roots_between(double at, double lo, double hi) {
        std::vector<double> out;
        for (const double o : in_box<A>(Shape::other(A, at)))
            if (o >= lo && o <= hi) out.push_back(o);
        return out;
    }

    int evaluations = 0;

  private:
    template <CurveAxis A> double c_at(double at, double o) const {
        return A == CurveAxis::x ? Shape::c(at, o) : Shape::c(o, at);
    }
    template <CurveAxis A> std::vector<double> in_box(const std::vector<double>& os) const {
        const double lo = A == CurveAxis::x ? d_.y_lo : d_.x_lo;
        const double hi = A == CurveAxis::x ? d_.y_hi : d_.x_hi;
        std::vector<double> out;
        for (const double o : os)
            if (o >= lo && o <= hi) out.push_back(o);
        return out;
    }

    CurveDomain d_;
    double a_, b_;
};

static_assert(ImplicitCurve<ToyCurve<Circle>>);

CurveDomain box(double x_lo, double x_hi, double y_lo, double y_hi) {
    CurveDomain d;
    d.x_lo = x_lo;
    d.x_hi = x_hi;
    d.y_lo = y_lo;
    d.y_hi = y_hi;
    d.unit = 1.0;
    d.scale = 1.0;
    d.link = 0.35;
    return d;
}

CurvePoint on_circle(double angle, double a, double b) {
    const double x = std::cos(angle), y = std::sin(angle);
    return {x, y, a * x + b * y, true};
}

// min a x + b y on the unit circle: −(a, b)/|(a, b)|, value −|(a, b)|. From starts on either
// side of it, parametrised by x (|y| large) and by y (|x| large).
TEST(ImplicitCurve, MinimizesALinearFunctionOnACircle) {
    for (const auto& [a, b] : {std::pair{1.0, 2.0}, std::pair{-3.0, 0.5}, std::pair{0.2, -1.0}}) {
        const double n = std::hypot(a, b), x_star = -a / n, y_star = -b / n;
        const double angle_star = std::atan2(y_star, x_star);
        for (const double offset : {-0.6, -0.2, 0.05, 0.3, 0.7}) {
            ToyCurve<Circle> curve(box(-2.0, 2.0, -2.0, 2.0), a, b);
            ImplicitCurveWalker walker(curve);
            const CurvePoint q = on_circle(angle_star + offset, a, b);
            const std::optional<CurvePoint> m = walker.minimize_on_branch(q);
            // from (-0.78, 0.62) the branch is parametrised by y, and the minimum (-0.196, 0.981)
            // lies 0.02 before the fold of x(y) at y = 1: the walk's steps (up to 8/48) pass
            // the fold, find no root beyond it and give up, leaving the point to SLSQP and to
            // the descent below (no wrong point is returned)
            const bool past_a_fold = a == 0.2 && offset == 0.7;
            if (past_a_fold) {
                EXPECT_FALSE(m);
            } else {
                ASSERT_TRUE(m) << a << " " << b << " " << offset;
            }
            // the descent alone gets there too (golden section: 1e-8 in s)
            const CurvePoint d = walker.descend_to_minimum(q);
            EXPECT_NEAR(d.x, x_star, 1e-6);
            EXPECT_NEAR(d.y, y_star, 1e-6);
            EXPECT_NEAR(d.value, -n, 1e-12);
            if (!m) continue;
            EXPECT_NEAR(m->x, x_star, 1e-9) << a << " " << b << " " << offset;
            EXPECT_NEAR(m->y, y_star, 1e-9) << a << " " << b << " " << offset;
            EXPECT_NEAR(m->value, -n, 1e-12);
            EXPECT_NEAR(Circle::c(m->x, m->y), 0.0, 1e-12);
            // verified: the check along the branch finds no better neighbour
            const CurvePoint v = walker.descend_to_minimum(*m);
            EXPECT_LE(v.value, m->value);
            EXPECT_NEAR(v.value, -n, 1e-12);
        }
    }
}

// A point off the circle by 1e-6 moves onto it: in y at fixed x, or in x on a y bound.
TEST(ImplicitCurve, ProjectsOntoTheCircle) {
    ToyCurve<Circle> curve(box(-2.0, 2.0, -2.0, 0.8), 1.0, 0.0);
    ImplicitCurveWalker walker(curve);
    double x = 0.6, y = -0.8 - 1e-6; // inside the box: moves in y
    walker.project(x, y);
    EXPECT_EQ(x, 0.6);
    EXPECT_NEAR(y, -0.8, 1e-15);
    x = 0.6 + 1e-6;
    y = 0.8; // on the bound y_hi: moves in x
    walker.project(x, y);
    EXPECT_EQ(y, 0.8);
    EXPECT_NEAR(x, 0.6, 1e-15);
}

// min y on x = y² in [−1, 4] × [−1.5, 2]: (2.25, −1.5), on the box's y_lo. From (2.25, 1.5) the
// branch, parametrised by x there, runs down to the fold at x = 0 and turns back: the walk in
// x cannot pass it (no root on the slices x < 0), and the check along the branch, taking the
// tangent anew, follows it round the fold to the lower arm and down to the box.
TEST(ImplicitCurve, FollowsACurveRoundItsFold) {
    ToyCurve<Parabola> curve(box(-1.0, 4.0, -1.5, 2.0), 0.0, 1.0);
    ImplicitCurveWalker walker(curve);
    const CurvePoint q{2.25, 1.5, 1.5, true};
    const std::optional<CurvePoint> m = walker.minimize_on_branch(q);
    // no minimum of y on the upper arm: the refinement gives up rather than invent one
    if (m) {
        EXPECT_GE(m->y, 0.0);
    }
    const CurvePoint v = walker.descend_to_minimum(m ? *m : q);
    EXPECT_NEAR(v.y, -1.5, 1e-9);
    EXPECT_NEAR(v.x, 2.25, 1e-8);
    EXPECT_NEAR(v.value, -1.5, 1e-9);
    EXPECT_NEAR(Parabola::c(v.x, v.y), 0.0, 1e-12);
}

// Through the fold itself: from the lower arm near the vertex, min x on x = y² is the vertex
// (0, 0), where the parametrisation by y is smooth (x = y², dx/dy = 0 there).
TEST(ImplicitCurve, FindsTheFoldsTurningPointAsAMinimum) {
    for (const double y0 : {-0.4, 0.3}) {
        ToyCurve<Parabola> curve(box(-1.0, 4.0, -1.5, 2.0), 1.0, 0.0);
        ImplicitCurveWalker walker(curve);
        const CurvePoint q{y0 * y0, y0, y0 * y0, true};
        const std::optional<CurvePoint> m = walker.minimize_on_branch(q);
        ASSERT_TRUE(m) << y0;
        EXPECT_NEAR(m->y, 0.0, 1e-9) << y0;
        EXPECT_NEAR(m->x, 0.0, 1e-15) << y0;
    }
}

// min y on the arc of the unit circle in x ∈ [0.5, 2]: the circle's own minimum (0, −1) is
// outside the box, the arc's is where it leaves the box, (0.5, −√0.75), found exactly on the
// edge's slice; the descent alone finds it by bisection to 1e-10.
TEST(ImplicitCurve, StopsWhereTheCurveLeavesItsBox) {
    const double y_edge = -std::sqrt(0.75);
    for (const double start : {0.0, -0.3, 0.5}) {
        ToyCurve<Circle> curve(box(0.5, 2.0, -2.0, 2.0), 0.0, 1.0);
        ImplicitCurveWalker walker(curve);
        const CurvePoint q = on_circle(start, 0.0, 1.0);
        const std::optional<CurvePoint> m = walker.minimize_on_branch(q);
        ASSERT_TRUE(m) << start;
        EXPECT_EQ(m->x, 0.5) << start;
        EXPECT_NEAR(m->y, y_edge, 1e-15) << start;
        EXPECT_TRUE(walker.on_edge(*m));
        const CurvePoint d = walker.descend_to_minimum(q);
        EXPECT_NEAR(d.x, 0.5, 1e-9) << start;
        EXPECT_NEAR(d.y, y_edge, 1e-9) << start;
    }
}

// The same arc in a box cut in y instead (y ∈ [−0.6, 2]): the branch, parametrised by y, meets
// the parameter's own bound, at (0.8, −0.6).
TEST(ImplicitCurve, StopsAtTheParametersOwnBound) {
    ToyCurve<Circle> curve(box(-2.0, 2.0, -0.6, 2.0), 0.0, 1.0);
    ImplicitCurveWalker walker(curve);
    const CurvePoint q = on_circle(0.1, 0.0, 1.0);
    const std::optional<CurvePoint> m = walker.minimize_on_branch(q);
    ASSERT_TRUE(m);
    EXPECT_NEAR(m->y, -0.6, 1e-15); // q.y + (edge - q.y)
    EXPECT_NEAR(m->x, 0.8, 1e-15);
}

} // namespace
