// One flight in the truth model (flight.hpp): N bodies through throws and catches, integrated
// once, sampled by observers.
#include "massx/flight.hpp"

#include "massx/roots.hpp"
#include "truth_model_detail.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

// GCC 12 warns, falsely, that odeint's RKF78 temporaries are or "may be used uninitialized"
// (truth_model_detail.hpp)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

namespace massx {

using namespace detail;

FlightEvent throw_event(std::size_t from, std::size_t payload, double t, const Vec3& dv_inertial) {
    FlightEvent e;
    e.kind = EventKind::throw_payload;
    e.t = t;
    e.payload = payload;
    e.body = from;
    e.dv = dv_inertial;
    return e;
}

FlightEvent catch_event(std::size_t payload, std::size_t to, double t, double capture_radius) {
    FlightEvent e;
    e.kind = EventKind::catch_payload;
    e.t = t;
    e.payload = payload;
    e.body = to;
    e.capture_radius = capture_radius;
    return e;
}

namespace {

/// The jerk of a body at (r, v) with acceleration a: the two-body part in closed form,
/// d/dt(−μ r/|r|³) = −μ (v/|r|³ − 3 (r·v) r/|r|⁵), and the rest (J2, drag) by a central
/// difference along the motion over ±0.5 s (truncation ~1e-18 m/s³, rounding ~1e-17).
Vec3 jerk(const TruthModel& m, const Vec3& r, const Vec3& v, const Vec3& a, double bc) {
    const double mu = m.reference.mu;
    auto perturbation = [&](const Vec3& rr, const Vec3& vv) {
        Inertial x;
        x << rr, vv;
        const double rn = rr.norm();
        return Vec3(gravity(m, rr) + mu / (rn * rn * rn) * rr + drag_acceleration(m, x, bc));
    };
    constexpr double e = 0.5;
    const double rn = r.norm(), r3 = rn * rn * rn;
    const Vec3 two_body = -mu * (v / r3 - 3.0 * r.dot(v) * r / (r3 * rn * rn));
    const Vec3 fwd = perturbation(r + e * v + 0.5 * e * e * a, v + e * a);
    const Vec3 back = perturbation(r - e * v + 0.5 * e * e * a, v - e * a);
    return two_body + (fwd - back) / (2.0 * e);
}

} // namespace

namespace detail {

/// The free bodies' states and derivatives at both ends of one step, in double, for the
/// samples inside it; their jerks only when a sample asks for an absolute state.
struct StepEnds {
    double t0 = 0.0, t1 = 0.0;
    std::vector<double> y0, f0, y1, f1; ///< 6 per free body
    std::vector<int> slot;              ///< per body: its (or its holder's) place among the free ones
    const TruthModel* model = nullptr;
    std::vector<double> bc;             ///< per free body, c_d A / m
    mutable std::vector<double> j0, j1; ///< jerk, 3 per free body
    mutable bool have_j0 = false, have_j1 = false;

    /// A new step: its start's jerk is the last step's end's, when that was computed.
    void next_step() {
        have_j0 = have_j1;
        if (have_j1) j0.swap(j1);
        have_j1 = false;
    }
    void ensure_jerks() const {
        if (!have_j0) jerks(y0, f0, j0);
        if (!have_j1) jerks(y1, f1, j1);
        have_j0 = have_j1 = true;
    }

