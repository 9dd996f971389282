#include "massx/keep.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/QR>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string_view>
#include <stdexcept>

namespace massx {

double KeepBox::excess(const Vec3& rho, const char** axis, const char** face) const {
    double worst = 0.0;
    const char* which = "";
    const char* side = "";
    auto check = [&](const BoxAxis& a, double v, const char* name, const char* lo_face, const char* hi_face) {
        if (a.lo - v > worst) worst = a.lo - v, which = name, side = lo_face;
        if (v - a.hi > worst) worst = v - a.hi, which = name, side = hi_face;
    };
    check(along_track, rho[0], "along_track", "-along_track", "+along_track");
    check(cross_track, rho[1], "cross_track", "-cross_track", "+cross_track");
    check(radial, rho[2], "radial", "-radial", "+radial");
    if (axis) *axis = which;
    if (face) *face = side;
    return worst;
}

double KeepBox::face_at(const std::string& face) const {
    for (const auto& [a, name] : {std::pair{&along_track, "along_track"}, std::pair{&cross_track, "cross_track"},
                                  std::pair{&radial, "radial"}}) {
        if (face == std::string("+") + name) return a->hi;
        if (face == std::string("-") + name) return a->lo;
    }
    throw std::invalid_argument("KeepBox::face_at: no face \"" + face + "\"");
}

std::string_view to_string(KeepVerdict v) {
    switch (v) {
    case KeepVerdict::held: return "held";
    case KeepVerdict::violated: return "violated";
    case KeepVerdict::stopped: return "stopped";
    }
    return "held";
}

void validate(const KeepOptions& o) {
    for (const auto& [a, name] : {std::pair{&o.box.along_track, "box.along_track"},
                                  std::pair{&o.box.cross_track, "box.cross_track"},
                                  std::pair{&o.box.radial, "box.radial"}})
        if (!std::isfinite(a->lo) || !std::isfinite(a->hi) || !(a->lo < a->hi))
            throw std::invalid_argument(fmt::format("{}: needs finite limits lo < hi, got [{}, {}]", name, a->lo, a->hi));
    if (!(o.duration > 0.0) || !(o.duration <= max_keep_duration))
        throw std::invalid_argument(fmt::format("duration: must be in (0, {}] s, got {}", max_keep_duration, o.duration));
    if (!(o.min_gap >= 0.0) || !std::isfinite(o.min_gap))
        throw std::invalid_argument(fmt::format("min_gap: must be finite and >= 0, got {}", o.min_gap));
    if (!(o.flight_lo >= 0.0) || !(o.flight_hi > o.flight_lo) || !std::isfinite(o.flight_hi))
        throw std::invalid_argument(
            fmt::format("flight_time: needs 0 <= lo < hi, finite, got [{}, {}]", o.flight_lo, o.flight_hi));
    if (!(o.max_throw_speed > 0.0))
        throw std::invalid_argument(fmt::format("max_throw_speed: must be positive, got {}", o.max_throw_speed));
    if (o.objective == Objective::min_time)
        throw std::invalid_argument("objective: a keep plans min-dv or closest exchanges, not min-time");
    if (o.drift_revs < 1 || o.drift_revs > max_truth_revs)
        throw std::invalid_argument(fmt::format("drift_revs: must be in [1, {}], got {}", max_truth_revs, o.drift_revs));
}

ReferenceOrbit reference_through(const Inertial& x, double t, double mu) {
    const Vec3 r = x.head<3>(), v = x.tail<3>();
    const Vec3 h = r.cross(v).normalized();
    ReferenceOrbit ref;
    ref.mu = mu;
    ref.radius = r.norm();
    // e_n = (sin Ω sin i, −cos Ω sin i, cos i) (truth.hpp)
    ref.inclination = std::acos(std::clamp(h[2], -1.0, 1.0));
    ref.raan = std::atan2(h[0], -h[1]);
    const double cO = std::cos(ref.raan), sO = std::sin(ref.raan);
    const double ci = std::cos(ref.inclination), si = std::sin(ref.inclination);
    const Vec3 P(cO, sO, 0.0), Q(-sO * ci, cO * ci, si);
    ref.arg_latitude = std::atan2(r.dot(Q), r.dot(P));
    ref.epoch = t;
    return ref;
}

namespace {

/// The two satellites in truth: inertial states and who holds the payload (−1: in flight).
struct Pair {
    std::array<Inertial, 2> x;
    int holder = 0;
};

/// The pair at one sample time, and satellite 0's position about satellite 1.
struct Node {
    double t = 0.0;
    Pair s;
    Vec3 rho = Vec3::Zero();
};

/// Something the plans did that a later violation may be due to: (time, cause).
struct PlanNote {
    double t = 0.0;
    std::string cause;
};

/// What the plans did, for the report: the notes a later violation's cause is taken from, what to
/// change when the last plan failed, and the last reload that left the box unattended.
struct KeepNotes {
    std::vector<PlanNote> plan;
    std::vector<KeepAdvice> failure_advice;
    std::optional<std::pair<double, double>> reload; ///< the last catch and the exit a reload waited through
};

/// Violations: runs of samples outside the box, each with its face, the times it was left and
/// re-entered (the face's excess interpolated linearly to zero) and its cause: the last thing
/// the plans did before it.
void find_violations(KeepResult& r, const KeepBox& box, const std::vector<PlanNote>& notes) {
    const std::vector<KeepSample>& k = r.samples;
    auto face_excess = [&](const KeepSample& x, const std::string& face) {
        const double at = box.face_at(face);
        const double v = face.find("along") != std::string::npos ? x.rho[0]
                         : face.find("cross") != std::string::npos ? x.rho[1] : x.rho[2];
        return face[0] == '+' ? v - at : at - v;
    };
    auto crossing = [&](const KeepSample& in, const KeepSample& out, const std::string& face) {
        const double a = face_excess(in, face), b = face_excess(out, face);
        return b > a ? out.t + (in.t - out.t) * b / (b - a) : out.t;
    };
    for (std::size_t i = 0; i < k.size(); ++i) {
        const char *ax = "", *fc = "";
        const double e = box.excess(k[i].rho, &ax, &fc);
        if (e <= 0.0) continue;
        const bool open = i > 0 && box.excess(k[i - 1].rho) > 0.0;
        if (!open) {
            KeepViolation v;
            v.t_start = v.t_end = k[i].t;
            v.left = i > 0 ? crossing(k[i - 1], k[i], fc) : k[i].t;
            r.violations.push_back(v);
        }
        KeepViolation& v = r.violations.back();
        v.t_end = k[i].t;
        v.reentered = i + 1 < k.size() ? crossing(k[i + 1], k[i], fc) : k[i].t;
        if (e > v.worst) v.worst = e, v.worst_t = k[i].t, v.axis = ax, v.face = fc;
    }
    for (KeepViolation& v : r.violations) {
        v.face_at = box.face_at(v.face);
        v.cause = "no check saw it coming";
        for (const PlanNote& n : notes)
            if (n.t <= v.t_start) v.cause = n.cause;
    }
}

/// What to change, when the keep was not held: for a keep that stopped, what its last plan
/// found; for violations, each face crossed and the reload that left it unattended.
void advise(KeepResult& r, const KeepOptions& opt, const KeepNotes& notes) {
    if (r.verdict == KeepVerdict::stopped) {
        r.advice = notes.failure_advice;
        return;
    }
    std::vector<std::string> faces;
    for (const KeepViolation& v : r.violations) {
        if (std::find(faces.begin(), faces.end(), v.face) != faces.end()) continue;
        faces.push_back(v.face);
        double worst = 0.0, when = 0.0;
        for (const KeepViolation& u : r.violations)
            if (u.face == v.face && u.worst > worst) worst = u.worst, when = u.worst_t;
        const double to = v.face[0] == '+' ? v.face_at + worst : v.face_at - worst;
        r.advice.push_back({"campaign.box." + v.axis,
                            fmt::format("the samples reach {:.3f} m beyond the {} face at {} m (t = {:.1f} s): "
                                        "a face at {:.3f} m would contain them", worst, v.face, v.face_at, when, to)});
    }
    if (notes.reload) {
        const double gap = notes.reload->second - notes.reload->first;
        r.advice.push_back({"campaign.min_gap",
                            fmt::format("the box was left at t = {:.1f} s while the mechanism reloaded (min_gap "
                                        "{} s after the catch at {:.1f} s): a throw before the exit needs a "
                                        "min_gap below {:.1f} s", notes.reload->second, opt.min_gap, notes.reload->first, gap)});
    }
    r.advice.push_back({"campaign.flight_time, campaign.max_throw_speed",
                        fmt::format("wider limits give each plan more drift-stopping throws to choose from ({} "
                                    "CW optima are tried in truth per plan)", keep_max_candidates)});
}

/// The keep's figures from its samples, shapes and exchanges: A, B's range and departure, the
/// violations, the verdict and what to change.
void conclude(KeepResult& r, const KeepOptions& o, const KeepNotes& notes) {
    r.shape_min = r.shape_max = {r.shapes.front().A, r.shapes.front().B};
    for (const KeepShapeSample& k : r.shapes) {
        r.shape_min = {std::min(r.shape_min.A, k.A), std::min(r.shape_min.B, k.B)};
        r.shape_max = {std::max(r.shape_max.A, k.A), std::max(r.shape_max.B, k.B)};
    }
    auto dev = [](double v, double v0) { return v0 > 0.0 ? std::abs(v - v0) / v0 : 0.0; };
    for (const KeepShapeSample& k : r.shapes)
        r.shape_deviation = {std::max(r.shape_deviation.A, dev(k.A, r.nominal.A)),
                             std::max(r.shape_deviation.B, dev(k.B, r.nominal.B))};
    find_violations(r, o.box, notes.plan);
    for (std::size_t i = 0; i < r.violations.size(); ++i) {
        r.time_outside += r.violations[i].duration();
        if (r.violations[i].worst > r.violations[r.worst_violation].worst) r.worst_violation = i;
    }
    if (r.verdict != KeepVerdict::stopped && !r.violations.empty()) {
        const KeepViolation& v = r.violations.front();
        r.verdict = KeepVerdict::violated;
        r.reason = fmt::format("the relative motion leaves the box at t = {:.1f} s ({:.3f} m beyond the {} face): {}",
                               v.left, v.worst, v.face, v.cause);
    }
    r.held = r.verdict == KeepVerdict::held;
    if (!r.held) advise(r, o, notes);
}

/// What to change when the CW search at t finds no drift-stopping throw: what its diagnosis
/// (optimize.hpp, Infeasibility: each limit relaxed in turn) found binding, with the values
/// that are reachable, under the campaign's keys.
[[nodiscard]] std::vector<KeepAdvice> advice_for(const Infeasibility& d, double t, const KeepOptions& opt) {
    std::vector<KeepAdvice> out;
    const std::string flights = fmt::format("[{}, {}] s", opt.flight_lo, opt.flight_hi);
    if (d.binds("flight_time") && !d.binds("t_e")) {
        std::vector<std::string> near;
        if (d.flight_below) near.push_back(fmt::format("the longest below it is {:.1f} s", *d.flight_below));
        if (d.flight_above) near.push_back(fmt::format("the shortest above it is {:.1f} s", *d.flight_above));
        out.push_back({"campaign.flight_time",
                       fmt::format("at t = {:.1f} s no drift-stopping throw of the coming revolution has its flight "
                                   "in {}; {}", t, flights, fmt::join(near, " and "))});
    }
    if (d.binds("t_e"))
        out.push_back({"campaign.flight_time",
                       fmt::format("at t = {:.1f} s no drift-stopping throw of the coming revolution has a flight up "
                                   "to {:.1f} s", t, d.flight_horizon)});
    if (d.binds("max_throw_speed") && d.cheapest_speed)
        out.push_back({"campaign.max_throw_speed",
                       fmt::format("at t = {:.1f} s the cheapest drift-stopping throw with flights in {} needs "
                                   "|dv| = {:.6f} m/s (the limit is {} m/s)", t, flights, *d.cheapest_speed,
                                   opt.max_throw_speed)});
    return out;
}

class Keeper {
  public:
    Keeper(const TruthModel& m, const ExchangeProblem& p, const KeepOptions& o)
        : m_(m), p_(p), o_(o), T_(period(m.reference.omega())), dt_(T_ / keep_samples_per_rev),
          end_(p.epoch + o.duration) {
        mass_ = {p.thrower.mass, p.catcher.mass};
    }

