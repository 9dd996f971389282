#pragma once
/// CCSDS Orbit Ephemeris Message 2.0 (CCSDS 502.0-B-2), KVN form, and the UTC times it needs.

#include "massx/truth.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace massx {

/// Seconds since 2000-01-01T00:00:00 UTC of an ISO-8601 time "YYYY-MM-DDTHH:MM:SS[.fff][Z]"
/// (UTC; no leap seconds are counted, as OEM UTC epochs are civil times). Throws InputError
/// naming `what` for text that does not parse or a field out of range.
[[nodiscard]] double parse_utc(std::string_view text, const std::string& what);

/// The ISO-8601 text of seconds since 2000-01-01T00:00:00 UTC, to the millisecond... microsecond.
[[nodiscard]] std::string format_utc(double seconds_since_2000);

/// One segment per body of `samples` (grouped by body, time-ordered), and a new one of the same
/// body where two of its samples share an epoch (to 1 µs: an impulse, the state before it ending
/// one segment and the state after it starting the next, so that no reader interpolates across
/// it; Orekit's EphemerisFile splits segments at manoeuvres for the same reason), REF_FRAME EME2000,
/// CENTER_NAME EARTH, TIME_SYSTEM UTC, km and km/s. `utc0` is the UTC of massx time `epoch`;
/// CREATION_DATE is that epoch too, so that the same input gives the same file.
[[nodiscard]] std::string render_oem(const std::string& scenario_name,
                                     const std::vector<TruthSample>& samples, double epoch,
                                     double utc0);

} // namespace massx