  private:
    void jerks(const std::vector<double>& y, const std::vector<double>& f, std::vector<double>& out) const {
        out.resize(y.size() / 2);
        for (std::size_t j = 0; 6 * j < y.size(); ++j) {
            const Vec3 r(y[6 * j], y[6 * j + 1], y[6 * j + 2]), v(y[6 * j + 3], y[6 * j + 4], y[6 * j + 5]),
                a(f[6 * j + 3], f[6 * j + 4], f[6 * j + 5]);
            const Vec3 jk = jerk(*model, r, v, a, bc[j]);
            for (std::size_t i = 0; i < 3; ++i) out[3 * j + i] = jk[static_cast<Eigen::Index>(i)];
        }
    }
};

} // namespace detail

namespace {

/// The two-point Hermite basis of order N on a step of length L at s in [0, 1]: the value and
/// its first N derivatives at each end (N = 2: quintic, position, velocity, acceleration; N = 3:
/// septic, and the jerk). A_k(s) = s^k/k! (1−s)^(N+1) Σ_{j≤N−k} C(N+j, j) s^j for the start,
/// B_k(s) = (−1)^k A_k(1−s) for the end; value = Σ L^k (A_k f0⁽ᵏ⁾ + B_k f1⁽ᵏ⁾), its time
/// derivative from A_k', B_k'. Error at most |f⁽²ᴺ⁺²⁾| L^(2N+2) / ((2N+2)! 4^(N+1)): for an orbit
/// of radius r at ωL = 2π/40, r (ωL)⁶ / 46080 = 2.3e-3 m (N = 2) and r (ωL)⁸ / 1.03e7 =
/// 2.5e-7 m (N = 3) at r = 7e6 m; for a separation ρ, ρ (ωL)⁶ / 46080 = 3e-10 ρ (N = 2).
template <int N> struct Basis : detail::HermiteBasis<static_cast<std::size_t>(N) + 1> {
    static constexpr auto n = static_cast<std::size_t>(N) + 1;
    Basis() = default;
    Basis(double s, double L) {
        auto& a = this->a;
        auto& b = this->b;
        auto& da = this->da;
        auto& db = this->db;
        auto A = [](int k, double x, double& value, double& slope) {
            double p = 0.0, dp = 0.0, xj = 1.0, xj1 = 0.0, c = 1.0; // x^j, x^(j-1), C(N+j, j)
            for (int j = 0; j <= N - k; ++j) {
                dp += j * c * xj1;
                p += c * xj;
                xj1 = xj;
                xj *= x;
                c = c * (N + j + 1) / (j + 1);
            }
            const double u = 1.0 - x;
            double un = 1.0, xk = 1.0, xk1 = 0.0, fact = 1.0; // u^N, x^k, x^(k-1), k!
            for (int i = 0; i < N; ++i) un *= u;
            for (int i = 0; i < k; ++i) {
                xk1 = xk;
                xk *= x;
                fact *= i + 1;
            }
            const double un1 = un * u;
            value = xk * un1 * p / fact;
            slope = (k * xk1 * un1 * p - (N + 1) * xk * un * p + xk * un1 * dp) / fact;
        };
        double Lk = 1.0;
        for (int k = 0; k <= N; ++k) {
            const auto ku = static_cast<std::size_t>(k);
            double va = 0, sa = 0, vb = 0, sb = 0;
            A(k, s, va, sa);
            A(k, 1.0 - s, vb, sb);
            const double sign = k % 2 == 0 ? 1.0 : -1.0;
            a[ku] = Lk * va;
            da[ku] = Lk * sa / L;
            b[ku] = Lk * sign * vb;
            db[ku] = -Lk * sign * sb / L;
            Lk *= L;
        }
    }
};

/// The quintic basis in closed form (the general construction above, expanded: it runs at every
/// sample of every drift and closest approach).
template <> struct Basis<2> : detail::HermiteBasis<3> {
    Basis(double s, double L) {
        const double s2 = s * s, s3 = s2 * s, u = 1.0 - s, u2 = u * u, u3 = u2 * u;
        a = {u3 * (1.0 + 3.0 * s + 6.0 * s2), u3 * s * (1.0 + 3.0 * s) * L, u3 * s2 * 0.5 * L * L};
        b = {s3 * (10.0 - 15.0 * s + 6.0 * s2), s3 * u * (3.0 * s - 4.0) * L, s3 * u2 * 0.5 * L * L};
        da = {-30.0 * s2 * u2 / L, 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s2 * s2,
              (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s2 * s2) * 0.5 * L};
        db = {30.0 * s2 * u2 / L, -12.0 * s2 + 28.0 * s3 - 15.0 * s2 * s2, (3.0 * s2 - 8.0 * s3 + 5.0 * s2 * s2) * 0.5 * L};
    }
};

/// The Hermite interpolant of a motion given at both ends as {position, velocity, ...} per axis
/// (end(end, axis)): position and velocity at the basis' point.
template <std::size_t n, class End> Inertial hermite(const detail::HermiteBasis<n>& b, End&& end) {
    Inertial x;
    for (int i = 0; i < 3; ++i) {
        const std::array<double, n> p0 = end(0, i), p1 = end(1, i);
        double v = 0.0, d = 0.0;
        for (std::size_t k = 0; k < n; ++k) {
            v += b.a[k] * p0[k] + b.b[k] * p1[k];
            d += b.da[k] * p0[k] + b.db[k] * p1[k];
        }
        x[i] = v;
        x[3 + i] = d;
    }
    return x;
}

} // namespace

/// Runs one flight: the bookkeeping of events and the samples. Templated parts (the state's
/// scalar and size) are in phase().
class FlightRunner {
  public:
    FlightRunner(const TruthModel& m, const std::vector<FlightBody>& bodies, const std::vector<FlightObserver*>& obs)
        : m_(m), bodies_(bodies), obs_(obs), T_(period(m.reference.omega())) {
        cursor_.assign(obs.size(), 0);
        for (const FlightObserver* o : obs) times_.push_back(o->sample_times());
        state_.x.resize(bodies.size());
        state_.aboard.resize(bodies.size());
        for (std::size_t k = 0; k < bodies.size(); ++k) {
            state_.aboard[k] = bodies[k].aboard;
            state_.x[k] = bodies[k].state;
        }
        sync_aboard();
    }

