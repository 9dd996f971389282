#include "massx/nlp.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

namespace massx {

namespace {

struct Context {
    const Nlp* nlp;
    const NlpFunction* f;
    std::exception_ptr error;
    nlopt_opt opt;
    // best feasible point seen by the objective callback
    std::vector<double> best_x;
    double best_value = std::numeric_limits<double>::infinity();
    int evaluations = 0;
};

double violation(const Nlp& nlp, const double* x, bool* feasible) {
    double worst = 0.0;
    bool ok = true;
    for (std::size_t i = 0; i < nlp.dim; ++i)
        if (!(x[i] >= nlp.lower[i] && x[i] <= nlp.upper[i])) ok = false;
    for (std::size_t i = 0; i < nlp.equalities.size(); ++i) {
        const double h = std::abs(nlp.equalities[i](x, nullptr));
        worst = std::max(worst, h);
        if (!(h <= nlp.equality_tol[i])) ok = false;
    }
    for (std::size_t i = 0; i < nlp.inequalities.size(); ++i) {
        const double c = nlp.inequalities[i](x, nullptr);
        worst = std::max(worst, std::max(c, 0.0));
        if (!(c <= nlp.inequality_tol[i])) ok = false;
    }
    if (std::isnan(worst)) ok = false;
    *feasible = ok;
    return worst;
}

double objective_cb(unsigned n, const double* x, double* grad, void* data) {
    auto* c = static_cast<Context*>(data);
    if (c->error) return 0.0;
    try {
        ++c->evaluations;
        const double v = c->nlp->objective(x, grad);
        bool feasible = false;
        (void)violation(*c->nlp, x, &feasible);
        if (feasible && std::isfinite(v) && v < c->best_value) {
            c->best_value = v;
            c->best_x.assign(x, x + n);
        }
        return v;
    } catch (...) {
        c->error = std::current_exception();
        nlopt_force_stop(c->opt);
        return 0.0;
    }
}

struct ConstraintData {
    Context* ctx;
    const NlpFunction* f;
};

double constraint_cb(unsigned, const double* x, double* grad, void* data) {
    auto* d = static_cast<ConstraintData*>(data);
    if (d->ctx->error) return 0.0;
    try {
        return (*d->f)(x, grad);
    } catch (...) {
        d->ctx->error = std::current_exception();
        nlopt_force_stop(d->ctx->opt);
        return 0.0;
    }
}

} // namespace

NlpResult solve_local(const Nlp& nlp, std::vector<double> x0, const LocalOptions& o) {
    if (nlp.dim == 0 || x0.size() != nlp.dim || nlp.lower.size() != nlp.dim ||
        nlp.upper.size() != nlp.dim || nlp.equality_tol.size() != nlp.equalities.size() ||
        nlp.inequality_tol.size() != nlp.inequalities.size() || !nlp.objective)
        throw std::invalid_argument("solve_local: inconsistent program");
    for (std::size_t i = 0; i < nlp.dim; ++i) {
        if (!std::isfinite(nlp.lower[i]) || !std::isfinite(nlp.upper[i]) ||
            !(nlp.lower[i] <= nlp.upper[i]) || !std::isfinite(x0[i]))
            throw std::invalid_argument("solve_local: bounds and start must be finite and ordered");
        x0[i] = std::clamp(x0[i], nlp.lower[i], nlp.upper[i]);
    }
    nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(nlp.dim));
    if (!opt) throw std::runtime_error("solve_local: nlopt_create failed");
    Context ctx{&nlp, nullptr, nullptr, opt, {}, std::numeric_limits<double>::infinity(), 0};
    std::vector<ConstraintData> cdata;
    cdata.reserve(nlp.equalities.size() + nlp.inequalities.size());
    nlopt_set_lower_bounds(opt, nlp.lower.data());
    nlopt_set_upper_bounds(opt, nlp.upper.data());
    nlopt_set_min_objective(opt, objective_cb, &ctx);
    for (std::size_t i = 0; i < nlp.equalities.size(); ++i) {
        cdata.push_back({&ctx, &nlp.equalities[i]});
        nlopt_add_equality_constraint(opt, constraint_cb, &cdata.back(), nlp.equality_tol[i]);
    }
    for (std::size_t i = 0; i < nlp.inequalities.size(); ++i) {
        cdata.push_back({&ctx, &nlp.inequalities[i]});
        nlopt_add_inequality_constraint(opt, constraint_cb, &cdata.back(), nlp.inequality_tol[i]);
    }
    nlopt_set_xtol_abs1(opt, o.xtol_abs);
    nlopt_set_ftol_rel(opt, o.ftol_rel);
    nlopt_set_maxeval(opt, o.max_evaluations);

    std::vector<double> x = x0;
    double value = 0.0;
    const nlopt_result code = nlopt_optimize(opt, x.data(), &value);
    nlopt_destroy(opt);
    if (ctx.error) std::rethrow_exception(ctx.error);

    NlpResult r;
    r.nlopt_code = static_cast<int>(code);
    r.evaluations = ctx.evaluations;
    // The returned point is re-evaluated; the best feasible point seen wins if better.
    bool feasible = false;
    for (std::size_t i = 0; i < nlp.dim; ++i)
        if (!std::isfinite(x[i])) x = x0;
    double viol = violation(nlp, x.data(), &feasible);
    double v = nlp.objective(x.data(), nullptr);
    if (!ctx.best_x.empty() && (!feasible || ctx.best_value < v)) {
        x = ctx.best_x;
        viol = violation(nlp, x.data(), &feasible);
        v = nlp.objective(x.data(), nullptr);
    }
    r.x = std::move(x);
    r.value = v;
    r.max_violation = viol;
    r.feasible = feasible && std::isfinite(v);
    return r;
}

} // namespace massx