    KeepResult run(const KeepProgress& progress) {
        KeepResult r;
        const ReferenceOrbit& ref = m_.reference;
        Pair s;
        s.x = {cw_to_inertial(ref, p_.epoch, p_.thrower.state), cw_to_inertial(ref, p_.epoch, p_.catcher.state)};
        const char* axis = nullptr;
        const Vec3 rho0 = relative(s);
        if (o_.box.excess(rho0, &axis) > 0.0) // a precondition: the caller checks a user's box (initial_relative_position)
            throw std::invalid_argument(fmt::format("keep: the initial relative position ({:.3f}, {:.3f}, {:.3f}) m "
                                                    "(along-track, cross-track, radial) is outside the box ({})",
                                                    rho0[0], rho0[1], rho0[2], axis));
        double t = p_.epoch, last_catch = -std::numeric_limits<double>::infinity();
        r.samples.push_back({t, rho0});
        const KeepShapeSample s0 = shape_sample(t, s);
        r.shapes.push_back(s0);
        r.nominal = o_.nominal ? *o_.nominal : ShapeTarget{s0.A, s0.B};
        nominal_ = r.nominal;
        std::vector<Node> ahead; // the nodes after t, flown without an exchange
        bool stop = false;
        while (t < end_ && !stop) {
            const double horizon = std::min(end_, t + keep_lookahead_revs * T_);
            if (ahead.empty()) coast(s, t, horizon, ahead);
            else if (ahead.back().t < horizon) coast(ahead.back().s, ahead.back().t, horizon, ahead);
            const auto exit = std::find_if(ahead.begin(), ahead.end(),
                                           [&](const Node& k) { return o_.box.excess(k.rho) > 0.0; });
            Planned planned = Planned::nothing;
            if (exit != ahead.end()) planned = plan(r, s, t, exit->t, last_catch, ahead);
            if (planned == Planned::flown) {
                for (KeepPlanFailure& f : r.failures) f.recovered = true;
                last_catch = t = r.exchanges.back().t_m;
                r.shapes.push_back(shape_sample(t, s));
            } else {
                // nothing to do (or nothing possible): one revolution on; but when no exchange could
                // be planned and the exit comes within it, or no more may be made, the keep stops
                // here with the revolutions flown ahead
                const auto k = std::min<std::size_t>(keep_samples_per_rev, ahead.size());
                const bool unplanned = planned == Planned::failed && exit->t <= ahead[k - 1].t;
                stop = planned == Planned::stop || unplanned;
                const std::size_t n = stop ? ahead.size() : k;
                for (std::size_t i = 0; i < n; ++i) {
                    r.samples.push_back({ahead[i].t, ahead[i].rho});
                    if ((i + 1) % keep_samples_per_rev == 0 || i + 1 == n) r.shapes.push_back(shape_sample(ahead[i].t, ahead[i].s));
                }
                if (stop) {
                    const KeepPlanFailure& f = r.failures.back();
                    r.verdict = KeepVerdict::stopped;
                    r.stopped_at = f.t;
                    r.reason = f.reason;
                    if (unplanned)
                        r.reason += fmt::format("; without an exchange the box is left at t = {:.1f} s", f.exit_at);
                }
                s = ahead[n - 1].s;
                t = ahead[n - 1].t;
                ahead.erase(ahead.begin(), ahead.begin() + static_cast<std::ptrdiff_t>(n));
            }
            if (progress) progress(t - p_.epoch, r.exchanges.size());
        }
        r.end = t;
        r.final0 = s.x[0];
        r.final1 = s.x[1];
        r.holder = s.holder;
        // satellite 0 as the "thrower" of the along-track separation, as in the box
        const TruthDrift fd = truth_drift(m_, bodies(s), 0, 1, t, o_.drift_revs);
        r.final_drift_per_rev = fd.drift_per_rev;
        r.final_drift_rate_per_day = fd.drift_rate_per_day;
        conclude(r, o_, notes_);
        for (const KeepExchange& x : r.exchanges) {
            r.total_dv += x.dv.norm();
            r.satellite_dv[x.from] += x.dv_from.norm();
            r.satellite_dv[x.to] += x.dv_to.norm();
        }
        return r;
    }