    FlightResult run(const std::vector<FlightEvent>& events, double t0, double t_end) {
        FlightResult r;
        state_.t = t0;
        double t = t0;
        std::size_t i = 0;
        while (true) {
            // the events at t, then the samples at t (after them)
            for (; i < events.size() && events[i].t <= t; ++i) r.events.push_back(apply(events[i]));
            serve_node(t);
            const double next = i < events.size() ? events[i].t : t_end;
            if (next > t) {
                phase(t, next);
                t = next;
                state_.t = t;
                continue;
            }
            if (i == events.size()) break;
        }
        r.end = state_;
        return r;
    }

  private:
    /// Every body aboard another takes its holder's state.
    void sync_aboard() {
        for (std::size_t k = 0; k < state_.x.size(); ++k)
            if (state_.aboard[k] >= 0) state_.x[k] = state_.x[static_cast<std::size_t>(state_.aboard[k])];
    }

    /// Body k's mass with everything aboard it, except `without`.
    [[nodiscard]] double mass_with_load(std::size_t k, std::size_t without = static_cast<std::size_t>(-1)) const {
        double mass = bodies_[k].mass;
        for (std::size_t j = 0; j < bodies_.size(); ++j)
            if (j != without && state_.aboard[j] == static_cast<int>(k)) mass += bodies_[j].mass;
        return mass;
    }

    EventRecord apply(const FlightEvent& e) {
        EventRecord rec;
        rec.event = e;
        rec.before = state_;
        const std::size_t p = e.payload, b = e.body;
        Inertial& xb = state_.x[b];
        Inertial& xp = state_.x[p];
        if (e.kind == EventKind::throw_payload) {
            if (state_.aboard[p] != static_cast<int>(b)) { // lost at an earlier catch
                rec.after = state_;
                for (FlightObserver* o : obs_) o->event(rec);
                return rec;
            }
            // the payload leaves with the holder's velocity plus δv; the holder recoils with the
            // mass it keeps (its own and what stays aboard)
            const double keeps = mass_with_load(b, p);
            xp = xb;
            xp.tail<3>() += e.dv;
            xb.tail<3>() -= (bodies_[p].mass / keeps) * e.dv;
            state_.aboard[p] = -1;
            rec.happened = true;
        } else {
            const Vec3 miss = xp.head<3>() - xb.head<3>();
            rec.miss = miss;
            rec.miss_norm = miss.norm();
            if (state_.aboard[p] < 0 && rec.miss_norm <= e.capture_radius) {
                const double mc = mass_with_load(b), mp = bodies_[p].mass;
                xb.tail<3>() = (mc * xb.tail<3>() + mp * xp.tail<3>()) / (mc + mp);
                state_.aboard[p] = static_cast<int>(b);
                rec.happened = true;
            }
        }
        sync_aboard();
        rec.after = state_;
        for (FlightObserver* o : obs_) o->event(rec);
        return rec;
    }

