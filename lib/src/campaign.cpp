#include "massx/campaign.hpp"

#include "massx/nlp.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <utility>

namespace massx {

namespace {

/// The state at time t on the CW trajectory through `s` at time t0.
State at(const State& s, double t0, double t, double w) { return propagate(s, t - t0, w); }

/// Throws std::invalid_argument when exchange i's times are not finite, its catch is not after
/// its throw, or (after the first) its throw is before the previous catch at `now`.
void check_times(const ExchangeTimes& t, std::size_t i, double now, const char* where) {
    if (!std::isfinite(t.t_e) || !std::isfinite(t.t_m))
        throw std::invalid_argument(fmt::format("{}: exchange {}: times must be finite, got "
                                                "t_e = {}, t_m = {}", where, i + 1, t.t_e, t.t_m));
    if (!(t.t_m > t.t_e))
        throw std::invalid_argument(fmt::format("{}: exchange {}: t_m = {} s is not after "
                                                "t_e = {} s", where, i + 1, t.t_m, t.t_e));
    if (i > 0 && t.t_e < now)
        throw std::invalid_argument(fmt::format("{}: exchange {}: t_e = {} s is before the "
                                                "previous catch at {} s",
                                                where, i + 1, t.t_e, now));
}

/// Within the limits exchange() computes in: not farther than max_separation, finite.
bool in_domain(const State& s) { return s.head<3>().norm() <= max_separation && s.allFinite(); }

/// campaign_sensitivity without checking its inputs: p valid, the times in order, at most
/// max_campaign_exchanges. What reshape's program evaluates at every point.
CampaignSensitivity sensitivity(const ExchangeProblem& p, std::span<const ExchangeTimes> times,
                                bool gradient) {
    const double w = p.omega, m = p.payload_mass;
    const double mass[2] = {p.thrower.mass, p.catcher.mass};
    const auto n = static_cast<Eigen::Index>(2 * times.size());
    const Mat6 F = system_matrix(w);
    CampaignSensitivity out;
    out.speeds.resize(static_cast<Eigen::Index>(times.size()));
    out.has_gradient = gradient;
    // both satellites' states (with the payload for the holder) at `now`, and their derivatives
    // in the event times; `now` is event now_at (−1: the epoch, fixed)
    State s[2] = {p.thrower.state, p.catcher.state};
    EventJacobian<6> J[2] = {EventJacobian<6>::Zero(6, gradient ? n : 0),
                             EventJacobian<6>::Zero(6, gradient ? n : 0)};
    if (gradient) out.dspeeds_dt.setZero(static_cast<Eigen::Index>(times.size()), n);
    double now = p.epoch;
    Eigen::Index now_at = -1;
    int holder = 0;
    auto fail = [&out] {
        out.ok = false;
        out.has_gradient = false;
        return out;
    };
    // J of a state s propagated by Φ over an interval from event `from` to event `to`
    auto carry = [&](EventJacobian<6>& j, const Mat6& phi, const State& s_end, Eigen::Index from,
                     Eigen::Index to) {
        j = phi * j;
        const State rate = F * s_end;
        j.col(to) += rate;
        if (from >= 0) j.col(from) -= rate;
    };
    for (std::size_t i = 0; i < times.size(); ++i) {
        const ExchangeTimes& t = times[i];
        const int a = holder, b = 1 - a;
        const auto ie = static_cast<Eigen::Index>(2 * i), im = ie + 1;
        if (i > 0) {
            // exchange() validates the problem of both states at the previous catch
            const ExchangeProblem q{w, now, {mass[a], s[a]}, {mass[b], s[b]}, m};
            try {
                validate(q);
            } catch (const InputError&) {
                return fail();
            }
        }
        const Mat6 to_throw = stm(t.t_e - now, w);
        s[a] = to_throw * s[a];
        s[b] = to_throw * s[b];
        const double tau = t.t_m - t.t_e;
        const Mat6 flight = stm(tau, w);
        const State catcher_before = flight * s[b];
        if (!in_domain(s[a]) || !in_domain(s[b]) || !in_domain(catcher_before)) return fail();
        const ThrowSolution th = solve_throw(s[a], s[b], tau, w);
        if (th.status != ThrowStatus::ok) return fail();
        const double speed = th.dv.norm();
        out.speeds[static_cast<Eigen::Index>(i)] = speed;
        State thrower_after = s[a];
        thrower_after.tail<3>() -= (m / mass[a]) * th.dv;
        const State thrower_at_catch = flight * thrower_after;
        State catcher_after = catcher_before;
        catcher_after.tail<3>() =
            (mass[b] * catcher_before.tail<3>() + m * th.arrival.tail<3>()) / (mass[b] + m);
        if (out.has_gradient && !(std::abs(std::sin(w * tau)) > sensitivity_flight_tolerance))
            out.has_gradient = false;
        if (out.has_gradient) {
            carry(J[a], to_throw, s[a], now_at, ie);
            carry(J[b], to_throw, s[b], now_at, ie);
            // eq. (8): Φ_rv v_s = r_c(t_m) − Φ_rr r_t, at fixed event times; ∂v_s/∂t_m from
            // solve_throw (with the states at t_e held), and t_m − t_e only is seen
            const Mat3 inv = flight.topRightCorner<3, 3>().inverse();
            EventJacobian<3> dvs = inv * (flight.topRows<3>() * J[b] -
                                          flight.topLeftCorner<3, 3>() * J[a].topRows<3>());
            dvs.col(im) += th.ddv_dtm;
            dvs.col(ie) -= th.ddv_dtm;
            const EventJacobian<3> ddv = dvs - J[a].bottomRows<3>();
            if (speed > 0.0)
                out.dspeeds_dt.row(static_cast<Eigen::Index>(i)) = th.dv.transpose() * ddv / speed;
            EventJacobian<6> payload(6, n);
            payload << J[a].topRows<3>(), dvs;
            carry(payload, flight, th.arrival, ie, im);
            J[a].bottomRows<3>() -= (m / mass[a]) * ddv;
            carry(J[a], flight, thrower_at_catch, ie, im);
            carry(J[b], flight, catcher_before, ie, im);
            J[b].bottomRows<3>() = (mass[b] * J[b].bottomRows<3>() + m * payload.bottomRows<3>()) /
                                   (mass[b] + m);
        }
        s[a] = thrower_at_catch;
        s[b] = catcher_after;
        now = t.t_m;
        now_at = im;
        holder = b;
    }
    const State rel = s[0] - s[1];
    out.final = constants_from_state(rel, now, w);
    if (out.has_gradient) {
        // C(s, t) is constant along a free trajectory: dC = K(t) (ds − F s dt), K linear
        EventJacobian<6> d = J[0] - J[1];
        if (now_at >= 0) d.col(now_at) -= F * rel;
        out.dfinal_dt.resize(6, n);
        for (Eigen::Index j = 0; j < n; ++j)
            out.dfinal_dt.col(j) = constants_from_state(d.col(j), now, w);
    }
    return out;
}

} // namespace

CampaignFlight fly_campaign(const ExchangeProblem& p, std::span<const ExchangeTimes> times) {
    validate(p);
    CampaignFlight f;
    f.initial = thrower_constants(p) - catcher_constants(p);
    f.final = f.initial;
    // satellites' bare masses and states (with the payload for the holder) at time `now`
    const double mass[2] = {p.thrower.mass, p.catcher.mass};
    State s[2] = {p.thrower.state, p.catcher.state};
    double now = p.epoch;
    int holder = 0;
    for (std::size_t i = 0; i < times.size(); ++i) {
        const ExchangeTimes& t = times[i];
        check_times(t, i, now, "fly_campaign");
        CampaignStep step;
        step.from = holder;
        step.to = 1 - holder;
        step.problem.omega = p.omega;
        step.problem.epoch = now;
        step.problem.thrower = {mass[step.from], s[step.from]};
        step.problem.catcher = {mass[step.to], s[step.to]};
        step.problem.payload_mass = p.payload_mass;
        try {
            step.result = exchange(step.problem, t.t_e, t.t_m);
        } catch (const InputError& e) {
            // a satellite beyond where CW means anything after an earlier throw
            f.ok = false;
            f.reason = fmt::format("exchange {}: {}", i + 1, e.what());
            return f;
        }
        if (!step.result.ok()) {
            f.ok = false;
            f.reason = fmt::format("exchange {} (t_e = {} s, t_m = {} s): {}", i + 1, t.t_e, t.t_m,
                                   explain(step.result.thrown.status));
            return f;
        }
        const ExchangeResult& r = step.result;
        step.dv_from = r.thrower_after.tail<3>() - r.thrower_before.tail<3>();
        step.dv_to = r.catcher_after.tail<3>() - r.catcher_before.tail<3>();
        // both satellites at the catch
        s[step.from] = at(r.thrower_after, t.t_e, t.t_m, p.omega);
        s[step.to] = r.catcher_after;
        now = t.t_m;
        holder = step.to;
        step.after = step.from == 0 ? r.relative : Constants(-r.relative);
        f.final = step.after;
        f.total_dv += r.thrown.dv.norm();
        f.steps.push_back(std::move(step));
    }
    f.holder = holder;
    return f;
}

CampaignSensitivity campaign_sensitivity(const ExchangeProblem& p,
                                         std::span<const ExchangeTimes> times, bool gradient) {
    validate(p);
    if (times.size() > static_cast<std::size_t>(max_campaign_exchanges))
        throw std::invalid_argument(fmt::format("campaign_sensitivity: at most {} exchanges, "
                                                "got {}", max_campaign_exchanges, times.size()));
    for (std::size_t i = 0; i < times.size(); ++i)
        check_times(times[i], i, i > 0 ? times[i - 1].t_m : p.epoch, "campaign_sensitivity");
    return sensitivity(p, times, gradient);
}

std::vector<BodySample> campaign_trajectory(const ExchangeProblem& p, const CampaignFlight& f,
                                            double step) {
    if (!f.ok) throw std::invalid_argument("campaign_trajectory: the campaign was not flown");
    const double w = p.omega;
    const double end = (f.steps.empty() ? p.epoch : f.steps.back().result.t_m) + period(w);
    if (!std::isfinite(step) || !(step > 0.0) ||
        (end - p.epoch) / step + 2.0 > static_cast<double>(max_samples))
        throw std::invalid_argument(fmt::format("campaign_trajectory: step must be positive and "
                                                "give at most {} samples per body, got {} s",
                                                max_samples, step));
    // each satellite's state after each of its events: (time, state) from the epoch on
    struct Piece {
        double t;
        State s;
    };
    std::vector<Piece> legs[2] = {{{p.epoch, p.thrower.state}}, {{p.epoch, p.catcher.state}}};
    for (const CampaignStep& st : f.steps) {
        legs[st.from].push_back({st.result.t_e, st.result.thrower_after});
        legs[st.to].push_back({st.result.t_m, st.result.catcher_after});
    }
    const char* names[2] = {"thrower", "catcher"};
    std::vector<BodySample> out;
    for (int b = 0; b < 2; ++b)
        for (std::size_t i = 0; i < legs[b].size(); ++i) {
            const double to = i + 1 < legs[b].size() ? legs[b][i + 1].t : end;
            for (const Sample& s : sample_trajectory(legs[b][i].s, legs[b][i].t, legs[b][i].t, to, step, w))
                out.push_back({s.t, names[b], s.state});
        }
    for (const CampaignStep& st : f.steps)
        for (const Sample& s : sample_trajectory(st.result.payload_release, st.result.t_e,
                                                 st.result.t_e, st.result.t_m, step, w))
            out.push_back({s.t, "payload", s.state});
    auto state_at = [&](int b, double t) {
        std::size_t i = 0;
        while (i + 1 < legs[b].size() && legs[b][i + 1].t <= t) ++i;
        return propagate(legs[b][i].s, t - legs[b][i].t, w);
    };
    for (double t = p.epoch;; t = std::min(t + step, end)) {
        out.push_back({t, "relative", state_at(0, t) - state_at(1, t)});
        if (t >= end) break;
    }
    return out;
}

double propellant_mass(double initial_mass, double dv, double isp) {
    return initial_mass * -std::expm1(-dv / (standard_gravity * isp));
}

void validate(const CampaignLimits& lim) {
    auto need = [](bool ok, const char* field, double v, const char* what) {
        if (!ok) throw std::invalid_argument(fmt::format("campaign: {}: {}, got {}", field, what, v));
    };
    need(std::isfinite(lim.min_gap) && lim.min_gap >= 0.0, "min_gap", lim.min_gap,
         "must be a finite number of seconds >= 0");
    need(std::isfinite(lim.horizon) && lim.horizon > 0.0, "horizon", lim.horizon,
         "must be a positive finite number of seconds");
    need(std::isfinite(lim.flight_lo) && lim.flight_lo >= 0.0, "flight_time.lo", lim.flight_lo,
         "must be a finite number of seconds >= 0");
    need(std::isfinite(lim.flight_hi) && lim.flight_hi > lim.flight_lo, "flight_time.hi",
         lim.flight_hi, "must be finite and above flight_time.lo");
    need(lim.flight_lo < lim.horizon, "flight_time.lo", lim.flight_lo,
         "must be shorter than the horizon");
    need(!std::isnan(lim.max_throw_speed) && lim.max_throw_speed > 0.0, "max_throw_speed",
         lim.max_throw_speed, "must be positive");
}

namespace {

/// Gradients of the target residuals in the constants: row i is ∂r_i/∂C, at most five rows.
using ResidualJacobian = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor, 5, 6>;

/// target_residuals, and their gradients into `jac` when given (0 for |(x, y)| at the origin).
std::vector<double> residuals(const ReshapeTarget& t, const Constants& c, ResidualJacobian* jac) {
    std::vector<double> r{c[0]};
    if (jac) jac->setZero(1 + (t.A == 0.0 || t.phi ? 2 : 1) + (t.B == 0.0 || t.psi ? 2 : 1), 6);
    if (jac) (*jac)(0, 0) = 1.0;
    auto pair = [&](double a, std::optional<double> phase, int ix, int iy, bool sin_first) {
        const double x = c[ix], y = c[iy];
        const auto row = static_cast<Eigen::Index>(r.size());
        if (a == 0.0 || phase) {
            // in-plane: (C2, C3) = A (cos φ, sin φ); out of plane: (C5, C6) = B (sin ψ, cos ψ)
            const double ph = a == 0.0 ? 0.0 : *phase;
            const double px = a == 0.0 ? 0.0 : a * (sin_first ? std::sin(ph) : std::cos(ph));
            const double py = a == 0.0 ? 0.0 : a * (sin_first ? std::cos(ph) : std::sin(ph));
            r.push_back(x - px);
            r.push_back(y - py);
            if (jac) (*jac)(row, ix) = (*jac)(row + 1, iy) = 1.0;
        } else {
            const double h = std::hypot(x, y);
            r.push_back(h - a);
            if (jac && h > 0.0) {
                (*jac)(row, ix) = x / h;
                (*jac)(row, iy) = y / h;
            }
        }
    };
    pair(t.A, t.phi, 1, 2, false);
    pair(t.B, t.psi, 4, 5, true);
    return r;
}

} // namespace

std::vector<double> target_residuals(const ReshapeTarget& t, const Constants& c) {
    return residuals(t, c, nullptr);
}

bool CampaignCheck::meets(double tolerance, double time_slack) const {
    return flown && residual <= tolerance && gap_short <= time_slack && flight_out <= time_slack &&
           horizon_out <= time_slack && speed_excess == 0.0;
}

CampaignCheck check_exchange(double epoch, const CampaignLimits& lim, std::optional<double> previous_catch,
                             double t_e, double t_m, double speed) {
    CampaignCheck c;
    if (previous_catch) c.gap_short = std::max(0.0, lim.min_gap - (t_e - *previous_catch));
    const double tau = t_m - t_e;
    c.flight_out = std::max({0.0, lim.flight_lo - tau, tau - lim.flight_hi});
    c.horizon_out = std::max({0.0, epoch - t_e, t_m - (epoch + lim.horizon)});
    // the speed limit to 1e-9 relative: SLSQP's inequality tolerance
    const double excess = speed - lim.max_throw_speed;
    if (excess > 1e-9 * lim.max_throw_speed) c.speed_excess = excess;
    return c;
}

CampaignCheck check_campaign(const ExchangeProblem& p, const CampaignFlight& f,
                             const CampaignLimits& lim, const ReshapeTarget* target) {
    CampaignCheck c;
    c.flown = f.ok;
    if (target)
        for (double r : target_residuals(*target, f.final)) c.residual = std::max(c.residual, std::abs(r));
    std::optional<double> prev_catch;
    for (const CampaignStep& st : f.steps) {
        const ExchangeResult& r = st.result;
        const CampaignCheck e = check_exchange(p.epoch, lim, prev_catch, r.t_e, r.t_m, r.thrown.dv.norm());
        c.gap_short = std::max(c.gap_short, e.gap_short);
        c.flight_out = std::max(c.flight_out, e.flight_out);
        c.horizon_out = std::max(c.horizon_out, e.horizon_out);
        c.speed_excess = std::max(c.speed_excess, e.speed_excess);
        prev_catch = r.t_m;
    }
    return c;
}

namespace {

/// Shortest flight the search tries, rad of the reference orbit: shorter throws cost
/// (distance / flight) and are never the cheapest.
constexpr double min_search_flight = 1e-6;

/// Finite-difference step, rad of the reference orbit (about 1 ms in LEO), where
/// campaign_sensitivity has no derivative (a flight at a multiple of half a period): forward
/// differences give the gradient to about 1e-6 relative, enough for SLSQP to reach the target to
/// 1e-7 m (the search's gradients were these before they were exact).
constexpr double fd_step = 1e-6;

/// Penalty of a point where a throw does not exist (a singular flight), scaled units.
constexpr double penalty = 1e3;

/// The program of k exchanges over x = ω × (first throw − epoch, flight 1, gap 2, flight 2, ...):
///   f    = Σ|δv_i| / (ω L),
///   eq   = target residuals / L,
///   ineq = {Σx − ω horizon} and, with a speed limit, {|δv_i| / v − 1},
/// with the flights and gaps bounded by their windows. L: the problem's length scale.
/// `closest`: instead f = Σ (target residual / L)² and no equality, for the closest sequence
/// within the limits when none meets the target.
class ReshapeProgram final : public NlpProblem {
  public:
    ReshapeProgram(const ExchangeProblem& p, const ReshapeTarget& t, const CampaignLimits& lim,
                   int k, double tolerance, bool closest)
        : p_(p), t_(t), lim_(lim), k_(k), closest_(closest),
          n_targets_(target_residuals(t, Constants::Zero()).size()), n_eq_(closest ? 0 : n_targets_),
          speed_(std::isfinite(lim.max_throw_speed)),
          scale_(std::max({length_scale(p), t.A, t.B, 1.0})), tol_(tolerance) {
        const double w = p.omega;
        lo_.assign(dim(), 0.0);
        hi_.assign(dim(), w * lim.horizon);
        for (int i = 0; i < k; ++i) {
            lo_[2 * i + 1] = std::max(w * lim.flight_lo, min_search_flight);
            hi_[2 * i + 1] = std::min(w * lim.flight_hi, w * lim.horizon);
            if (i > 0) lo_[2 * static_cast<std::size_t>(i)] = w * lim.min_gap;
        }
    }