  private:
    [[nodiscard]] static Vec3 relative(const Pair& s) { return relative_state(s.x[0], s.x[1]).head<3>(); }

    /// The flight's bodies in the state s: the two satellites and the payload (aboard its
    /// holder, or in flight with `payload`'s state).
    [[nodiscard]] std::vector<FlightBody> bodies(const Pair& s, const Inertial& payload = Inertial::Zero()) const {
        std::vector<FlightBody> b(3);
        b[0] = {"satellite 0", mass_[0], m_.drag ? m_.drag->thrower : DragBody{}, s.x[0], -1};
        b[1] = {"satellite 1", mass_[1], m_.drag ? m_.drag->catcher : DragBody{}, s.x[1], -1};
        b[2] = {"payload", p_.payload_mass, m_.drag ? m_.drag->payload : DragBody{}, payload, s.holder};
        return b;
    }

    /// The relative motion at the nodes of a flight: t0 + k·dt for k ≥ 1, before t1, and t1.
    class Nodes : public FlightObserver {
      public:
        /// Nodes at origin + k·dt for k ≥ k0 while before t1, and at t1.
        Nodes(double origin, std::size_t k0, double t1, double dt, std::vector<Node>& out) : out_(out) {
            for (std::size_t k = k0;; ++k) {
                const double tk = std::min(t1, origin + dt * static_cast<double>(k));
                times_.push_back(tk);
                if (tk >= t1) break;
            }
        }
        [[nodiscard]] std::vector<double> sample_times() const override { return times_; }
        void sample(const FlightSample& f) override {
            // satellite 0 about 1 from their separation, interpolated as such, in 1's frame (the
            // node's states orient it; a flight's end replaces them with its exact states, and
            // only those start a flight again)
            Node n;
            n.t = f.t();
            const Inertial x1 = f.axes_of(1);
            n.s.x = {Inertial(x1 + f.relative(0, 1)), x1};
            n.s.holder = f.aboard(2);
            n.rho = relative_state(n.s.x[0], x1).head<3>();
            out_.push_back(n);
        }

      private:
        std::vector<double> times_;
        std::vector<Node>& out_;
    };