    /// The samples at t, exactly at a node (the flight's start, an event, a phase's end).
    void serve_node(double t) {
        for (std::size_t k = 0; k < obs_.size(); ++k) {
            while (cursor_[k] < times_[k].size() && times_[k][cursor_[k]] <= t) {
                FlightSample s;
                s.state_ = state_;
                s.state_.t = t;
                obs_[k]->sample(s);
                ++cursor_[k];
            }
        }
    }

    /// The samples strictly inside (ends.t0, ends.t1), from the step's ends.
    void serve_step(const StepEnds& ends, double phase_end) {
        for (std::size_t k = 0; k < obs_.size(); ++k) {
            while (cursor_[k] < times_[k].size() && times_[k][cursor_[k]] < ends.t1 &&
                   times_[k][cursor_[k]] < phase_end) {
                // one sample object for the step (its aboard list is the phase's)
                if (sample_.state_.aboard != state_.aboard) sample_.state_.aboard = state_.aboard;
                sample_.ends_ = &ends;
                sample_.state_.t = times_[k][cursor_[k]];
                sample_.state_.x.clear();
                sample_.quintic_ready_ = false;
                obs_[k]->sample(sample_);
                ++cursor_[k];
            }
        }
    }

    /// Flies the free bodies from ta to tb, then leaves their states in state_.
    void phase(double ta, double tb) {
        std::vector<std::size_t> free;
        for (std::size_t k = 0; k < bodies_.size(); ++k)
            if (state_.aboard[k] < 0) free.push_back(k);
        if (free.empty()) return;
        std::vector<double> bc(free.size(), 0.0);
        if (m_.drag)
            for (std::size_t j = 0; j < free.size(); ++j) {
                const FlightBody& b = bodies_[free[j]];
                if (b.drag.cd * b.drag.area != 0.0) bc[j] = b.drag.cd * b.drag.area / mass_with_load(free[j]);
            }
        auto go = [&](auto y) {
            using S = decltype(y);
            for (std::size_t j = 0; j < free.size(); ++j)
                for (std::size_t i = 0; i < 6; ++i)
                    y[6 * j + i] = state_.x[free[j]][static_cast<Eigen::Index>(i)];
            integrate(y, ta, tb, bc, free);
            for (std::size_t j = 0; j < free.size(); ++j) state_.x[free[j]] = body<S>(y, j);
        };
        auto sized = [&](auto zero) {
            using Real = decltype(zero);
            switch (free.size()) {
            case 1: go(Fixed<1, Real>{}); break;
            case 2: go(Fixed<2, Real>{}); break;
            case 3: go(Fixed<3, Real>{}); break;
            case 4: go(Fixed<4, Real>{}); break;
            default: go(Y<Real>(6 * free.size()));
            }
        };
        if (m_.extended) sized(0.0L);
        else sized(0.0);
        sync_aboard();
    }

    template <class S>
    void integrate(S& y, double ta, double tb, const std::vector<double>& bc, const std::vector<std::size_t>& free) {
        using Real = typename S::value_type;
        auto st = odeint::make_controlled(Real(m_.rtol * m_.reference.radius), Real(m_.rtol), Real(T_ / (m_.drag ? 80.0 : 40.0)),
                                          Rkf78<S>());
        const Bodies<Real> sys{&m_, bc}; // cheap to copy: odeint takes it by value
        S dydt = y, y1 = y, dydt1 = y;
        Real t = ta, dt = first_step(m_, tb - ta);
        sys(y, dydt, t);
        const bool sampling = wants_samples_before(tb);
        StepEnds ends;
        if (sampling) {
            ends.slot.assign(bodies_.size(), -1);
            for (std::size_t j = 0; j < free.size(); ++j) ends.slot[free[j]] = static_cast<int>(j);
            for (std::size_t k = 0; k < bodies_.size(); ++k)
                if (state_.aboard[k] >= 0) ends.slot[k] = ends.slot[static_cast<std::size_t>(state_.aboard[k])];
        }
        int failures = 0;
        bool carried = false; // ends holds the last step (the one ending at t)
        ends.model = &m_;
        ends.bc = bc;
        while (t < Real(tb)) {
            const bool last = dt >= Real(tb) - t;
            Real h = last ? Real(tb) - t : dt, t1 = t;
            y1 = y;
            if (st.try_step(sys, y1, dydt, t1, h) != odeint::success) {
                if (++failures > 500) throw std::runtime_error("flight: the step size control failed");
                dt = h;
                continue;
            }
            failures = 0;
            dt = h; // the step size the controller suggests for the next step
            if (last) t1 = Real(tb);
            check_bodies(y1, free, static_cast<double>(t1));
            sys(y1, dydt1, t1);
            if (sampling && wants_samples_before(static_cast<double>(t1) < tb ? static_cast<double>(t1) : tb)) {
                sample_step(ends, carried, static_cast<double>(t), static_cast<double>(t1), y, dydt, y1, dydt1, tb);
                carried = true;
            } else {
                carried = false;
            }
            y.swap(y1);
            dydt.swap(dydt1);
            t = t1;
        }
    }

