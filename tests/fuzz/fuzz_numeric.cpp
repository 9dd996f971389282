// libFuzzer harness: arbitrary doubles (raw bit patterns: ±0, subnormals, huge values, NaNs)
// into the library's public functions. std::invalid_argument is a fine answer; a result marked
// ok must be finite; a crash, a sanitizer report or a hang is a finding.
#include "massx/error_budget.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

using namespace massx;

namespace {

struct Reader {
    const std::uint8_t* p;
    std::size_t n;
    double next() {
        double d = 0.0;
        if (n >= 8) {
            std::memcpy(&d, p, 8);
            p += 8;
            n -= 8;
        }
        return d;
    }
};

void require(bool ok) {
    if (!ok) std::abort();
}

void check_exchange(const ExchangeResult& r) {
    if (!r.ok()) {
        require(r.thrown.dv.allFinite()); // never NaN, even when singular
        return;
    }
    require(r.thrown.dv.allFinite() && r.thrower.allFinite() && r.catcher.allFinite() &&
            r.relative.allFinite() && r.payload_arrival.allFinite() && r.catcher_after.allFinite());
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    const std::uint8_t which = data[0] % 5;
    Reader in{data + 1, size - 1};
    ExchangeProblem p;
    p.omega = in.next();
    p.epoch = in.next();
    p.thrower.mass = in.next();
    p.catcher.mass = in.next();
    p.payload_mass = in.next();
    for (int i = 0; i < 6; ++i) p.thrower.state[i] = in.next();
    for (int i = 0; i < 6; ++i) p.catcher.state[i] = in.next();
    const double t_e = in.next(), t_m = in.next();
    try {
        switch (which) {
        case 0: {
            const ThrowSolution t = solve_throw(p.thrower.state, p.catcher.state, t_m - t_e, p.omega);
            require(t.dv.allFinite());
            break;
        }
        case 1: check_exchange(exchange(p, t_e, t_m)); break;
        case 2: {
            const DriftStopResult r = solve_drift_stop(p, t_e, 3, std::abs(t_m - t_e));
            for (const auto& s : r.solutions) check_exchange(s);
            break;
        }
        case 3: {
            SearchWindow w;
            w.te_lo = t_e;
            w.te_hi = t_m;
            w.flight_lo = std::abs(in.next());
            w.flight_hi = w.flight_lo + std::abs(in.next());
            if (data[0] / 15 % 2 == 1) { // search.min_separation and its horizon, raw
                w.min_separation = in.next();
                w.separation_revs = in.next();
            }
            // keep each input fast: windows of at most two periods
            const double T = period(p.omega);
            if (!(w.te_hi - w.te_lo <= 2 * T) || !(w.flight_hi - w.flight_lo <= 2 * T)) return 0;
            const OptimizeResult r = optimize(p, static_cast<Objective>(data[0] / 5 % 3), w);
            for (const auto& o : r.optima) {
                check_exchange(o.exchange);
                require(std::isfinite(o.value));
            }
            break;
        }
        case 4: {
            const ErrorBudget b = error_budget(p, t_e, t_m, std::abs(in.next()));
            require(b.timing.sensitivity.allFinite() && std::isfinite(b.timing.max_late) &&
                    std::isfinite(b.timing.max_early) && std::isfinite(b.velocity.worst_direction_bound) &&
                    std::isfinite(b.offcenter.max_drift_per_rev));
            break;
        }
        }
    } catch (const std::invalid_argument&) {
    }
    return 0;
}
