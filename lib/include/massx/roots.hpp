#pragma once
/// Root finding on an interval: one scan, every root once, in increasing order.
///
/// Generic numerics (it knows nothing of orbits): the safety analysis's closest approaches, the
/// optimiser's along-track passes and the error budget's exact bounds find zeros of a smooth
/// function of one variable on a window this way. (The drift-stop roots and the optimiser's
/// slices have closed forms whose roots are bracketed exactly instead, trig_forms.hpp, under the
/// same rules for window ends and repeated roots.) The scan samples f on a uniform grid that contains both ends of the window,
/// brackets every sign change between neighbouring samples and refines it with TOMS 748
/// (Boost.Math). Where |f| has a local minimum at a sample without a sign change, a
/// golden-section search looks for a double crossing between the neighbouring samples. The
/// rules, which every caller relies on:
///   - roots are reported in strictly increasing order, each once: two roots closer than
///     root_tolerance(x) are one root (the first is kept);
///   - every root lies inside the window: [lo, hi], or (lo + root_tolerance(lo), hi] when the
///     low end is excluded (a root at an excluded end stays excluded when rounding moves it);
///   - a root at an end of the window is found even when rounding puts f's sign change a hair
///     outside it: f is also evaluated root_tolerance beyond each included end, and a root found
///     there is reported at the end itself;
///   - a sample where f is exactly 0 is a root; a sample where f is not finite breaks the
///     brackets on either side of it.

#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

namespace massx {

/// Two roots closer than this are one root, and a root this close outside an included window
/// end is reported at the end. TOMS 748 brackets a simple root to a few ulps; the rounding of
/// a residual of size F with slope F' moves it by ~1e-16·F/F', far below 1e-9 relative for the
/// well-scaled residuals of massx. Roots closer than 1e-9 (relative) are a double root split
/// by rounding, which no caller can tell apart.
[[nodiscard]] double root_tolerance(double x);

/// The root of f in the sign-changing bracket [a, b] (fa = f(a), fb = f(b), fa·fb ≤ 0) by TOMS
/// 748 to full precision; nullopt when f turns non-finite inside the bracket.
[[nodiscard]] std::optional<double> refine_bracket(const std::function<double(double)>& f,
                                                   double a, double b, double fa, double fb);

/// Golden-section search for a minimum of f on [a, b] until the bracket is narrower than tol
/// (at most max_iter steps); returns the better of the last two interior points.
[[nodiscard]] double golden_section_min(const std::function<double(double)>& f, double a, double b,
                                        double tol, int max_iter);

struct RootWindow {
    double lo = 0.0, hi = 0.0;
    bool include_lo = true; ///< whether a root at lo counts (hi always does)
};

/// Scans f on the window at samples no farther apart than `step` (the last one exactly at hi)
/// and calls on_root(x) for each root in increasing order; stops early when on_root returns
/// false. Samples are taken as the scan goes, so stopping early saves the rest. Returns the
/// number of evaluations of f. Throws std::invalid_argument for a non-finite window or step,
/// or more than 1e8 samples.
std::size_t scan_roots(const std::function<double(double)>& f, const RootWindow& w, double step,
                       const std::function<bool(double)>& on_root);

/// The first max_roots roots of f on the window (scan_roots collected).
[[nodiscard]] std::vector<double> find_roots(const std::function<double(double)>& f,
                                             const RootWindow& w, double step,
                                             std::size_t max_roots,
                                             std::size_t* evaluations = nullptr);

/// The same from samples already taken: fs[i] = f(xs[i]) with xs strictly increasing, the
/// window being [xs.front(), xs.back()] (the low end included or not). f is called only to
/// refine brackets, to look for double crossings and to look past the window's ends.
[[nodiscard]] std::vector<double> roots_of_samples(const std::function<double(double)>& f,
                                                   const std::vector<double>& xs,
                                                   const std::vector<double>& fs, bool include_lo,
                                                   std::size_t max_roots,
                                                   std::size_t* evaluations = nullptr);

} // namespace massx