    /// The samples inside one step [t, t1] (its ends copied for the interpolation). Out of line,
    /// so that the step loop stays small enough for the stepper to be inlined into it.
    template <class S>
    [[gnu::noinline]] void sample_step(StepEnds& ends, bool carried, double t, double t1, const S& y, const S& dydt,
                                       const S& y1, const S& dydt1, double tb) {
        auto copy = [](const S& from, std::vector<double>& to) {
            to.resize(from.size());
            for (std::size_t i = 0; i < from.size(); ++i) to[i] = static_cast<double>(from[i]);
        };
        ends.t0 = t;
        ends.t1 = t1;
        copy(y, ends.y0);
        copy(dydt, ends.f0);
        copy(y1, ends.y1);
        copy(dydt1, ends.f1);
        if (carried) ends.next_step();
        else ends.have_j0 = ends.have_j1 = false;
        serve_step(ends, tb);
    }

    /// A body that leaves the model's domain ends the flight: a state no longer finite, or a
    /// position below the Earth's surface (the force model has no ground).
    template <class S> void check_bodies(const S& y, const std::vector<std::size_t>& free, double t) const {
        for (std::size_t j = 0; j < free.size(); ++j) {
            double r2 = 0.0;
            bool finite = true;
            for (std::size_t i = 0; i < 6; ++i) finite = finite && std::isfinite(static_cast<double>(y[6 * j + i]));
            for (std::size_t i = 0; i < 3; ++i) r2 += static_cast<double>(y[6 * j + i] * y[6 * j + i]);
            if (!finite || !(r2 > m_.earth_radius * m_.earth_radius))
                throw InputError(fmt::format("the {} ({}) falls below the Earth's surface at t = {:.3f} s (|r| = "
                                             "{:.1f} m, the Earth's radius {:.1f} m)",
                                             bodies_[free[j]].name, free[j], t, std::sqrt(r2), m_.earth_radius));
        }
    }

    /// Whether an observer wants a sample before t (and after the last served one).
    [[nodiscard]] bool wants_samples_before(double t) const {
        for (std::size_t k = 0; k < obs_.size(); ++k)
            if (cursor_[k] < times_[k].size() && times_[k][cursor_[k]] < t) return true;
        return false;
    }

