// massx campaign: a sequence of exchanges driven by the scenario's campaign block (campaign.hpp,
// docs/campaign.md). Goal "reshape": the cheapest sequence taking the relative orbit to a target.
#include "internal.hpp"

#include "massx/oem.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

namespace massx {

namespace commands {

void declare_campaign(CLI::App& app, CampaignOptions& o, unsigned /*threads*/) {
    auto* c = add_command(app, 
        "campaign", "A sequence of exchanges, the payload going back and forth: the campaign block's goal");
    add_common(*c, o.common, "Scenario file (JSON) with a campaign block");
    add_trajectory(*c, o.common,
                   "Write both satellites, the payload in flight and the relative motion from the "
                   "epoch to one period after the last catch (CSV, as for exchange)");
    c->add_option("--oem", o.common.oem,
                  "Write the satellites' and the payload's inertial motion in the truth model (a keep, or "
                  "\"model\": \"truth\") as a CCSDS OEM file (KVN, EME2000, UTC from epoch_utc, km and km/s; "
                  "CREATION_DATE the time of writing, or SOURCE_DATE_EPOCH)");
    c->add_option("--oem-version", o.common.oem_version,
                  "2.0 (CCSDS 502.0-B-2, one file; default) or 1.0 (502.0-B-1, as GMAT reads it: one file "
                  "per body, FILE with -thrower, -catcher, -payload before its extension)")
        ->check(CLI::IsMember({"1.0", "2.0"}));
}

} // namespace commands

namespace {

/// --oem: the campaign flown again in truth with its samples every 1/40 revolution. When a
/// reported catch misses in that flight (beyond errors.capture_radius: the re-flight differs
/// from the planning flights by millimetres), no file is written and the reason is returned,
/// rather than a file showing another campaign.
std::string write_oem(const CampaignOptions& o, const Scenario& sc, const TruthModel& m,
                      const std::vector<TruthEvent>& ev, double t_end) {
    const double step = period(m.reference.omega()) / 40.0;
    std::vector<EventRecord> flown;
    const auto rows = campaign_states(m, sc.problem, ev, t_end, step, sc.errors.capture_radius, &flown);
    for (std::size_t i = 1; i < flown.size(); i += 2)
        if (!flown[i].happened)
            return fmt::format("--oem: flown again from the epoch, catch {} (t_m = {:.3f} s) misses by {:.3e} m, "
                               "beyond errors.capture_radius = {} m; no OEM written", i / 2 + 1, flown[i].event.t,
                               flown[i].miss_norm, sc.errors.capture_radius);
    for (const OemFile& f : render_oem_files(o.common.oem, o.common.oem_version, sc.name, rows, sc.problem.epoch,
                                             sc.epoch_utc.value_or(0.0), oem_creation_time()))
        write_file_atomically(f.path, f.text);
    return {};
}

/// The goal keep: the formation held in its box in the truth model (keep.hpp).
Outcome run_keep(const CampaignOptions& o, const Scenario& sc, const CampaignSpec& cs) {
    KeepOptions k = *cs.keep;
    k.capture_radius = sc.errors.capture_radius; // a catch merges within it (flight.hpp)
    const TruthModel m = truth_model(sc);
    const Vec3 rho_start = initial_relative_position(m, sc.problem); // keep()'s precondition, a user's box
    const char* box_axis = nullptr;
    if (k.box.excess(rho_start, &box_axis) > 0.0)
        throw InputError(fmt::format("{}: /campaign/box/{}: the initial relative position ({:.3f}, {:.3f}, {:.3f}) m "
                                     "(along-track, cross-track, radial) is outside the box",
                                     sc.source, box_axis, rho_start[0], rho_start[1], rho_start[2]));
    KeepProgress progress;
    if (o.common.progress)
        progress = [&, last = std::chrono::steady_clock::now()](double done, std::size_t n) mutable {
            const auto now = std::chrono::steady_clock::now();
            if (now - last < std::chrono::milliseconds(200) && done < k.duration) return;
            last = now;
            fmt::print(stderr, "\rmassx campaign: keep, day {:.1f} of {:.1f}, {} exchange{}   ", done / 86400.0,
                       k.duration / 86400.0, n, n == 1 ? "" : "s");
            if (done >= k.duration) fmt::print(stderr, "\n");
        };
    KeepResult r;
    try {
        r = keep(m, sc.problem, k, progress);
    } catch (const InputError& e) {
        throw InputError(sc.source + ": " + e.what());
    }
    KeepReport rep = keep_report(sc, k, std::move(r), m, cs.isp);
    Outcome out;
    if (commands::wants_trajectory(o.common))
        commands::emit_trajectory(out, o.common, keep_trajectory_table(rep),
                                  [&](const TrajectoryTable& t) { return render_keep_trajectory(sc, rep, t); });
    if (!o.common.oem.empty()) {
        std::vector<TruthEvent> ev;
        for (const KeepExchange& x : rep.result.exchanges) ev.push_back({x.from, x.t_e, x.t_m, x.dv_inertial});
        rep.oem_error = write_oem(o, sc, m, ev, rep.result.end);
    }
    out.warnings = rep.warnings;
    if (!rep.result.held) {
        out.answered = false;
        out.reason = rep.result.reason;
    } else if (!rep.oem_error.empty()) {
        out.answered = false;
        out.reason = rep.oem_error;
    }
    commands::render_into(out, o.common.format(), [&](Format f, nlohmann::ordered_json* j) {
        return render_keep(sc, rep, f, j);
    });
    return out;
}

/// Σ|Δv| of each satellite's own velocity changes over the campaign, m/s.
std::array<double, 2> satellite_dv(const CampaignFlight& f) {
    std::array<double, 2> dv{0.0, 0.0};
    for (const CampaignStep& st : f.steps) {
        dv[static_cast<std::size_t>(st.from)] += st.dv_from.norm();
        dv[static_cast<std::size_t>(st.to)] += st.dv_to.norm();
    }
    return dv;
}

} // namespace

Outcome run_campaign(const CampaignOptions& o, const Scenario& sc) {
    if (!sc.campaign)
        throw InputError(sc.source + ": /campaign: required by campaign (the goal, its target and "
                                     "limits; docs/campaign.md)");
    if (!o.common.trajectory.empty()) check_writable(o.common.trajectory);
    const CampaignSpec& cs = *sc.campaign;
    if (!o.common.oem.empty()) {
        if (cs.model != CampaignModel::truth)
            throw InputError(sc.source + ": --oem: an OEM file holds inertial motion, which a reshape in CW does not "
                                         "have (\"model\": \"truth\" in the campaign block, or the goal keep)");
        check_oem_writable(o.common.oem, o.common.oem_version);
    }
    if (cs.keep) return run_keep(o, sc, cs);
    ReshapeReport rep;
    rep.result = reshape(sc.problem, cs.target, cs.limits, cs.options);
    const ReshapeResult& r = rep.result;
    const CampaignFlight& f = r.best.flight;
    Outcome out;
    if (commands::wants_trajectory(o.common) && f.ok) {
        // 400 samples per period, coarser for long spans: at most about 2e5 per body
        const double per = period(sc.problem.omega);
        const double end = (f.steps.empty() ? sc.problem.epoch : f.steps.back().result.t_m) + per;
        const double step = std::max(per / 400.0, (end - sc.problem.epoch) / 2e5);
        commands::emit_trajectory(out, o.common, cw_trajectory_table(sc, campaign_trajectory(sc.problem, f, step)),
                                  [&](const TrajectoryTable& t) { return render_campaign_trajectory(sc, f, t); });
    }
    rep.warnings = sc.warnings;
    rep.propellant = propellant_equivalent(sc.problem, cs.isp, satellite_dv(f));
    // the model truth: the CW sequence flown again in truth, each throw retargeted; the answer is
    // then the truth one, the CW plan under "cw"
    if (cs.model == CampaignModel::truth && r.found) {
        const TruthModel& m = rep.model.emplace(truth_model(sc));
        // the sequence retargeted, then its last times solved so that it ends at the target in truth
        TruthCampaign& tc =
            rep.truth.emplace(fly_campaign_in_truth(m, sc.problem, f, cs.drift_revs, TruthReshapeGoal{cs.target, cs.limits}));
        check_truth_limits(tc, sc.problem, cs.limits);
        if (!o.common.oem.empty() && tc.ok) {
            std::vector<TruthEvent> ev;
            for (const TruthCampaignStep& x : tc.steps) ev.push_back({x.from, x.t_e, x.t_m, x.dv_inertial});
            rep.oem_error = write_oem(o, sc, m, ev, ev.back().t_m + period(m.reference.omega()));
        }
    }
    out.warnings = rep.warnings;
    if (!r.found) {
        out.answered = false;
        out.reason = r.reason;
    } else if (rep.truth && !rep.truth->ok) {
        out.answered = false;
        out.reason = rep.truth->reason;
    } else if (!rep.oem_error.empty()) {
        out.answered = false;
        out.reason = rep.oem_error;
    }
    commands::render_into(out, o.common.format(), [&](Format format, nlohmann::ordered_json* j) {
        return render_campaign(sc, rep, format, j);
    });
    return out;
}


namespace {
constexpr SweepColumn campaign_columns[] = {
    {"met", "/met"}, {"total_dv", "/total_dv"}, {"final_A", "/final/A"}, {"final_B", "/final/B"},
    {"final_drift_per_rev", "/final/drift_per_rev"}, {"t_e_1", "/sequence/0/t_e"},
    {"t_m_1", "/sequence/0/t_m"}, {"t_e_2", "/sequence/1/t_e"}, {"t_m_2", "/sequence/1/t_m"}};
} // namespace

const Command campaign_command{
    "campaign", true, commands::setup_of<CampaignOptions, commands::declare_campaign>,
    commands::run_of<CampaignOptions, run_campaign>, campaign_columns};

} // namespace massx
