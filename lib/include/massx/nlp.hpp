#pragma once
/// A small nonlinear program and a local solver for it (NLopt's LD_SLSQP behind the scenes).
///
/// The problem (NlpProblem) states dimension, box bounds, how many equality and inequality
/// constraints it has, their feasibility tolerances, and one fitness call that returns the
/// objective, every constraint and, when asked, every gradient at x (after pagmo2's
/// problem/algorithm split, `problems/hock_schittkowski_71.hpp` ↔ `algorithms/nlopt.cpp`). The
/// solver (solve_local) knows nothing of the problem's meaning.
///
/// One fitness call per point: NLopt calls the objective callback and then the constraint
/// callbacks at the same x, SLSQP asks for the objective again, with its gradient, at the end
/// of a line search, and comes back to an earlier iterate when a line search fails. The solver
/// caches the fitness of every point of one solve by the bits of x, so that all of these cost
/// one call of NlpProblem::fitness (two if the first call was without the gradient and the
/// problem did not fill it).
///
/// The solver verifies what NLopt returns: NLopt 2.7.1 can report success at an infeasible
/// point, so the best feasible point seen in the callbacks is kept, and the returned point's
/// bounds and constraints are checked again.

#include <cstddef>
#include <vector>

namespace massx {

/// Everything a problem says about one point x, from one evaluation.
struct Fitness {
    double f = 0.0;            ///< objective, minimised
    std::vector<double> eq;    ///< h_i(x), i < n_eq: wanted h = 0
    std::vector<double> ineq;  ///< c_j(x), j < n_ineq: wanted c ≤ 0
    /// Gradients with respect to x, either all empty (not computed) or all filled:
    std::vector<double> grad_f;    ///< ∂f/∂x_k at [k], dim values
    std::vector<double> grad_eq;   ///< ∂h_i/∂x_k at [i·dim + k], n_eq·dim values (row-major,
                                   ///< NLopt's mconstraint layout)
    std::vector<double> grad_ineq; ///< ∂c_j/∂x_k at [j·dim + k], n_ineq·dim values

    [[nodiscard]] bool has_gradient() const { return !grad_f.empty(); }
};

struct NlpBounds {
    std::vector<double> lower, upper; ///< box bounds, finite, dim values each
};

/// A nonlinear program: min f(x) over lower ≤ x ≤ upper subject to h(x) = 0, c(x) ≤ 0.
///
/// fitness must be a pure function of x: the solver evaluates a point once and reuses the
/// result for every callback NLopt makes at that point.
class NlpProblem {
  public:
    NlpProblem() = default;
    NlpProblem(const NlpProblem&) = default;
    NlpProblem& operator=(const NlpProblem&) = default;
    NlpProblem(NlpProblem&&) = default;
    NlpProblem& operator=(NlpProblem&&) = default;
    virtual ~NlpProblem() = default;

    [[nodiscard]] virtual std::size_t dim() const = 0;
    [[nodiscard]] virtual NlpBounds bounds() const = 0;
    [[nodiscard]] virtual std::size_t n_eq() const { return 0; }
    [[nodiscard]] virtual std::size_t n_ineq() const { return 0; }
    /// Feasibility tolerances in the constraints' own units: n_eq() values for |h_i| first,
    /// then n_ineq() values for c_j (pagmo's c_tol). NLopt's SLSQP stops on xtol/ftol only at
    /// a point within them, and only such a point counts as feasible here.
    [[nodiscard]] virtual std::vector<double> tolerances() const = 0;
    /// The objective and constraints at x[0..dim); with_gradient: their gradients too. A problem
    /// whose gradients come for free may fill them always; the solver then reuses them.
    [[nodiscard]] virtual Fitness fitness(const double* x, bool with_gradient) const = 0;
};

struct LocalOptions {
    double xtol_abs = 1e-13; ///< on every coordinate
    double ftol_rel = 1e-15;
    int max_evaluations = 400; ///< NLopt's maxeval: objective callbacks
};

struct NlpResult {
    std::vector<double> x;
    double value = 0.0;
    double max_violation = 0.0; ///< of constraints, in their own units (0 when all hold)
    bool feasible = false;      ///< every constraint within its tolerance and x within bounds
    int nlopt_code = 0;         ///< NLopt's return code (negative: failure, 6: roundoff limited)
    int evaluations = 0;        ///< calls of NlpProblem::fitness, the final check included
    int callbacks = 0;          ///< NLopt's calls of the objective and constraint callbacks
};

/// Refines x0 (clamped into the bounds) with NLopt LD_SLSQP; returns the best feasible point
/// seen (or the returned one if none was feasible, or if it is no worse), re-verified.
/// Exceptions thrown by fitness propagate with their type; std::invalid_argument when the
/// problem is inconsistent (sizes, bounds, start), std::runtime_error naming the NLopt call
/// that refused its arguments.
[[nodiscard]] NlpResult solve_local(const NlpProblem& problem, std::vector<double> x0,
                                    const LocalOptions& options = {});

} // namespace massx