    /// Flies the pair from t0 to t1 (no event between), appending a node at every t0 + k·dt
    /// before t1 and at t1; returns the pair at t1. One flight per revolution (80 nodes), so
    /// that the node at each revolution's end, where the keep may start again, is a flight's
    /// end and not an interpolation.
    Pair coast(Pair s, double t0, double t1, std::vector<Node>& out) const {
        const std::size_t per = keep_samples_per_rev;
        double t = t0;
        for (std::size_t j = 1; t < t1; ++j) {
            const double tj = std::min(t1, t0 + dt_ * static_cast<double>(per * j));
            Nodes at(t0, per * (j - 1) + 1, tj, dt_, out);
            const FlightResult r = fly(m_, bodies(s), {}, t, tj, {&at});
            s.x = {r.end.x[0], r.end.x[1]};
            out.back().s = s; // the flight's end, exact
            t = tj;
        }
        return s;
    }

    /// One candidate exchange flown from t: the nodes to its catch and after it.
    struct Flown {
        KeepExchange x;
        std::vector<Node> flight, after; ///< (t, t_m] and (t_m, t_m + lookahead]
    };

    [[nodiscard]] Flown fly_exchange(const TruthModel& mm, const Pair& s, double t, const Retarget& rt) const {
        Flown f;
        const int h = s.holder, c = 1 - h;
        const auto hi = static_cast<std::size_t>(h), ci = static_cast<std::size_t>(c);
        KeepExchange& x = f.x;
        x.from = h;
        x.to = c;
        x.t_e = rt.t_e;
        x.t_m = rt.t_m;
        x.dv = rt.dv;
        x.dv_inertial = to_inertial(mm.reference, rt.t_e, rt.dv);
        x.drift_per_rev = rt.drift_per_rev;
        x.retarget_status = rt.status;
        // the exchange flown from t: the throw at t_e and the catch at t_m, the nodes along it
        const std::vector<FlightEvent> ev{throw_event(hi, 2, rt.t_e, x.dv_inertial),
                                          catch_event(2, ci, rt.t_m, o_.capture_radius)};
        Nodes at(t, 1, rt.t_m, dt_, f.flight);
        const FlightResult fr = fly(m_, bodies(s), ev, t, rt.t_m, {&at});
        const EventRecord& thrown = fr.events[0];
        const EventRecord& caught = fr.events[1];
        x.dv_from = thrown.after.x[hi].tail<3>() - thrown.before.x[hi].tail<3>();
        x.dv_to = caught.after.x[ci].tail<3>() - caught.before.x[ci].tail<3>();
        x.miss_norm = caught.miss_norm;
        x.caught = caught.happened;
        Pair b;
        b.holder = fr.end.aboard[2];
        b.x = {fr.end.x[0], fr.end.x[1]};
        f.flight.back().s = b;
        x.states_planned = s.x;
        x.states_after = b.x;
        x.after = constants_from_state(relative_state(b.x[0], b.x[1]), 0.0, mm.reference.omega());
        const Shape sh = shape(x.after);
        x.A = sh.A;
        x.B = sh.B;
        (void)coast(b, rt.t_m, std::max(rt.t_m, std::min(end_, rt.t_m + keep_lookahead_revs * T_)), f.after);
        for (const auto* v : {&f.flight, &f.after})
            for (const Node& k : *v) x.excess = std::max(x.excess, o_.box.excess(k.rho));
        return f;
    }

    /// What a check's plan came to.
    enum class Planned { nothing, flown, waiting, failed, stop };

    /// A plan that found no exchange: recorded, with what to change when it is the keep's end.
    Planned failed(KeepResult& r, double t, double exit_at, const std::string& why, std::vector<KeepAdvice> advice,
                   Planned what = Planned::failed) {
        r.failures.push_back({t, exit_at, why, false});
        notes_.plan.push_back({t, "no exchange could be planned at t = " + fmt::format("{:.1f} s", t) + ": " + why});
        notes_.failure_advice = std::move(advice);
        return what;
    }

    /// The relative orbit's A, B at t (KeepShapeSample).
    [[nodiscard]] KeepShapeSample shape_sample(double t, const Pair& s) const {
        const double w = reference_through(s.x[1], t, m_.reference.mu).omega();
        const Shape sh = shape(constants_from_state(relative_state(s.x[0], s.x[1]), 0.0, w));
        return {t, sh.A, sh.B};
    }

    /// Plans, retargets and flies an exchange at t (the pair s there). When one is flown, appends
    /// it and its samples to r, leaves s at its catch and `ahead` after it.
    Planned plan(KeepResult& r, Pair& s, double t, double exit_at, double last_catch, std::vector<Node>& ahead);


