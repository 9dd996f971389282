#include "massx/oem.hpp"

#include "massx/errors.hpp"
#include "massx/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace massx {

namespace {

/// Days from 1970-01-01 of a civil date (H. Hinnant's days_from_civil).
long days_from_civil(long y, unsigned m, unsigned d) {
    y -= m <= 2;
    const long era = (y >= 0 ? y : y - 399) / 400;
    const auto yoe = static_cast<unsigned>(y - era * 400);
    const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
    const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    return era * 146097 + static_cast<long>(doe) - 719468;
}

void civil_from_days(long z, long& y, unsigned& m, unsigned& d) {
    z += 719468;
    const long era = (z >= 0 ? z : z - 146096) / 146097;
    const auto doe = static_cast<unsigned>(z - era * 146097);
    const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    y = static_cast<long>(yoe) + era * 400;
    const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    const unsigned mp = (5 * doy + 2) / 153;
    d = doy - (153 * mp + 2) / 5 + 1;
    m = mp < 10 ? mp + 3 : mp - 9;
    y += m <= 2;
}

const long days_1970_to_2000 = days_from_civil(2000, 1, 1);

} // namespace

double parse_utc(std::string_view text, const std::string& what) {
    const std::string s(text);
    int y = 0, mo = 0, d = 0, h = 0, mi = 0, n = 0;
    double sec = 0.0;
    const bool shape = std::sscanf(s.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%n", &y, &mo, &d, &h, &mi, &sec, &n) == 6;
    const std::string rest = shape ? s.substr(static_cast<std::size_t>(n)) : s;
    auto leap = [](int yy) { return (yy % 4 == 0 && yy % 100 != 0) || yy % 400 == 0; };
    static constexpr int mdays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    if (!shape || !(rest.empty() || rest == "Z") || s.size() < 19 || s[4] != '-' || s[7] != '-' ||
        s[10] != 'T' || y < 1900 || y > 2200 || mo < 1 || mo > 12 || d < 1 ||
        d > mdays[mo - 1] + (mo == 2 && leap(y) ? 1 : 0) || h > 23 || h < 0 || mi < 0 || mi > 59 ||
        !(sec >= 0.0 && sec < 60.0))
        throw InputError(fmt::format("{}: \"{}\" is not an ISO-8601 UTC time YYYY-MM-DDTHH:MM:SS[.fff][Z] "
                                     "(years 1900-2200)", what, s));
    const long days = days_from_civil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d)) - days_1970_to_2000;
    return static_cast<double>(days) * 86400.0 + h * 3600.0 + mi * 60.0 + sec;
}

std::string format_utc(double seconds_since_2000) {
    const double t = seconds_since_2000;
    // microseconds, rounded once, so that 59.9999996 s does not print as 60
    const auto us = static_cast<long long>(std::llround(t * 1e6));
    long long days = us / 86400000000LL;
    long long rem = us % 86400000000LL;
    if (rem < 0) {
        rem += 86400000000LL;
        --days;
    }
    long y = 0;
    unsigned m = 0, d = 0;
    civil_from_days(static_cast<long>(days) + days_1970_to_2000, y, m, d);
    const long long h = rem / 3600000000LL, mi = rem / 60000000LL % 60, s = rem / 1000000 % 60,
                    frac = rem % 1000000;
    return fmt::format("{:04d}-{:02d}-{:02d}T{:02d}:{:02d}:{:02d}.{:06d}", y, m, d, h, mi, s, frac);
}

