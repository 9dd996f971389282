#pragma once
/// CCSDS Orbit Ephemeris Message 2.0 (CCSDS 502.0-B-2) or 1.0 (502.0-B-1, as GMAT reads it), KVN
/// form, and the UTC times it needs.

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
/// `created` is CREATION_DATE (seconds since 2000 UTC, oem_creation_time()).
[[nodiscard]] std::string render_oem(const std::string& scenario_name,
                                     const std::vector<TruthSample>& samples, double epoch,
                                     double utc0, double created);

/// The time of writing for CREATION_DATE, seconds since 2000-01-01T00:00:00 UTC: the environment's
/// SOURCE_DATE_EPOCH (integer seconds since 1970, reproducible-builds.org) when set, so that the
/// same input gives the same file, else the clock. Throws InputError for a SOURCE_DATE_EPOCH that
/// is not such an integer.
[[nodiscard]] double oem_creation_time();

/// The OEM versions --oem-version takes.
inline constexpr const char* oem_versions[] = {"1.0", "2.0"};

/// Throws InputError naming --oem-version unless `version` is one of oem_versions.
void check_oem_version(const std::string& version);

/// check_writable (report.hpp) on each file --oem `path` --oem-version `version` writes, for the
/// bodies thrower, catcher and payload.
void check_oem_writable(const std::string& path, const std::string& version);

/// One file of an OEM: its path and its text.
struct OemFile {
    std::string path;
    std::string text;
};

/// The files of `--oem path --oem-version version`. "2.0": one file at `path` (render_oem). "1.0"
/// (CCSDS 502.0-B-1, to the rules of GMAT's CCSDSOEMReader, tests/oem_gmat_rules.py): GMAT picks a
/// segment by epoch alone, never by OBJECT_NAME, so one file per body, named `path` with "-BODY"
/// inserted before its extension (flight.oem: flight-thrower.oem, flight-catcher.oem, ...; no
/// extension: the suffix), in the order the bodies come; each segment also has INTERPOLATION =
/// LAGRANGE and INTERPOLATION_DEGREE = min(7, points - 1), which GMAT's reader requires.
/// Throws std::invalid_argument for another version (the command line checks it first).
[[nodiscard]] std::vector<OemFile> render_oem_files(const std::string& path, const std::string& version,
                                                    const std::string& scenario_name,
                                                    const std::vector<TruthSample>& samples,
                                                    double epoch, double utc0, double created);

/// The path of `body`'s file of a 1.0 OEM written to `path` (render_oem_files).
[[nodiscard]] std::string oem_body_path(const std::string& path, const std::string& body);

} // namespace massx