    const TruthModel& m_;
    const ExchangeProblem& p_;
    const KeepOptions& o_;
    double T_, dt_, end_;
    std::array<double, 2> mass_{};
    ShapeTarget nominal_;
    KeepNotes notes_;
};

Keeper::Planned Keeper::plan(KeepResult& r, Pair& s, double t, double exit_at, double last_catch,
                              std::vector<Node>& ahead) {
    const int h = s.holder, c = 1 - h;
    const auto hi = static_cast<std::size_t>(h), ci = static_cast<std::size_t>(c);
    if (r.exchanges.size() >= o_.max_exchanges)
        return failed(r, t, exit_at,
                      fmt::format("the keep needs more than max_exchanges = {} exchanges", o_.max_exchanges),
                      {{"campaign.max_exchanges",
                        fmt::format("{} exchanges were made by t = {:.1f} s (day {:.2f}) of {:.2f} days",
                                    r.exchanges.size(), t, t / 86400.0, o_.duration / 86400.0)}},
                      Planned::stop);
    // the mechanism reloads: a throw allowed only beyond the coming revolution is planned
    // later, from the states there (a CW plan made days ahead would not hold)
    if (last_catch + o_.min_gap > t + T_) {
        notes_.plan.push_back({t, fmt::format("the mechanism reloads only at t = {:.1f} s (min_gap {} s after the catch "
                                         "at {:.1f} s)", last_catch + o_.min_gap, o_.min_gap, last_catch)});
        notes_.reload = {last_catch, exit_at};
        return Planned::waiting;
    }
    ++r.plans;
    const ReferenceOrbit local = reference_through(s.x[ci], t, m_.reference.mu);
    ExchangeProblem q;
    q.omega = local.omega();
    q.epoch = t;
    q.thrower = {mass_[hi], inertial_to_cw(local, t, s.x[hi])};
    q.catcher = {mass_[ci], inertial_to_cw(local, t, s.x[ci])};
    q.payload_mass = p_.payload_mass;
    TruthModel mm = m_;
    mm.reference = local;
    if (m_.drag && h == 1) std::swap(mm.drag->thrower, mm.drag->catcher);
    SearchWindow w;
    w.te_lo = std::max(t, last_catch + o_.min_gap);
    w.te_hi = w.te_lo + T_;
    w.flight_lo = o_.flight_lo;
    w.flight_hi = o_.flight_hi;
    if (std::isfinite(o_.max_throw_speed)) w.max_throw_speed = o_.max_throw_speed;
    // closest aims at the nominal A and part of the way back to the nominal B (keep.hpp,
    // keep_cross_track_pull); thrower − catcher of this exchange is ±(satellite 0 − 1), and
    // A, B do not depend on the sign
    const double B_now = shape(thrower_constants(q) - catcher_constants(q)).B;
    w.closest_target = ShapeTarget{nominal_.A, std::max(0.0, B_now + keep_cross_track_pull * (nominal_.B - B_now))};
    OptimizeResult opt;
    try {
        opt = optimize(q, o_.objective, w);
    } catch (const std::invalid_argument& e) { // a problem the search refuses (limits of exchange.hpp)
        return failed(r, t, exit_at, fmt::format("no exchange can be planned: {}", e.what()), {});
    }
    if (opt.status != OptimizeStatus::ok || opt.optima.empty()) {
        // the campaign's keys: its throw times are the revolution's, not the user's
        const BoundNames names{"", "campaign.flight_time", "campaign.max_throw_speed", ""};
        return failed(r, t, exit_at,
                      fmt::format("no drift-stopping throw in CW ({}: {})", to_string(opt.status),
                                  opt.infeasibility ? describe(*opt.infeasibility, w, names) : opt.reason),
                      opt.infeasibility ? advice_for(*opt.infeasibility, t, o_) : std::vector<KeepAdvice>{});
    }
    std::optional<Flown> best;
    const std::size_t n = std::min(keep_max_candidates, opt.optima.size());
    std::string why, key = "campaign.flight_time";
    for (std::size_t i = 0; i < n; ++i) {
        const ExchangeResult& e = opt.optima[i].exchange;
        ++r.retargets;
        const Retarget rt = retarget(mm, q, e.t_e, e.t_m, e.thrown.dv, o_.drift_revs);
        if (!rt.ok()) {
            why = fmt::format("candidate {} at t_e = {:.1f} s: {}", i + 1, e.t_e, rt.reason);
            continue;
        }
        // the retargeting moves t_m and δv: the limits hold for the plan that is flown, to
        // the tolerances of every campaign's (check_exchange)
        const double tau = rt.t_m - rt.t_e;
        const CampaignLimits lim{0.0, o_.flight_lo, o_.flight_hi, INFINITY, o_.max_throw_speed};
        const CampaignCheck lc = check_exchange(t, lim, std::nullopt, rt.t_e, rt.t_m, rt.dv.norm());
        if (lc.flight_out > campaign_time_slack) {
            why = fmt::format("candidate {}: retargeted, its flight time {:.3f} s leaves [{}, {}] s", i + 1, tau,
                              o_.flight_lo, o_.flight_hi);
            key = "campaign.flight_time";
            continue;
        }
        if (lc.speed_excess > 0.0) {
            why = fmt::format("candidate {}: retargeted, its throw speed {:.6f} m/s exceeds {} m/s", i + 1,
                              rt.dv.norm(), o_.max_throw_speed);
            key = "campaign.max_throw_speed";
            continue;
        }
        Flown f = fly_exchange(mm, s, t, rt);
        if (!f.x.caught) {
            why = fmt::format("candidate {}: retargeted, its payload misses the catcher by {:.3e} m (capture "
                              "radius {} m) in the keep's flight", i + 1, f.x.miss_norm, o_.capture_radius);
            key = "errors.capture_radius";
            continue;
        }
        f.x.planned_at = t;
        f.x.exit_at = exit_at;
        f.x.dv_cw = e.thrown.dv;
        f.x.candidate = i;
        if (!best || f.x.excess < best->x.excess) best = std::move(f);
        if (best->x.excess <= 0.0) break;
    }
    if (!best)
        return failed(r, t, exit_at, fmt::format("no CW optimum could be flown in truth ({})", why),
                      {{key, fmt::format("at t = {:.1f} s the {} CW optima tried could not be flown: the last, {}",
                                         t, n, why)}});
    KeepExchange& x = best->x;
    // the drift's rate of change after the catch (drag makes it grow): the same drift
    // samples as the retargeting's, flown from the catch
    const Pair& after = best->flight.back().s;
    x.drift_rate_per_day = truth_drift(mm, bodies(after), static_cast<std::size_t>(x.from),
                                       static_cast<std::size_t>(x.to), x.t_m, o_.drift_revs)
                               .drift_rate_per_day;
    notes_.plan.push_back({t, x.excess > 0.0
                             ? fmt::format("the best of the exchanges planned at t = {:.1f} s (of {} CW optima "
                                           "tried) leaves the box by {:.3f} m", t, n, x.excess)
                             : fmt::format("it came sooner than the {} revolutions checked after the catch at "
                                           "t = {:.1f} s", keep_lookahead_revs, x.t_m)});
    for (const Node& k : best->flight) r.samples.push_back({k.t, k.rho});
    s = after;
    ahead = std::move(best->after);
    r.exchanges.push_back(x);
    return Planned::flown;
}


} // namespace

namespace {

/// The truth state where an exchange of a campaign starts: both satellites, who holds the
/// payload, and when (the epoch, or the previous catch).
struct TruthLeg {
    std::array<Inertial, 2> x{Inertial::Zero(), Inertial::Zero()};
    int holder = 0;
    double t = 0.0;
};

/// One exchange of a campaign flown in truth from `from`: thrown at t_e by the holder, caught at
/// t_m by the other, the throw retargeted from dv0 to hit (retarget_revs > 0: t_m moved to stop
/// the drift over so many revolutions), the drift over drift_revs measured after the catch (0:
/// none). The leg after the catch goes to `next` when the retargeting converges.
TruthCampaignStep fly_truth_step(const TruthModel& m, const ExchangeProblem& p, const TruthLeg& from,
                                 const CampaignStep& st, double t_e, double t_m, const Vec3& dv0, int retarget_revs,
                                 int drift_revs, TruthLeg& next) {
    const ReferenceOrbit& ref = m.reference;
    const int h = from.holder, c = 1 - h;
    const auto hi = static_cast<std::size_t>(h), ci = static_cast<std::size_t>(c);
    const std::array<double, 2> mass{p.thrower.mass, p.catcher.mass};
    ExchangeProblem q;
    q.omega = ref.omega();
    q.epoch = from.t;
    q.thrower = {mass[hi], inertial_to_cw(ref, from.t, from.x[hi])};
    q.catcher = {mass[ci], inertial_to_cw(ref, from.t, from.x[ci])};
    q.payload_mass = p.payload_mass;
    TruthModel mm = m;
    if (m.drag && h == 1) std::swap(mm.drag->thrower, mm.drag->catcher);
    TruthCampaignStep s;
    s.from = h;
    s.to = c;
    s.dv_cw = st.result.thrown.dv;
    s.t_e_cw = st.result.t_e;
    s.t_m_cw = st.result.t_m;
    s.retarget = retarget(mm, q, t_e, t_m, dv0, retarget_revs);
    if (!s.retarget.ok()) return s;
    const Retarget& rt = s.retarget;
    s.t_e = rt.t_e;
    s.t_m = rt.t_m;
    s.dv = rt.dv;
    s.dv_inertial = to_inertial(ref, rt.t_e, rt.dv);
    const TruthFlight fl = fly_plan(mm, q, rt.t_e, rt.t_m, rt.dv, drift_revs);
    next.x[hi] = fl.thrower_after;
    next.x[ci] = fl.catcher_after;
    next.holder = c;
    next.t = rt.t_m;
    s.drift_per_rev = fl.drift_per_rev;
    s.relative_after = relative_state(next.x[0], next.x[1]);
    s.after = constants_from_state(s.relative_after, 0.0, q.omega);
    const Shape sh = shape(s.after);
    s.A = sh.A;
    s.B = sh.B;
    return s;
}

/// The target's conditions in truth (TruthReach): A (or C2, C3 when the target's A is 0), B (or
/// C5, C6), the drift.
std::vector<TruthReachCondition> reach_conditions(const ReshapeTarget& t, const Constants& c, double drift) {
    std::vector<TruthReachCondition> out;
    const Shape sh = shape(c);
    if (t.A > 0.0) out.push_back({"A", sh.A - t.A, truth_reach_size_tol});
    else out.insert(out.end(), {{"C2", c[1], truth_reach_size_tol}, {"C3", c[2], truth_reach_size_tol}});
    if (t.B > 0.0) out.push_back({"B", sh.B - t.B, truth_reach_size_tol});
    else out.insert(out.end(), {{"C5", c[4], truth_reach_size_tol}, {"C6", c[5], truth_reach_size_tol}});
    out.push_back({"drift", drift, retarget_drift_tol});
    return out;
}

/// The largest |value| / tolerance.
double worst_scaled(const std::vector<TruthReachCondition>& cs) {
    double w = 0.0;
    for (const TruthReachCondition& c : cs) w = std::max(w, std::abs(c.value) / c.tolerance);
    return w;
}

/// Solves the last event times of a campaign flown in truth (out, its legs `starts`) so that it
/// ends at the goal's target (keep.hpp's fly_campaign_in_truth); fills out.reach and, when the
/// target is not reached, out.ok and out.reason.
class TruthReacher {
  public:
    TruthReacher(const TruthModel& m, const ExchangeProblem& p, const CampaignFlight& f, int drift_revs,
                 const TruthReshapeGoal& g, const std::vector<TruthLeg>& starts, TruthCampaign& out)
        : m_(m), p_(p), f_(f), revs_(drift_revs), g_(g), starts_(starts), out_(out), n_(out.steps.size()),
          T_(period(m.reference.omega())) {
        for (const TruthCampaignStep& s : out.steps) times_.insert(times_.end(), {s.t_e, s.t_m});
        const std::size_t nc = reach_conditions(g.target, Constants::Zero(), 0.0).size();
        for (std::size_t k = 0; k < std::min(nc, 2 * n_); ++k) free_.push_back(2 * n_ - 1 - k);
        first_ = free_.back() / 2;
        for (auto it = free_.rbegin(); it != free_.rend(); ++it)
            out_.reach.moved.push_back(fmt::format("{} {}", *it % 2 == 0 ? "t_e" : "t_m", *it / 2 + 1));
    }

