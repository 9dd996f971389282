#include "massx/roots.hpp"

#include <boost/math/tools/toms748_solve.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>

namespace massx {

double root_tolerance(double x) { return 1e-9 * std::max(1.0, std::abs(x)); }

std::optional<double> refine_bracket(const std::function<double(double)>& f, double a, double b,
                                     double fa, double fb) {
    if (fa == 0.0) return a;
    if (fb == 0.0) return b;
    if (!std::isfinite(fa) || !std::isfinite(fb) || (fa < 0.0) == (fb < 0.0)) return std::nullopt;
    // TOMS 748 converges in a handful of steps on a smooth bracket; 200 is only a safeguard
    std::uintmax_t iters = 200;
    try {
        const auto br = boost::math::tools::toms748_solve(
            f, a, b, fa, fb, boost::math::tools::eps_tolerance<double>(), iters);
        return 0.5 * (br.first + br.second);
    } catch (const std::domain_error&) { // f turned non-finite inside the bracket
        return std::nullopt;
    }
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

namespace {

/// Takes the samples of f in increasing x one at a time and emits the roots between them.
class Scanner {
  public:
    Scanner(std::function<double(double)> f, const RootWindow& w,
            std::function<bool(double)> on_root)
        : f_(std::move(f)), w_(w), on_root_(std::move(on_root)) {}

    /// Feeds the next sample; false once on_root has asked to stop.
    bool feed(double x, double fx) {
        if (stopped_) return false;
        if (n_ == 0) {
            if (w_.include_lo) look_outside(x, fx, -1.0);
            if (fx == 0.0) emit(x);
        } else {
            const double a = x1_, fa = f1_;
            if (fx == 0.0) {
                if (n_ >= 2 || fa != 0.0) emit(x);
            } else if (std::isfinite(fa) && std::isfinite(fx) && fa != 0.0 &&
                       (fa < 0.0) != (fx < 0.0)) {
                bracket(a, x, fa, fx);
            } else if (n_ >= 2 && std::isfinite(f0_) && std::isfinite(fa) && std::isfinite(fx) &&
                       f0_ != 0.0 && fa != 0.0 && (f0_ < 0.0) == (fa < 0.0) &&
                       std::abs(fa) < std::abs(f0_) && std::abs(fa) <= std::abs(fx)) {
                double_crossing(x0_, f0_, x, fx, fa);
            }
        }
        x0_ = x1_;
        f0_ = f1_;
        x1_ = x;
        f1_ = fx;
        ++n_;
        return !stopped_;
    }

    /// After the last sample (at hi): a root just beyond hi belongs to hi.
    void finish() {
        if (n_ > 0 && !stopped_) look_outside(x1_, f1_, 1.0);
    }

    [[nodiscard]] std::size_t extra_evaluations() const { return extra_; }

  private:
    double eval(double x) {
        ++extra_;
        return f_(x);
    }

    void emit(double x) {
        if (stopped_) return;
        x = std::clamp(x, w_.lo, w_.hi);
        // an excluded low end excludes a root that rounding puts a hair inside it
        if (!w_.include_lo && !(x > w_.lo + root_tolerance(w_.lo))) return;
        if (have_last_ && x <= last_ + root_tolerance(last_)) return;
        have_last_ = true;
        last_ = x;
        if (!on_root_(x)) stopped_ = true;
    }

    void bracket(double a, double b, double fa, double fb) {
        if (const auto r = refine_bracket([this](double x) { return eval(x); }, a, b, fa, fb))
            emit(*r);
    }

    void double_crossing(double left, double fl, double b, double fb, double fa) {
        const double sgn = fa > 0.0 ? 1.0 : -1.0;
        const double xm = golden_section_min([&](double x) { return sgn * eval(x); }, left, b,
                                             1e-14 * std::max(1.0, std::abs(b)), 60);
        const double fm = eval(xm);
        if (!(fm == 0.0 || (fm < 0.0) != (fa < 0.0))) return;
        if (fm == 0.0) {
            emit(xm);
            return;
        }
        bracket(left, xm, fl, fm);
        bracket(xm, b, fm, fb);
    }

    /// A sign change between an included end x and a point root_tolerance beyond it.
    void look_outside(double x, double fx, double dir) {
        if (fx == 0.0 || !std::isfinite(fx)) return;
        const double y = x + dir * root_tolerance(x);
        const double fy = eval(y);
        if (std::isfinite(fy) && (fy == 0.0 || (fy < 0.0) != (fx < 0.0))) emit(x);
    }

    // by value: the callers' callables may be temporaries converted at the call
    std::function<double(double)> f_;
    RootWindow w_;
    std::function<bool(double)> on_root_;
    double x0_ = 0, f0_ = 0, x1_ = 0, f1_ = 0;
    std::size_t n_ = 0, extra_ = 0;
    bool have_last_ = false, stopped_ = false;
    double last_ = 0.0;
};

} // namespace

std::size_t scan_roots(const std::function<double(double)>& f, const RootWindow& w, double step,
                       const std::function<bool(double)>& on_root) {
    if (!std::isfinite(w.lo) || !std::isfinite(w.hi) || !std::isfinite(step) || !(step > 0.0))
        throw std::invalid_argument("scan_roots: the window and the step must be finite, step > 0");
    if (w.hi < w.lo) return 0;
    if ((w.hi - w.lo) / step > 1e8)
        throw std::invalid_argument("scan_roots: more than 1e8 samples asked for");
    const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil((w.hi - w.lo) / step)));
    Scanner sc(f, w, on_root);
    std::size_t evals = 0;
    bool go = true;
    for (std::size_t i = 0; i <= n && go; ++i) {
        // i·(hi − lo)/n, not lo + i·step: the grid ends exactly at hi
        const double x = i == n ? w.hi : w.lo + (w.hi - w.lo) * (static_cast<double>(i) / static_cast<double>(n));
        double fx = f(x);
        ++evals;
        if (i == 0 && fx == 0.0 && !w.include_lo) {
            // an excluded root at lo: take the first sample just inside instead
            const double inside = w.lo + 1e-6 * (w.hi - w.lo) / static_cast<double>(n);
            fx = f(inside);
            ++evals;
            go = sc.feed(inside, fx);
            continue;
        }
        go = sc.feed(x, fx);
        if (w.hi == w.lo) break;
    }
    if (go) sc.finish();
    return evals + sc.extra_evaluations();
}