    [[nodiscard]] std::size_t dim() const override { return 2 * static_cast<std::size_t>(k_); }
    [[nodiscard]] NlpBounds bounds() const override { return {lo_, hi_}; }
    [[nodiscard]] std::size_t n_eq() const override { return n_eq_; }
    [[nodiscard]] std::size_t n_ineq() const override { return 1 + (speed_ ? k_ : 0); }
    [[nodiscard]] std::vector<double> tolerances() const override {
        // a tenth of the target tolerance, so that the verification has a margin
        std::vector<double> t(n_eq_, 0.1 * tol_ / scale_);
        t.push_back(1e-12);
        for (int i = 0; speed_ && i < k_; ++i) t.push_back(1e-10);
        return t;
    }

    [[nodiscard]] std::vector<ExchangeTimes> times(const double* x) const {
        std::vector<ExchangeTimes> out(static_cast<std::size_t>(k_));
        double acc = 0.0;
        for (int i = 0; i < k_; ++i) {
            acc += x[2 * static_cast<std::ptrdiff_t>(i)];
            out[static_cast<std::size_t>(i)].t_e = p_.epoch + acc / p_.omega;
            acc += x[2 * i + 1];
            out[static_cast<std::size_t>(i)].t_m = p_.epoch + acc / p_.omega;
        }
        return out;
    }