    void run() {
        TruthReach& r = out_.reach;
        r.tried = true;
        Eval cur = eval(times_, false);
        if (!cur.ok) return fail("the retargeted sequence cannot be flown again: " + cur.why);
        std::vector<double> tt = times_;
        const auto np = static_cast<Eigen::Index>(free_.size());
        const auto nc = static_cast<Eigen::Index>(cur.conditions.size());
        std::string stop;
        while (worst_scaled(cur.conditions) > truth_reach_aim && r.steps < truth_reach_max_steps) {
            // the Jacobian of the scaled conditions in the free times, forward differences
            Eigen::MatrixXd J(nc, np);
            const Eigen::VectorXd r0 = scaled(cur);
            for (Eigen::Index j = 0; j < np; ++j) {
                std::optional<Eval> e;
                double h = 1e-4 * T_;
                for (double sign : {1.0, -1.0}) {
                    std::vector<double> t1 = tt;
                    t1[free_[static_cast<std::size_t>(j)]] += sign * h;
                    if (blocking(tt, t1).first < 1.0) continue;
                    e = eval(t1, false);
                    if (e->ok) {
                        h *= sign;
                        break;
                    }
                }
                if (!e || !e->ok) {
                    stop = fmt::format("the truth flight fails when {} moves by {:.3f} s{}", name(j), h,
                                       e ? ": " + e->why : " (both ways leave a limit)");
                    break;
                }
                J.col(j) = (scaled(*e) - r0) / h;
            }
            if (!stop.empty()) break;
            Eigen::VectorXd d = J.completeOrthogonalDecomposition().solve(-r0);
            if (!d.allFinite()) {
                stop = "the Jacobian is singular";
                break;
            }
            // at most a twentieth of a period per time, and within the limits
            d *= std::min(1.0, 0.05 * T_ / d.cwiseAbs().maxCoeff());
            std::vector<double> t1 = tt;
            for (Eigen::Index j = 0; j < np; ++j) t1[free_[static_cast<std::size_t>(j)]] += d[j];
            const auto [alpha, limit] = blocking(tt, t1);
            ++r.steps;
            r.blocked = alpha < 1.0 ? limit : "";
            bool moved = false;
            for (double a = alpha; a > alpha / 100.0 && a > 0.0; a /= 2.0) {
                std::vector<double> ta = tt;
                for (Eigen::Index j = 0; j < np; ++j) ta[free_[static_cast<std::size_t>(j)]] += a * d[j];
                Eval e = eval(ta, false);
                if (e.ok && scaled(e).norm() < r0.norm()) {
                    tt = ta;
                    cur = std::move(e);
                    moved = true;
                    break;
                }
            }
            if (!moved) {
                stop = alpha > 0.0 ? "no step along the Gauss–Newton direction reduces the residual" : "";
                break;
            }
        }
        // the point reached, flown with every drift measured, into the report
        Eval fin = eval(tt, true);
        if (!fin.ok) return fail("the solution cannot be flown again: " + fin.why);
        for (std::size_t k = first_; k < n_; ++k) out_.steps[k] = fin.steps[k - first_];
        out_.final = fin.end.x;
        out_.holder = fin.end.holder;
        out_.total_dv = 0.0;
        for (const TruthCampaignStep& s : out_.steps) out_.total_dv += s.dv.norm();
        r.conditions = fin.conditions;
        if (worst_scaled(fin.conditions) > 1.0) {
            const TruthReachCondition* w = &fin.conditions.front();
            for (const TruthReachCondition& c : fin.conditions)
                if (std::abs(c.value) / c.tolerance > std::abs(w->value) / w->tolerance) w = &c;
            std::string moved;
            for (const std::string& s : r.moved) moved += (moved.empty() ? "" : ", ") + s;
            std::string why = !r.blocked.empty() ? fmt::format("; the step is stopped by {}", r.blocked)
                              : !stop.empty()    ? "; " + stop
                                                 : "";
            return fail(fmt::format("the target cannot be reached in truth by moving {}: after {} step{}, {} is off by "
                                    "{:.4g} {} (tolerance {:g}){}",
                                    moved, r.steps, r.steps == 1 ? "" : "s", w->name, w->value,
                                    w->name == "drift" ? "m/rev" : "m", w->tolerance, why));
        }
        verify();
    }