    const TruthModel& m_;
    const std::vector<FlightBody>& bodies_;
    const std::vector<FlightObserver*>& obs_;
    double T_;
    FlightState state_;
    FlightSample sample_; ///< the one inside steps, reused
    std::vector<std::vector<double>> times_;
    std::vector<std::size_t> cursor_;
};

const FlightState& FlightSample::state() const {
    if (ends_ && state_.x.size() != state_.aboard.size()) {
        std::vector<Inertial> x(state_.aboard.size());
        for (std::size_t b = 0; b < x.size(); ++b) x[b] = absolute(b);
        state_.x = std::move(x);
    }
    return state_;
}

Inertial FlightSample::absolute(std::size_t k) const {
    if (!ends_) return state_.x[k];
    if (state_.x.size() == state_.aboard.size()) return state_.x[k]; // already interpolated
    const detail::StepEnds& e = *ends_;
    e.ensure_jerks();
    const auto j = static_cast<std::size_t>(e.slot[k]);
    const double L = e.t1 - e.t0;
    const Basis<3> basis((state_.t - e.t0) / L, L);
    return hermite(basis, [&](int end, int i) {
        const std::vector<double>& y = end == 0 ? e.y0 : e.y1;
        const std::vector<double>& f = end == 0 ? e.f0 : e.f1;
        const std::vector<double>& jr = end == 0 ? e.j0 : e.j1;
        const auto u = static_cast<std::size_t>(i);
        return std::array<double, 4>{y[6 * j + u], y[6 * j + 3 + u], f[6 * j + 3 + u], jr[3 * j + u]};
    });
}

const detail::HermiteBasis<3>& FlightSample::quintic() const {
    if (!quintic_ready_) {
        const double L = ends_->t1 - ends_->t0;
        quintic_ = Basis<2>((state_.t - ends_->t0) / L, L);
        quintic_ready_ = true;
    }
    return quintic_;
}

Inertial FlightSample::relative(std::size_t a, std::size_t b) const {
    if (!ends_) return state_.x[a] - state_.x[b];
    const detail::StepEnds& e = *ends_;
    const auto ja = static_cast<std::size_t>(e.slot[a]), jb = static_cast<std::size_t>(e.slot[b]);
    if (ja == jb) return Inertial::Zero();
    const detail::HermiteBasis<3>& basis = quintic();
    return hermite(basis, [&](int end, int i) {
        const std::vector<double>& y = end == 0 ? e.y0 : e.y1;
        const std::vector<double>& f = end == 0 ? e.f0 : e.f1;
        const auto u = static_cast<std::size_t>(i);
        return std::array<double, 3>{y[6 * ja + u] - y[6 * jb + u], y[6 * ja + 3 + u] - y[6 * jb + 3 + u],
                                     f[6 * ja + 3 + u] - f[6 * jb + 3 + u]};
    });
}

Inertial FlightSample::axes_of(std::size_t k) const {
    if (!ends_) return state_.x[k];
    const detail::StepEnds& e = *ends_;
    const auto j = static_cast<std::size_t>(e.slot[k]);
    const detail::HermiteBasis<3>& basis = quintic();
    return hermite(basis, [&](int end, int i) {
        const std::vector<double>& y = end == 0 ? e.y0 : e.y1;
        const std::vector<double>& f = end == 0 ? e.f0 : e.f1;
        const auto u = static_cast<std::size_t>(i);
        return std::array<double, 3>{y[6 * j + u], y[6 * j + 3 + u], f[6 * j + 3 + u]};
    });
}

FlightResult fly(const TruthModel& m, const std::vector<FlightBody>& bodies, const std::vector<FlightEvent>& events,
                 double t0, double t_end, const std::vector<FlightObserver*>& observers) {
    if (!std::isfinite(t0) || !std::isfinite(t_end) || !(t_end >= t0))
        throw std::invalid_argument(fmt::format("flight: needs finite times t0 <= t_end, got {} and {}", t0, t_end));
    const std::size_t n = bodies.size();
    std::vector<int> aboard(n);
    for (std::size_t k = 0; k < n; ++k) {
        const FlightBody& b = bodies[k];
        if (!(b.mass > 0.0) || !std::isfinite(b.mass))
            throw std::invalid_argument(fmt::format("flight: body {} ({}): mass must be positive, got {}", k, b.name, b.mass));
        if (b.aboard >= static_cast<int>(n) || b.aboard == static_cast<int>(k) || b.aboard < -1 ||
            (b.aboard >= 0 && bodies[static_cast<std::size_t>(b.aboard)].aboard >= 0))
            throw std::invalid_argument(fmt::format("flight: body {} ({}): aboard {} is not a free body", k, b.name, b.aboard));
        if (b.aboard < 0 && !b.state.allFinite())
            throw std::invalid_argument(fmt::format("flight: body {} ({}): its state is not finite", k, b.name));
        aboard[k] = b.aboard;
    }
    // the events' order and their bodies, checked before anything is flown; after a catch the
    // payload may be aboard its catcher or lost (-2: either)
    constexpr int either = -2;
    // a payload is a leaf: no body that holds or catches others is thrown or caught (its load's
    // mass and motion would have to follow it)
    std::vector<bool> holds(n, false);
    for (std::size_t k = 0; k < n; ++k)
        if (bodies[k].aboard >= 0) holds[static_cast<std::size_t>(bodies[k].aboard)] = true;
    for (const FlightEvent& e : events)
        if (e.body < n) holds[e.body] = true;
    double last = t0;
    for (std::size_t i = 0; i < events.size(); ++i) {
        const FlightEvent& e = events[i];
        if (!(e.t >= last) || !(e.t <= t_end))
            throw std::invalid_argument(fmt::format("flight: event {} at t = {} s is out of order or outside [{}, {}]",
                                                    i, e.t, t0, t_end));
        last = e.t;
        if (e.payload >= n || e.body >= n || e.payload == e.body)
            throw std::invalid_argument(fmt::format("flight: event {}: bodies {} and {} are not two of the {}", i,
                                                    e.payload, e.body, n));
        if (aboard[e.body] != -1)
            throw std::invalid_argument(fmt::format("flight: event {}: body {} is aboard another", i, e.body));
        if (holds[e.payload])
            throw std::invalid_argument(fmt::format("flight: event {}: body {} holds or catches others, and a "
                                                    "payload cannot", i, e.payload));
        int& ap = aboard[e.payload];
        if (e.kind == EventKind::throw_payload) {
            if (ap != static_cast<int>(e.body) && ap != either)
                throw std::invalid_argument(fmt::format("flight: event {}: body {} does not hold body {}", i, e.body,
                                                        e.payload));
            if (!e.dv.allFinite()) throw std::invalid_argument(fmt::format("flight: event {}: dv is not finite", i));
            ap = -1;
        } else {
            if (ap >= 0)
                throw std::invalid_argument(
                    fmt::format("flight: event {}: body {} is not in flight to be caught by body {}", i, e.payload, e.body));
            if (std::isnan(e.capture_radius))
                throw std::invalid_argument(fmt::format("flight: event {}: the capture radius is NaN", i));
            ap = either;
        }
    }
    for (std::size_t k = 0; k < observers.size(); ++k) {
        const std::vector<double> ts = observers[k]->sample_times();
        if (!ts.empty() && (!(ts.front() >= t0) || !(ts.back() <= t_end)))
            throw std::invalid_argument(fmt::format("flight: observer {} asks for samples in [{}, {}] s, outside the "
                                                    "flight's [{}, {}] s", k, ts.front(), ts.back(), t0, t_end));
        for (std::size_t i = 1; i < ts.size(); ++i)
            if (!(ts[i] >= ts[i - 1]))
                throw std::invalid_argument(fmt::format("flight: observer {}'s sample times decrease at {}", k, i));
    }
    FlightRunner runner(m, bodies, observers);
    return runner.run(events, t0, t_end);
}

// ---- observers ----------------------------------------------------------------------------

namespace {

std::vector<double> grid(double t0, double t1, double step) {
    std::vector<double> ts;
    if (!(step > 0.0) || !std::isfinite(step) || !(t1 >= t0)) throw std::invalid_argument("flight: a grid needs step > 0");
    const auto n = static_cast<std::size_t>(std::ceil((t1 - t0) / step));
    for (std::size_t k = 0; k < n; ++k) ts.push_back(t0 + step * static_cast<double>(k));
    if (ts.empty() || ts.back() < t1) ts.push_back(t1);
    return ts;
}

} // namespace

TrajectoryRecorder::TrajectoryRecorder(double t0, double t1, double step, std::size_t bodies,
                                       std::vector<std::pair<std::size_t, std::size_t>> pairs)
    : times_(grid(t0, t1, step)), rows_(bodies), pairs_(std::move(pairs)) {}

void TrajectoryRecorder::add(std::size_t k, double t, const Inertial& x, bool free) {
    std::vector<Row>& v = rows_[k];
    // samples closer than 1 µs (an OEM epoch's resolution) are one
    if (!v.empty() && t - v.back().t < 1e-6) v.back() = {t, x, free};
    else v.push_back({t, x, free});
}

void TrajectoryRecorder::sample(const FlightSample& s) {
    for (std::size_t k = 0; k < rows_.size(); ++k) add(k, s.t(), s.state().x[k], s.state().free(k));
    for (const auto& [a, b] : pairs_) {
        PairRow r{s.t(), a, b, s.state().x[b], s.relative(a, b)};
        if (!pair_rows_.empty() && s.t() - pair_rows_.back().t < 1e-6 && pair_rows_.back().a == a &&
            pair_rows_.back().b == b)
            pair_rows_.back() = r;
        else pair_rows_.push_back(r);
    }
}

void TrajectoryRecorder::event(const EventRecord& e) {
    const double t = e.event.t;
    for (const auto& [a, b] : pairs_) {
        PairRow r{t, a, b, e.after.x[b], e.after.x[a] - e.after.x[b]};
        if (!pair_rows_.empty() && t - pair_rows_.back().t < 1e-6 && pair_rows_.back().a == a &&
            pair_rows_.back().b == b)
            pair_rows_.back() = r;
        else pair_rows_.push_back(r);
    }
    for (std::size_t k = 0; k < rows_.size(); ++k) {
        std::vector<Row>& v = rows_[k];
        const Inertial& before = e.before.x[k];
        const Inertial& after = e.after.x[k];
        if (v.empty() || t - v.back().t >= 1e-6) add(k, t, before, e.before.free(k));
        if (after == before) {
            v.back().free = e.after.free(k);
            continue;
        }
        // an impulse where a segment begins (the first row, or just after another impulse at
        // the same time): no segment of a single point, the state after it replaces the row
        const bool starts = v.size() == 1 || v[v.size() - 1].t - v[v.size() - 2].t < 1e-6;
        if (starts) v.back().state = after;
        else v.push_back({t, after, e.after.free(k)});
    }
}

AlongTrackRecorder::AlongTrackRecorder(std::size_t a, std::size_t b, std::vector<double> times)
    : a_(a), b_(b), times_(std::move(times)) {
    along_.reserve(times_.size());
}

void AlongTrackRecorder::sample(const FlightSample& s) {
    // b's position and velocity (they orient its frame) and a as b plus the separation
    const Inertial c = s.axes_of(b_);
    const Vec3 rc = c.head<3>(), rt = rc + s.relative(a_, b_).head<3>();
    const Vec3 n = rc.cross(c.tail<3>()).normalized();
    along_.push_back(rc.norm() * std::atan2(rc.cross(rt).dot(n), rc.dot(rt)));
}

ClosestApproach::ClosestApproach(std::size_t a, std::size_t b, double t0, double t1, double step)
    : a_(a), b_(b), t0_(t0), t1_(t1), times_(grid(t0, t1, step)) {}

void ClosestApproach::node(double t, const Inertial& x1) {
    const Vec3 r1 = x1.head<3>(), v1 = x1.tail<3>();
    if (r1.norm() < best_) {
        best_ = r1.norm();
        best_t_ = t;
    }
    if (have_ && t > last_t_) {
        const Vec3 r0 = last_.head<3>(), v0 = last_.tail<3>();
        if (r0.dot(v0) < 0.0 && r1.dot(v1) > 0.0) {
            // cubic Hermite of ρ on [last, t], s in [0, 1]
            const double h = t - last_t_;
            auto rho = [&](double s) {
                const double s2 = s * s, s3 = s2 * s;
                return Vec3((2 * s3 - 3 * s2 + 1) * r0 + (s3 - 2 * s2 + s) * h * v0 + (-2 * s3 + 3 * s2) * r1 +
                            (s3 - s2) * h * v1);
            };
            const double s = golden_section_min([&](double x) { return rho(x).norm(); }, 0.0, 1.0, 1e-10, 100);
            if (rho(s).norm() < best_) {
                best_ = rho(s).norm();
                best_t_ = last_t_ + s * h;
            }
        }
    }
    have_ = true;
    last_t_ = t;
    last_ = x1;
}

void ClosestApproach::sample(const FlightSample& s) { node(s.t(), s.relative(a_, b_)); }

void ClosestApproach::event(const EventRecord& e) {
    const double t = e.event.t;
    if (t < t0_ || t > t1_) return;
    // the interval before the event ends with the state before it; the next starts after it
    const Inertial before = e.before.x[a_] - e.before.x[b_], after = e.after.x[a_] - e.after.x[b_];
    if (!have_ || t > last_t_) node(t, before);
    last_ = after;
    last_t_ = t;
    have_ = true;
    if (after.head<3>().norm() < best_) {
        best_ = after.head<3>().norm();
        best_t_ = t;
    }
}

} // namespace massx

#pragma GCC diagnostic pop