namespace {

/// The OEM text of `samples` (one body or several), CCSDS_OEM_VERS `version`.
std::string render(const std::string& version, const std::string& scenario_name,
                   const std::vector<TruthSample>& samples, double epoch, double utc0, double created) {
    const bool v1 = version == "1.0";
    std::string out = fmt::format("CCSDS_OEM_VERS = {}\nCREATION_DATE = {}\nORIGINATOR = massx\n", version,
                                  format_utc(created));
    std::size_t i = 0;
    while (i < samples.size()) {
        // one segment per body, split at an impulse: two samples of one epoch (before, after)
        std::size_t j = i + 1;
        while (j < samples.size() && std::strcmp(samples[j].body, samples[i].body) == 0 &&
               !(samples[j].t - samples[j - 1].t < 1e-6))
            ++j;
        // GMAT's reader requires INTERPOLATION (LAGRANGE) and a degree in 0..9; its CENTER_NAME is
        // GMAT's body name, as its own 1.0 writer writes it and its OEM propagator compares it
        const std::string interpolation =
            v1 ? fmt::format("INTERPOLATION = LAGRANGE\nINTERPOLATION_DEGREE = {}\n", std::min<std::size_t>(7, j - i - 1))
               : std::string();
        out += fmt::format("\nMETA_START\nOBJECT_NAME = {}\nOBJECT_ID = {}-{}\nCENTER_NAME = {}\n"
                           "REF_FRAME = EME2000\nTIME_SYSTEM = UTC\nSTART_TIME = {}\nSTOP_TIME = {}\n{}"
                           "META_STOP\n\n",
                           samples[i].body, scenario_name, samples[i].body, v1 ? "Earth" : "EARTH",
                           format_utc(utc0 + samples[i].t - epoch), format_utc(utc0 + samples[j - 1].t - epoch),
                           interpolation);
        for (std::size_t k = i; k < j; ++k) {
            const Inertial& x = samples[k].state;
            out += fmt::format("{} {:.9f} {:.9f} {:.9f} {:.12f} {:.12f} {:.12f}\n",
                               format_utc(utc0 + samples[k].t - epoch), x[0] / 1e3, x[1] / 1e3,
                               x[2] / 1e3, x[3] / 1e3, x[4] / 1e3, x[5] / 1e3);
        }
        i = j;
    }
    return out;
}

} // namespace

std::string render_oem(const std::string& scenario_name, const std::vector<TruthSample>& samples, double epoch,
                       double utc0, double created) {
    return render("2.0", scenario_name, samples, epoch, utc0, created);
}

double oem_creation_time() {
    static constexpr double unix_2000 = 946684800.0; // 2000-01-01T00:00:00 UTC in Unix seconds
    if (const char* env = std::getenv("SOURCE_DATE_EPOCH"); env != nullptr) {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(env, &end, 10);
        if (*env == '\0' || *end != '\0' || errno != 0 || v < 0 || v > 7258118400LL)
            throw InputError(fmt::format("SOURCE_DATE_EPOCH: \"{}\" is not an integer number of seconds since "
                                         "1970-01-01T00:00:00 UTC (0 to 7258118400, year 2200)", env));
        return static_cast<double>(v) - unix_2000;
    }
    return static_cast<double>(std::time(nullptr)) - unix_2000;
}

std::string oem_body_path(const std::string& path, const std::string& body) {
    const std::size_t slash = path.find_last_of('/');
    const std::size_t dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash) ||
        dot == (slash == std::string::npos ? 0 : slash + 1))
        return path + "-" + body;
    return path.substr(0, dot) + "-" + body + path.substr(dot);
}

void check_oem_version(const std::string& version) {
    for (const char* v : oem_versions)
        if (version == v) return;
    throw InputError(fmt::format("--oem-version: \"{}\" is not an OEM version massx writes (1.0 or 2.0)", version));
}

void check_oem_writable(const std::string& path, const std::string& version) {
    check_oem_version(version);
    if (version == "2.0") {
        check_writable(path);
        return;
    }
    for (const char* b : {"thrower", "catcher", "payload"}) check_writable(oem_body_path(path, b));
}

std::vector<OemFile> render_oem_files(const std::string& path, const std::string& version,
                                      const std::string& scenario_name, const std::vector<TruthSample>& samples,
                                      double epoch, double utc0, double created) {
    if (version == "2.0") return {{path, render("2.0", scenario_name, samples, epoch, utc0, created)}};
    if (version != "1.0")
        throw std::invalid_argument("render_oem_files: version \"" + version + "\" is neither 1.0 nor 2.0");
    std::vector<OemFile> files;
    std::vector<std::string> bodies;
    for (const TruthSample& s : samples)
        if (std::find(bodies.begin(), bodies.end(), s.body) == bodies.end()) bodies.emplace_back(s.body);
    for (const std::string& b : bodies) {
        std::vector<TruthSample> mine;
        for (const TruthSample& s : samples)
            if (b == s.body) mine.push_back(s);
        files.push_back({oem_body_path(path, b), render("1.0", scenario_name, mine, epoch, utc0, created)});
    }
    return files;
}

} // namespace massx
