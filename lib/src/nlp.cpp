#include "massx/nlp.hpp"

#include <nlopt.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace massx {

namespace {

/// The NLopt handle, destroyed on every way out of solve_local.
struct NloptDestroy {
    void operator()(nlopt_opt opt) const noexcept { nlopt_destroy(opt); }
};
using NloptHandle = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, NloptDestroy>;

/// Throws std::runtime_error naming the NLopt call when it refused its arguments.
void check(nlopt_result r, nlopt_opt opt, const char* call) {
    if (r >= 0) return;
    std::string what =
        std::string("solve_local: ") + call + " failed: " + nlopt_result_to_string(r);
    if (const char* msg = nlopt_get_errmsg(opt)) what += std::string(" (") + msg + ")";
    throw std::runtime_error(what);
}

struct Verdict {
    double worst = 0.0; ///< largest constraint violation, in the constraints' units
    bool feasible = false;
};

/// The problem seen through a cache of every point evaluated in this solve, keyed by the bits
/// of x: NLopt's objective, equality and inequality callbacks at one x cost one fitness call,
/// and so does a point SLSQP comes back to (it restarts from an earlier iterate when its line
/// search fails). At most one entry per objective evaluation, so at most max_evaluations + 1.
/// The entries are flat arrays with an open-addressing hash index on the bits (a long solve
/// has hundreds of points): no allocation per point for the cache itself.
class Evaluator {
  public:
    Evaluator(const NlpProblem& problem, NlpBounds bounds, std::vector<double> tol)
        : problem_(problem), n_(problem.dim()), n_eq_(problem.n_eq()),
          n_ineq_(problem.n_ineq()), bounds_(std::move(bounds)), tol_(std::move(tol)) {
        keys_.reserve(32 * n_); // most solves need fewer points; more grow the arrays
        fits_.reserve(32);
        slots_.assign(64, 0);
    }
    Evaluator(const Evaluator&) = delete;
    Evaluator& operator=(const Evaluator&) = delete;

    /// The fitness at x, from the cache when x was evaluated before (with its gradient, if
    /// needed). While `tracking`, a new point that is feasible and better than the best so far
    /// becomes the best. The reference is valid until the next call.
    const Fitness& at(const double* x, bool with_gradient) {
        auto usable = [&](std::size_t i) { return !with_gradient || fits_[i].has_gradient(); };
        if (last_ != none && same(last_, x) && usable(last_)) return fits_[last_];
        std::size_t slot = hash(x) & (slots_.size() - 1), it = none;
        for (; slots_[slot] != 0; slot = (slot + 1) & (slots_.size() - 1))
            if (same(slots_[slot] - 1, x)) {
                it = slots_[slot] - 1;
                break;
            }
        if (it != none && usable(it)) {
            last_ = it;
            return fits_[it];
        }
        ++evaluations;
        Fitness fit = problem_.fitness(x, with_gradient);
        validate(fit, with_gradient);
        if (it == none) {
            for (std::size_t i = 0; i < n_; ++i) keys_.push_back(std::bit_cast<std::uint64_t>(x[i]));
            fits_.push_back(std::move(fit));
            it = fits_.size() - 1;
            slots_[slot] = static_cast<std::uint32_t>(it + 1);
            if (2 * fits_.size() > slots_.size()) rehash(2 * slots_.size());
        } else {
            fits_[it] = std::move(fit); // the same values, now with the gradient
        }
        last_ = it;
        if (tracking) {
            const Fitness& f = fits_[it];
            if (verdict(x, f).feasible && std::isfinite(f.f) &&
                (best_ == none || f.f < fits_[best_].f))
                best_ = it;
        }
        return fits_[it];
    }

    /// Bounds and constraints at x, whose fitness is fit.
    [[nodiscard]] Verdict verdict(const double* x, const Fitness& fit) const {
        Verdict v;
        bool ok = true;
        for (std::size_t i = 0; i < n_; ++i)
            if (!(x[i] >= bounds_.lower[i] && x[i] <= bounds_.upper[i])) ok = false;
        for (std::size_t i = 0; i < n_eq_; ++i) {
            const double h = std::abs(fit.eq[i]);
            v.worst = std::max(v.worst, h);
            if (!(h <= tol_[i])) ok = false;
        }
        for (std::size_t j = 0; j < n_ineq_; ++j) {
            const double c = fit.ineq[j];
            v.worst = std::max(v.worst, std::max(c, 0.0));
            if (!(c <= tol_[n_eq_ + j])) ok = false;
        }
        if (std::isnan(v.worst)) ok = false;
        v.feasible = ok;
        return v;
    }