    [[nodiscard]] Fitness fitness(const double* x, bool with_gradient) const override {
        // the gradients cost a fraction of the values: always given, the solver keeps them
        Fitness fit = values(x, true);
        if (!with_gradient || fit.has_gradient()) return fit;
        const std::size_t n = dim(), m_eq = n_eq_, m_in = n_ineq();
        fit.grad_f.assign(n, 0.0);
        fit.grad_eq.assign(m_eq * n, 0.0);
        fit.grad_ineq.assign(m_in * n, 0.0);
        if (failed_) return fit; // a penalty: no slope to follow
        // a flight at a multiple of half a period: no derivative in closed form, forward
        // differences (backward at the upper bound)
        std::vector<double> y(x, x + n);
        for (std::size_t j = 0; j < n; ++j) {
            const bool fwd = x[j] + fd_step <= hi_[j];
            y[j] = fwd ? x[j] + fd_step : x[j] - fd_step;
            const Fitness a = values(y.data(), false);
            const bool fa = failed_;
            y[j] = x[j];
            if (fa) continue;
            const double h = fwd ? fd_step : -fd_step;
            fit.grad_f[j] = (a.f - fit.f) / h;
            for (std::size_t i = 0; i < m_eq; ++i) fit.grad_eq[i * n + j] = (a.eq[i] - fit.eq[i]) / h;
            for (std::size_t i = 0; i < m_in; ++i) fit.grad_ineq[i * n + j] = (a.ineq[i] - fit.ineq[i]) / h;
        }
        failed_ = false;
        return fit;
    }

