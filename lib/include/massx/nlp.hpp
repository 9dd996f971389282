#pragma once
/// A small nonlinear program and a local solver for it (NLopt's LD_SLSQP behind the scenes).
///
/// The program knows nothing of satellites and the solver nothing of the program's meaning
/// (after pagmo2's problem/algorithm split). The solver verifies what NLopt returns: NLopt 2.7.1
/// can report success at an infeasible point, so the best feasible point seen in the callbacks
/// is kept, and the returned point's constraints and bounds are evaluated again.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace massx {

/// f(x, grad): the value at x; when grad is not null, also writes ∂f/∂x into grad[0..dim).
using NlpFunction = std::function<double(const double* x, double* grad)>;

struct Nlp {
    std::size_t dim = 0;
    std::vector<double> lower, upper; ///< box bounds, finite
    NlpFunction objective;            ///< minimised
    std::vector<NlpFunction> equalities;   ///< h(x) = 0
    std::vector<NlpFunction> inequalities; ///< c(x) ≤ 0
    std::vector<double> equality_tol, inequality_tol; ///< feasibility tolerances, one each
};

struct LocalOptions {
    double xtol_abs = 1e-13; ///< on every coordinate
    double ftol_rel = 1e-15;
    int max_evaluations = 400;
};

struct NlpResult {
    std::vector<double> x;
    double value = 0.0;
    double max_violation = 0.0; ///< of constraints, in their own units (0 when all hold)
    bool feasible = false;      ///< every constraint within its tolerance and x within bounds
    int nlopt_code = 0;         ///< NLopt's return code (negative: failure, 6: roundoff limited)
    int evaluations = 0;        ///< objective evaluations
};

/// Refines x0 with NLopt LD_SLSQP; returns the best feasible point seen (or the returned one if
/// none was feasible), re-evaluated. Exceptions thrown by the program's functions propagate.
[[nodiscard]] NlpResult solve_local(const Nlp& nlp, std::vector<double> x0,
                                    const LocalOptions& options = {});

} // namespace massx