    [[nodiscard]] bool has_best() const { return best_ != none; }
    [[nodiscard]] std::vector<double> best_x() const {
        std::vector<double> x(n_);
        for (std::size_t i = 0; i < n_; ++i) x[i] = std::bit_cast<double>(keys_[best_ * n_ + i]);
        return x;
    }
    [[nodiscard]] double best_value() const { return fits_[best_].f; }

    /// Called from inside a callback: keeps the exception for solve_local to rethrow and
    /// stops NLopt (NLopt 2.7.1 would otherwise turn it into runtime_error("nlopt failure")).
    void fail() noexcept {
        if (!error) error = std::current_exception();
        (void)nlopt_force_stop(opt); // fails only for a null handle
    }

    nlopt_opt opt = nullptr;
    std::exception_ptr error;
    bool tracking = true;
    int evaluations = 0;
    int callbacks = 0;

  private:
    static constexpr std::size_t none = static_cast<std::size_t>(-1);

    /// A hash of the bits of x (splitmix64's finaliser over the words).
    [[nodiscard]] std::size_t hash(const double* x) const {
        std::uint64_t h = 0x9e3779b97f4a7c15ULL;
        for (std::size_t i = 0; i < n_; ++i) {
            h ^= std::bit_cast<std::uint64_t>(x[i]) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
            h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ULL;
            h = (h ^ (h >> 27)) * 0x94d049bb133111ebULL;
            h ^= h >> 31;
        }
        return static_cast<std::size_t>(h);
    }

    /// The index rebuilt with `size` slots (a power of two, more than twice the entries).
    void rehash(std::size_t size) {
        slots_.assign(size, 0);
        std::vector<double> x(n_);
        for (std::size_t e = 0; e < fits_.size(); ++e) {
            for (std::size_t i = 0; i < n_; ++i) x[i] = std::bit_cast<double>(keys_[e * n_ + i]);
            std::size_t slot = hash(x.data()) & (size - 1);
            while (slots_[slot] != 0) slot = (slot + 1) & (size - 1);
            slots_[slot] = static_cast<std::uint32_t>(e + 1);
        }
    }

    /// Whether entry i is the point x, bit for bit.
    [[nodiscard]] bool same(std::size_t i, const double* x) const {
        const std::uint64_t* k = keys_.data() + i * n_;
        for (std::size_t j = 0; j < n_; ++j)
            if (k[j] != std::bit_cast<std::uint64_t>(x[j])) return false;
        return true;
    }

    void validate(const Fitness& f, bool with_gradient) const {
        if (f.eq.size() != n_eq_ || f.ineq.size() != n_ineq_)
            throw std::invalid_argument("solve_local: fitness returned " +
                                        std::to_string(f.eq.size()) + " equalities and " +
                                        std::to_string(f.ineq.size()) + " inequalities, not " +
                                        std::to_string(n_eq_) + " and " +
                                        std::to_string(n_ineq_));
        if (with_gradient && !f.has_gradient())
            throw std::invalid_argument("solve_local: fitness returned no gradient when asked");
        if (f.has_gradient() && (f.grad_f.size() != n_ || f.grad_eq.size() != n_eq_ * n_ ||
                                 f.grad_ineq.size() != n_ineq_ * n_))
            throw std::invalid_argument("solve_local: fitness returned gradients of wrong size");
    }

    const NlpProblem& problem_;
    std::size_t n_, n_eq_, n_ineq_;
    NlpBounds bounds_;
    std::vector<double> tol_;
    std::vector<std::uint64_t> keys_; ///< the bits of entry i's x at [i·n_, (i + 1)·n_)
    std::vector<Fitness> fits_;
    std::vector<std::uint32_t> slots_; ///< entry index + 1, 0 for an empty slot
    std::size_t last_ = none, best_ = none;
};

double objective_cb(unsigned, const double* x, double* grad, void* data) {
    auto* e = static_cast<Evaluator*>(data);
    if (e->error) return 0.0;
    try {
        ++e->callbacks;
        const Fitness& fit = e->at(x, grad != nullptr);
        if (grad) std::copy(fit.grad_f.begin(), fit.grad_f.end(), grad);
        return fit.f;
    } catch (...) {
        e->fail();
        return 0.0;
    }
}

template <bool equality>
void constraints_cb(unsigned m, double* result, unsigned, const double* x, double* grad,
                    void* data) {
    auto* e = static_cast<Evaluator*>(data);
    std::fill(result, result + m, 0.0);
    if (e->error) return;
    try {
        ++e->callbacks;
        const Fitness& fit = e->at(x, grad != nullptr);
        const std::vector<double>& c = equality ? fit.eq : fit.ineq;
        std::copy(c.begin(), c.end(), result);
        if (grad) {
            const std::vector<double>& g = equality ? fit.grad_eq : fit.grad_ineq;
            std::copy(g.begin(), g.end(), grad);
        }
    } catch (...) {
        e->fail();
    }
}

} // namespace