  private:
    /// The values at x and, with `gradient` and where campaign_sensitivity has them, the
    /// gradients: x_j moves every event from the j-th on, ∂/∂x_j = (1/ω) Σ_{e ≥ j} ∂/∂t_e.
    [[nodiscard]] Fitness values(const double* x, bool gradient) const {
        Fitness fit;
        const std::vector<ExchangeTimes> ts = times(x);
        failed_ = false;
        const CampaignSensitivity c = sensitivity(p_, ts, gradient);
        double sum = 0.0;
        for (std::size_t j = 0; j < dim(); ++j) sum += x[j];
        if (!c.ok) {
            failed_ = true;
            fit.f = penalty;
            fit.eq.assign(n_eq_, penalty);
            fit.ineq.assign(n_ineq(), penalty);
            fit.ineq[0] = sum - p_.omega * lim_.horizon;
            return fit;
        }
        const double w = p_.omega, L = scale_;
        ResidualJacobian dr_dc;
        const std::vector<double> r = residuals(t_, c.final, c.has_gradient ? &dr_dc : nullptr);
        fit.f = closest_ ? 0.0 : c.speeds.sum() / (w * L);
        for (double ri : r) {
            if (closest_) fit.f += (ri / L) * (ri / L);
            else fit.eq.push_back(ri / L);
        }
        fit.ineq.push_back(sum - w * lim_.horizon);
        if (speed_)
            for (double v : c.speeds) fit.ineq.push_back(v / lim_.max_throw_speed - 1.0);
        if (!c.has_gradient) return fit;
        // in the event times: the residuals (scaled) and the speeds
        const auto n = static_cast<Eigen::Index>(dim());
        using Rows =
            Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 5, max_campaign_events>;
        Rows dr = dr_dc * c.dfinal_dt / L;
        Rows dspeed = c.dspeeds_dt;
        // in x: suffix sums over the events, / ω
        auto to_x = [&](Rows& d) {
            for (Eigen::Index j = n - 2; j >= 0; --j) d.col(j) += d.col(j + 1);
            d /= w;
        };
        to_x(dr);
        to_x(dspeed);
        const auto un = static_cast<std::size_t>(n);
        const auto rows = [n](std::vector<double>& g, std::size_t first, Eigen::Index count) {
            // NLopt's layout: row i of the gradients at [i·dim, (i + 1)·dim)
            using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
            return Eigen::Map<RowMajor>(g.data() + first, count, n);
        };
        fit.grad_f.assign(un, 0.0);
        fit.grad_eq.assign(n_eq_ * un, 0.0);
        fit.grad_ineq.assign(n_ineq() * un, 1.0); // the horizon: ∂Σx/∂x_j = 1
        const Eigen::Map<const Eigen::VectorXd> res(r.data(), static_cast<Eigen::Index>(r.size()));
        if (closest_) rows(fit.grad_f, 0, 1) = 2.0 / L * res.transpose() * dr;
        else rows(fit.grad_f, 0, 1) = dspeed.colwise().sum() / (w * L);
        const auto m_eq = static_cast<Eigen::Index>(n_eq_);
        rows(fit.grad_eq, 0, m_eq) = dr.topRows(m_eq);
        if (speed_) rows(fit.grad_ineq, un, k_) = dspeed / lim_.max_throw_speed;
        return fit;
    }