  private:
    struct Eval {
        bool ok = false;
        std::string why;
        std::vector<TruthCampaignStep> steps; ///< exchanges first_..n−1
        TruthLeg end;
        std::vector<TruthReachCondition> conditions;
    };

    [[nodiscard]] std::string name(Eigen::Index j) const {
        return out_.reach.moved[free_.size() - 1 - static_cast<std::size_t>(j)];
    }

    [[nodiscard]] static Eigen::VectorXd scaled(const Eval& e) {
        Eigen::VectorXd v(static_cast<Eigen::Index>(e.conditions.size()));
        for (std::size_t i = 0; i < e.conditions.size(); ++i)
            v[static_cast<Eigen::Index>(i)] = e.conditions[i].value / e.conditions[i].tolerance;
        return v;
    }

    /// The moved exchanges flown at the times tt, from the truth states before the first of
    /// them, each retargeted to hit (from the sequence's δv); the drift after each catch with
    /// `every_drift`, else after the last only.
    [[nodiscard]] Eval eval(const std::vector<double>& tt, bool every_drift) {
        ++out_.reach.flights;
        Eval e;
        TruthLeg leg = starts_[first_];
        for (std::size_t k = first_; k < n_; ++k) {
            const bool last = k + 1 == n_;
            TruthLeg next;
            TruthCampaignStep s;
            try {
                s = fly_truth_step(m_, p_, leg, f_.steps[k], tt[2 * k], tt[2 * k + 1], out_.steps[k].dv, 0,
                                   last || every_drift ? revs_ : 0, next);
            } catch (const std::exception& x) { // a candidate that takes a body out of the model
                e.why = fmt::format("exchange {}: {}", k + 1, x.what());
                return e;
            }
            if (!s.retarget.ok()) {
                e.why = fmt::format("exchange {}: {}", k + 1, s.retarget.reason);
                return e;
            }
            e.steps.push_back(s);
            leg = next;
        }
        e.end = leg;
        e.conditions = reach_conditions(g_.target, e.steps.back().after, e.steps.back().drift_per_rev);
        e.ok = true;
        return e;
    }

    /// The limits on the event times tt, each as a slack that is ≥ 0 when met, with its name.
    [[nodiscard]] std::vector<std::pair<double, std::string>> slacks(const std::vector<double>& tt) const {
        const CampaignLimits& l = g_.limits;
        std::vector<std::pair<double, std::string>> s;
        for (std::size_t k = 0; k < n_; ++k) {
            const double te = tt[2 * k], tm = tt[2 * k + 1];
            if (k == 0) s.emplace_back(te - p_.epoch, fmt::format("the epoch (t_e 1 >= {} s)", p_.epoch));
            else
                s.emplace_back(te - tt[2 * k - 1] - l.min_gap,
                               fmt::format("min_gap = {} s (t_e {} - t_m {})", l.min_gap, k + 1, k));
            s.emplace_back(tm - te - l.flight_lo, fmt::format("the flight window (t_m {} - t_e {} >= {} s)", k + 1,
                                                              k + 1, l.flight_lo));
            s.emplace_back(l.flight_hi - (tm - te), fmt::format("the flight window (t_m {} - t_e {} <= {} s)", k + 1,
                                                                k + 1, l.flight_hi));
            s.emplace_back(p_.epoch + l.horizon - tm,
                           fmt::format("the horizon (t_m {} <= {} s)", k + 1, p_.epoch + l.horizon));
        }
        return s;
    }

    /// How far (0..1) the times may go from t0 towards t1 within the limits (a limit already
    /// broken at t0 may not get worse), and the first limit that stops them.
    [[nodiscard]] std::pair<double, std::string> blocking(const std::vector<double>& t0,
                                                          const std::vector<double>& t1) const {
        const auto s0 = slacks(t0), s1 = slacks(t1);
        double alpha = 1.0;
        std::string which;
        for (std::size_t i = 0; i < s0.size(); ++i) {
            const double lo = std::min(s0[i].first, 0.0);
            if (s1[i].first >= lo) continue;
            const double a = std::max(0.0, (s0[i].first - lo) / (s0[i].first - s1[i].first));
            if (a < alpha) alpha = a, which = s0[i].second;
        }
        return {alpha, which};
    }