NlpResult solve_local(const NlpProblem& problem, std::vector<double> x0, const LocalOptions& o) {
    const std::size_t n = problem.dim();
    NlpBounds bounds = problem.bounds();
    std::vector<double> tol = problem.tolerances();
    const std::size_t n_eq = problem.n_eq(), n_ineq = problem.n_ineq();
    if (n == 0 || x0.size() != n || bounds.lower.size() != n || bounds.upper.size() != n ||
        tol.size() != n_eq + n_ineq)
        throw std::invalid_argument("solve_local: inconsistent program");
    for (const double t : tol)
        if (!std::isfinite(t) || t < 0.0)
            throw std::invalid_argument("solve_local: tolerances must be finite and >= 0");
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(bounds.lower[i]) || !std::isfinite(bounds.upper[i]) ||
            !(bounds.lower[i] <= bounds.upper[i]) || !std::isfinite(x0[i]))
            throw std::invalid_argument("solve_local: bounds and start must be finite and ordered");
        x0[i] = std::clamp(x0[i], bounds.lower[i], bounds.upper[i]);
    }

    Evaluator ev(problem, bounds, tol);
    const NloptHandle handle(nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(n)));
    nlopt_opt opt = handle.get();
    if (!opt) throw std::runtime_error("solve_local: nlopt_create failed");
    ev.opt = opt;
    check(nlopt_set_lower_bounds(opt, bounds.lower.data()), opt, "nlopt_set_lower_bounds");
    check(nlopt_set_upper_bounds(opt, bounds.upper.data()), opt, "nlopt_set_upper_bounds");
    check(nlopt_set_min_objective(opt, objective_cb, &ev), opt, "nlopt_set_min_objective");
    if (n_eq > 0)
        check(nlopt_add_equality_mconstraint(opt, static_cast<unsigned>(n_eq),
                                             constraints_cb<true>, &ev, tol.data()),
              opt, "nlopt_add_equality_mconstraint");
    if (n_ineq > 0)
        check(nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(n_ineq),
                                               constraints_cb<false>, &ev, tol.data() + n_eq),
              opt, "nlopt_add_inequality_mconstraint");
    check(nlopt_set_xtol_abs1(opt, o.xtol_abs), opt, "nlopt_set_xtol_abs1");
    check(nlopt_set_ftol_rel(opt, o.ftol_rel), opt, "nlopt_set_ftol_rel");
    check(nlopt_set_maxeval(opt, o.max_evaluations), opt, "nlopt_set_maxeval");

    std::vector<double> x = x0;
    double value = 0.0;
    const nlopt_result code = nlopt_optimize(opt, x.data(), &value);
    if (ev.error) std::rethrow_exception(ev.error);
    ev.tracking = false;

    NlpResult r;
    r.nlopt_code = static_cast<int>(code);
    // The returned point is verified, bounds and constraints (from the cache: NLopt returns a
    // point it evaluated); the best feasible point seen wins if it is infeasible or worse.
    for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(x[i])) x = x0;
    Fitness fit = ev.at(x.data(), false);
    Verdict v = ev.verdict(x.data(), fit);
    if (ev.has_best() && (!v.feasible || ev.best_value() < fit.f)) {
        x = ev.best_x();
        fit = ev.at(x.data(), false);
        v = ev.verdict(x.data(), fit);
    }
    r.x = std::move(x);
    r.value = fit.f;
    r.max_violation = v.worst;
    r.feasible = v.feasible && std::isfinite(fit.f);
    r.evaluations = ev.evaluations;
    r.callbacks = ev.callbacks;
    return r;
}

} // namespace massx