    const ExchangeProblem& p_;
    const ReshapeTarget& t_;
    const CampaignLimits& lim_;
    int k_;
    bool closest_;
    std::size_t n_targets_, n_eq_;
    bool speed_;
    double scale_, tol_;
    std::vector<double> lo_, hi_;
    mutable bool failed_ = false;
};

std::size_t binomial(std::size_t n, std::size_t k) {
    double r = 1.0;
    for (std::size_t i = 1; i <= k; ++i) r = r * static_cast<double>(n - k + i) / static_cast<double>(i);
    return static_cast<std::size_t>(std::llround(r));
}

/// Start points on the simplex Σ durations ≤ ω horizon: every composition (n_0, ..., n_2k) of N
/// into 2k + 1 parts (the last is the time left after the last catch) gives the durations
/// lo_j + free (n_j + ½) / (N + k + ½), with the largest N that gives at most max_starts points.
/// A duration beyond its upper bound takes instead lo_j + (hi_j − lo_j)(n_j + ½)/(N + 1).
std::vector<std::vector<double>> grid_starts(const NlpBounds& b, double total, std::size_t max_starts) {
    const std::size_t n = b.lower.size(), parts = n + 1;
    double base = 0.0;
    for (double l : b.lower) base += l;
    const double free = total - base;
    if (!(free > 0.0)) return {};
    std::size_t N = 0;
    while (binomial(N + 1 + parts - 1, parts - 1) <= max_starts) ++N;
    std::vector<std::vector<double>> out;
    std::vector<std::size_t> c(parts, 0);
    const double denom = static_cast<double>(N) + 0.5 * static_cast<double>(parts);
    // lexicographic enumeration of the compositions of N into `parts` parts
    std::function<void(std::size_t, std::size_t)> rec = [&](std::size_t j, std::size_t left) {
        if (j + 1 == parts) {
            c[j] = left;
            std::vector<double> x(n);
            for (std::size_t i = 0; i < n; ++i) {
                const double f = (static_cast<double>(c[i]) + 0.5) / denom;
                x[i] = b.lower[i] + free * f;
                // beyond its upper bound (a flight window shorter than the horizon): the same
                // grid position inside its own window, never on its edge (a flight of exactly
                // one period is singular)
                if (x[i] > b.upper[i])
                    x[i] = b.lower[i] + (b.upper[i] - b.lower[i]) * (static_cast<double>(c[i]) + 0.5) /
                                            (static_cast<double>(N) + 1.0);
            }
            out.push_back(std::move(x));
            return;
        }
        for (std::size_t v = 0; v <= left; ++v) {
            c[j] = v;
            rec(j + 1, left - v);
        }
    };
    rec(0, N);
    return out;
}

/// The same sequence: as many exchanges, every time within 1e-4 rad of the reference orbit.
bool same_sequence(const ReshapeCandidate& a, const ReshapeCandidate& b, double omega) {
    if (a.times.size() != b.times.size()) return false;
    const double tol = 1e-4 / omega;
    for (std::size_t i = 0; i < a.times.size(); ++i)
        if (std::abs(a.times[i].t_e - b.times[i].t_e) > tol || std::abs(a.times[i].t_m - b.times[i].t_m) > tol)
            return false;
    return true;
}

/// Orders candidates: those that meet first, cheapest first; then the closest to the target.
bool better(const ReshapeCandidate& a, const ReshapeCandidate& b) {
    if (a.meets != b.meets) return a.meets;
    if (a.meets) return a.flight.total_dv < b.flight.total_dv;
    const bool la = a.check.meets(INFINITY, campaign_time_slack), lb = b.check.meets(INFINITY, campaign_time_slack);
    if (la != lb) return la; // within the limits, missing only the target
    if (a.check.residual != b.check.residual) return a.check.residual < b.check.residual;
    return a.flight.total_dv < b.flight.total_dv;
}

} // namespace

ReshapeResult reshape(const ExchangeProblem& p, const ReshapeTarget& target, const CampaignLimits& lim,
                      const ReshapeOptions& o) {
    validate(p);
    validate(lim);
    auto bad = [](const char* what, double v) {
        throw std::invalid_argument(fmt::format("reshape: {}, got {}", what, v));
    };
    if (!(std::isfinite(target.A) && target.A >= 0.0)) bad("target A must be finite and >= 0 m", target.A);
    if (!(std::isfinite(target.B) && target.B >= 0.0)) bad("target B must be finite and >= 0 m", target.B);
    if (target.phi && !std::isfinite(*target.phi)) bad("target phi must be finite", *target.phi);
    if (target.psi && !std::isfinite(*target.psi)) bad("target psi must be finite", *target.psi);
    if (o.max_exchanges < 0 || o.max_exchanges > max_campaign_exchanges)
        bad("max_exchanges must be in [0, 4]", o.max_exchanges);
    if (!(o.tolerance > 0.0 && std::isfinite(o.tolerance))) bad("tolerance must be positive", o.tolerance);
    if (o.max_starts < 1) bad("max_starts must be at least 1", static_cast<double>(o.max_starts));

    ReshapeResult res;
    std::vector<ReshapeCandidate> all;
    auto add = [&](std::vector<ExchangeTimes> ts) {
        ReshapeCandidate c;
        c.times = std::move(ts);
        c.flight = fly_campaign(p, c.times);
        c.check = check_campaign(p, c.flight, lim, &target);
        c.meets = c.check.meets(o.tolerance, campaign_time_slack);
        all.push_back(std::move(c));
    };
    add({}); // no exchange: the orbit may already be the target
    const std::size_t n_eq = target_residuals(target, Constants::Zero()).size();
    // every start of every number of exchanges polished; `closest`: the program without the
    // target as a constraint, for the closest sequence within the limits
    auto search = [&](bool closest) {
        // a flight window that ends before the shortest flight searched has no throw to try
        if (std::min(lim.flight_hi, lim.horizon) * p.omega < min_search_flight) {
            if (!closest)
                res.notes.push_back(fmt::format("no exchange tried: the flight window ends at {:g} s, before the "
                                                "shortest flight searched ({:g} s)",
                                                lim.flight_hi, min_search_flight / p.omega));
            return;
        }
        for (int k = 1; k <= o.max_exchanges; ++k) {
            if (2 * static_cast<std::size_t>(k) < n_eq && !closest) {
                res.notes.push_back(fmt::format("{} exchange{}: {} free times cannot meet {} conditions; "
                                                "searched only for the closest sequence",
                                                k, k == 1 ? "" : "s", 2 * k, n_eq));
                continue;
            }
            const ReshapeProgram prog(p, target, lim, k, o.tolerance, closest);
            const auto starts = grid_starts(prog.bounds(), p.omega * lim.horizon, o.max_starts);
            if (starts.empty() && !closest)
                res.notes.push_back(fmt::format("{} exchanges: the gaps and shortest flights do not "
                                                "fit in the horizon", k));
            res.starts += starts.size();
            for (const auto& x0 : starts) {
                const NlpResult r = solve_local(prog, x0);
                ++res.local_solves;
                res.evaluations += static_cast<std::size_t>(r.evaluations);
                add(prog.times(r.x.data()));
            }
        }
    };
    // no exchange costs nothing: when the orbit is already the target, nothing is cheaper
    if (!all.front().meets) search(false);
    if (std::none_of(all.begin(), all.end(), [](const ReshapeCandidate& c) { return c.meets; }))
        search(true);
    std::stable_sort(all.begin(), all.end(), better);
    res.best = all.front();
    res.found = res.best.meets;
    if (res.found) {
        for (std::size_t i = 1; i < all.size() && res.runner_ups.size() < o.max_runner_ups; ++i) {
            if (!all[i].meets) break;
            bool seen = same_sequence(all[i], res.best, p.omega);
            for (const auto& r : res.runner_ups) seen = seen || same_sequence(all[i], r, p.omega);
            if (!seen) res.runner_ups.push_back(all[i]);
        }
    } else {
        // what the closest sequence reaches, beside the target (C1 is the drift's constant: 6π C1 per rev)
        const Shape got = shape(res.best.flight.final);
        res.reason = fmt::format(
            "no sequence of at most {} exchange{} reaches the target within the limits; the closest "
            "found ends at A = {:.6g} m, B = {:.6g} m, drift {:.6g} m/rev (target A = {:g} m, B = {:g} m, "
            "no drift), its largest residual {:.6g} m",
            o.max_exchanges, o.max_exchanges == 1 ? "" : "s", got.A, got.B, got.drift_per_rev, target.A, target.B,
            res.best.check.residual);
        if (!res.best.check.meets(INFINITY, campaign_time_slack))
            res.reason += " and breaks a limit";
    }
    return res;
}

} // namespace massx
