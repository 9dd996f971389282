// libFuzzer harness: the scenario parser and validation. Bad input must end in InputError; any
// other exception, a crash, a sanitizer report or a hang is a finding.
#include "massx/scenario.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    try {
        const massx::Scenario s = massx::parse_scenario(text, "fuzz");
        // an accepted scenario is finite everywhere
        if (!s.problem.thrower.state.allFinite() || !s.problem.catcher.state.allFinite() ||
            !std::isfinite(s.problem.omega) || !std::isfinite(s.problem.epoch))
            std::abort();
        // and its truth-model keys are within their documented ranges
        if (s.orientation.inclination_deg &&
            !(*s.orientation.inclination_deg >= 0.0 && *s.orientation.inclination_deg <= 180.0))
            std::abort();
        const bool extended = s.truth.precision == massx::Precision::extended;
        const double rtol_lo = extended ? massx::min_rtol_extended : massx::min_rtol_double;
        if (!(s.truth.rtol >= rtol_lo && s.truth.rtol <= 1e-6) || s.truth.revs < 1 ||
            !std::isfinite(s.orientation.raan_deg) || !std::isfinite(s.orientation.arg_latitude_deg))
            std::abort();
        // and its campaign block a valid question: limits that validate() accepts (it throws
        // std::invalid_argument, not InputError, which escapes as a finding), a finite target
        if (s.campaign && s.campaign->keep) {
            massx::validate(*s.campaign->keep); // the goal keep: box, duration, limits
        } else if (s.campaign) {
            massx::validate(s.campaign->limits);
            const massx::ReshapeTarget& t = s.campaign->target;
            if (!(t.A >= 0.0 && t.B >= 0.0 && std::isfinite(t.A) && std::isfinite(t.B)) ||
                (t.phi && !std::isfinite(*t.phi)) || (t.psi && !std::isfinite(*t.psi)))
                std::abort();
        }
    } catch (const massx::InputError&) {
    }
    return 0;
}