std::vector<double> find_roots(const std::function<double(double)>& f, const RootWindow& w,
                               double step, std::size_t max_roots, std::size_t* evaluations) {
    std::vector<double> roots;
    if (max_roots == 0) return roots;
    const std::size_t n = scan_roots(f, w, step, [&](double x) {
        roots.push_back(x);
        return roots.size() < max_roots;
    });
    if (evaluations) *evaluations += n;
    return roots;
}

std::vector<double> roots_of_samples(const std::function<double(double)>& f,
                                     const std::vector<double>& xs, const std::vector<double>& fs,
                                     bool include_lo, std::size_t max_roots,
                                     std::size_t* evaluations) {
    std::vector<double> roots;
    if (xs.empty() || xs.size() != fs.size() || max_roots == 0) return roots;
    const RootWindow w{xs.front(), xs.back(), include_lo};
    auto on_root = [&](double x) {
        roots.push_back(x);
        return roots.size() < max_roots;
    };
    Scanner sc(f, w, on_root);
    std::size_t evals = 0;
    bool go = true;
    for (std::size_t i = 0; i < xs.size() && go; ++i) {
        if (i == 0 && fs[0] == 0.0 && !include_lo && xs.size() > 1) {
            const double inside = xs[0] + 1e-6 * (xs[1] - xs[0]);
            ++evals;
            go = sc.feed(inside, f(inside));
            continue;
        }
        go = sc.feed(xs[i], fs[i]);
    }
    if (go) sc.finish();
    if (evaluations) *evaluations += evals + sc.extra_evaluations();
    return roots;
}

} // namespace massx