    /// The sequence flown again from the epoch as one flight, its end measured.
    void verify() {
        TruthReach& r = out_.reach;
        std::vector<FlightEvent> ev;
        for (const TruthCampaignStep& s : out_.steps) {
            ev.push_back(throw_event(static_cast<std::size_t>(s.from), plan_payload, s.t_e, s.dv_inertial));
            ev.push_back(catch_event(plan_payload, static_cast<std::size_t>(s.to), s.t_m));
        }
        std::vector<FlightBody> b = plan_bodies(m_, p_);
        const double t_end = out_.steps.back().t_m;
        const FlightResult fr = fly(m_, b, ev, p_.epoch, t_end);
        for (std::size_t k = 0; k < b.size(); ++k) {
            b[k].state = fr.end.x[k];
            b[k].aboard = fr.end.aboard[k];
        }
        const TruthCampaignStep& last = out_.steps.back();
        const Shape sh = shape(constants_from_state(relative_state(fr.end.x[0], fr.end.x[1]), 0.0, m_.reference.omega()));
        r.check_A = sh.A;
        r.check_B = sh.B;
        r.check_drift_per_rev = truth_drift(m_, b, static_cast<std::size_t>(last.from),
                                            static_cast<std::size_t>(last.to), t_end, revs_)
                                    .drift_per_rev;
        const std::vector<TruthReachCondition> again =
            reach_conditions(g_.target, constants_from_state(relative_state(fr.end.x[0], fr.end.x[1]), 0.0,
                                                             m_.reference.omega()),
                             r.check_drift_per_rev);
        if (worst_scaled(again) > 1.0)
            return fail(fmt::format("the solution flown again from the epoch as one flight ends at A = {:.4f} m, B = "
                                    "{:.4f} m, drift {:.3e} m/rev: beyond the tolerances ({} m, {} m/rev)",
                                    r.check_A, r.check_B, r.check_drift_per_rev, truth_reach_size_tol,
                                    retarget_drift_tol));
        r.verified = true;
        r.reached = true;
    }

    void fail(const std::string& why) {
        out_.ok = false;
        out_.reason = why;
    }

    const TruthModel& m_;
    const ExchangeProblem& p_;
    const CampaignFlight& f_;
    int revs_;
    const TruthReshapeGoal& g_;
    const std::vector<TruthLeg>& starts_;
    TruthCampaign& out_;
    std::size_t n_;
    double T_;
    std::vector<double> times_;      ///< t_e 1, t_m 1, t_e 2, ... as retargeted
    std::vector<std::size_t> free_;  ///< indices into times_ that move, the last first
    std::size_t first_ = 0;          ///< the first exchange they move
};

} // namespace

TruthCampaign fly_campaign_in_truth(const TruthModel& m, const ExchangeProblem& p, const CampaignFlight& f,
                                    int drift_revs, const std::optional<TruthReshapeGoal>& goal) {
    if (drift_revs < 1 || drift_revs > max_truth_revs)
        throw std::invalid_argument(fmt::format("drift_revs: must be in [1, {}], got {}", max_truth_revs, drift_revs));
    if (!f.ok) throw std::invalid_argument("fly_campaign_in_truth: the CW campaign was not flown: " + f.reason);
    validate(p);
    const ReferenceOrbit& ref = m.reference;
    TruthCampaign out;
    TruthLeg leg{{cw_to_inertial(ref, p.epoch, p.thrower.state), cw_to_inertial(ref, p.epoch, p.catcher.state)}, 0,
                 p.epoch};
    std::vector<TruthLeg> starts;
    for (std::size_t i = 0; i < f.steps.size(); ++i) {
        const CampaignStep& st = f.steps[i];
        if (st.from != leg.holder)
            throw std::invalid_argument("fly_campaign_in_truth: exchange thrown by a satellite without the payload");
        const bool last = i + 1 == f.steps.size();
        const ExchangeResult& e = st.result;
        starts.push_back(leg);
        TruthLeg next;
        // revs 0: the hit only (the drift of an intermediate orbit is the plan's to keep)
        const TruthCampaignStep s =
            fly_truth_step(m, p, leg, st, e.t_e, e.t_m, e.thrown.dv, last ? drift_revs : 0, drift_revs, next);
        if (!s.retarget.ok()) {
            out.ok = false;
            out.reason = fmt::format("exchange {} (t_e = {:.3f} s) cannot be retargeted in truth: {}", i + 1, e.t_e,
                                     s.retarget.reason);
            break;
        }
        out.total_dv += s.dv.norm();
        out.steps.push_back(s);
        leg = next;
    }
    out.final = leg.x;
    out.holder = leg.holder;
    if (goal && out.ok && !out.steps.empty()) {
        TruthReacher reach(m, p, f, drift_revs, *goal, starts, out);
        reach.run();
    }
    return out;
}

std::vector<TruthSample> campaign_states(const TruthModel& m, const ExchangeProblem& p,
                                         const std::vector<TruthEvent>& events, double t_end, double step,
                                         double capture_radius, std::vector<EventRecord>* records) {
    if (!(step > 0.0) || !std::isfinite(step) || !std::isfinite(t_end) || (t_end - p.epoch) / step > 2e6)
        throw std::invalid_argument("campaign_states: step must be positive and give at most 2e6 samples");
    double last = p.epoch;
    std::vector<FlightEvent> ev;
    for (const TruthEvent& e : events) {
        if (!(e.t_e >= last) || !(e.t_m > e.t_e) || !(e.t_m <= t_end))
            throw std::invalid_argument("campaign_states: events out of order or beyond t_end");
        if (e.from != 0 && e.from != 1) throw std::invalid_argument("campaign_states: a thrower is satellite 0 or 1");
        last = e.t_m;
        const auto from = static_cast<std::size_t>(e.from);
        ev.push_back(throw_event(from, plan_payload, e.t_e, e.dv_inertial));
        ev.push_back(catch_event(plan_payload, 1 - from, e.t_m, capture_radius));
    }
    const std::vector<FlightBody> bodies = plan_bodies(m, p);
    TrajectoryRecorder rec(p.epoch, t_end, step, bodies.size());
    FlightResult r = fly(m, bodies, ev, p.epoch, t_end, {&rec});
    if (records) *records = std::move(r.events);
    return trajectory_samples(rec.rows());
}

Vec3 initial_relative_position(const TruthModel& m, const ExchangeProblem& p) {
    const ReferenceOrbit& ref = m.reference;
    return relative_state(cw_to_inertial(ref, p.epoch, p.thrower.state), cw_to_inertial(ref, p.epoch, p.catcher.state))
        .head<3>();
}

KeepResult keep(const TruthModel& m, const ExchangeProblem& p, const KeepOptions& o, const KeepProgress& progress) {
    validate(o);
    validate(p);
    Keeper k(m, p, o);
    return k.run(progress);
}

} // namespace massx
