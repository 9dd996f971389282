#pragma once
// The helpers every renderer shares (report.cpp, render_truth.cpp, render_campaign.cpp): JSON
// vectors, constants, orbits and warnings, and fixed-point text. Formatting only.

#include "massx/cw.hpp"
#include "massx/frames.hpp"
#include "massx/validity.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace massx::render {

using json = nlohmann::ordered_json;

inline json vec(const Vec3& v) { return json::array({v[0], v[1], v[2]}); }

/// C1..C6 as a JSON array.
inline json consts(const Constants& c) {
    json a = json::array();
    for (int i = 0; i < 6; ++i) a.push_back(c[i]);
    return a;
}

/// {"C", "A", "B", "drift_per_rev"} of relative constants (the campaign's orbits).
inline json orbit_summary_json(const Constants& c) {
    const Shape s = shape(c);
    return {{"C", consts(c)}, {"A", s.A}, {"B", s.B}, {"drift_per_rev", s.drift_per_rev}};
}

/// The "warnings" array of every JSON report.
inline json warnings_json(const std::vector<Warning>& ws) {
    json a = json::array();
    for (const Warning& w : ws)
        a.push_back({{"quantity", w.quantity}, {"value", w.value}, {"threshold", w.threshold},
                     {"message", w.message}});
    return a;
}

/// Indented JSON with a final newline.
inline std::string dump(const json& j) { return j.dump(2) + "\n"; }

/// A JSON report: into *out when the caller wants the object, else as text.
inline std::string finish(json j, json* out) {
    if (out) {
        *out = std::move(j);
        return {};
    }
    return dump(j);
}

/// Fixed-point text without "-0": a value that rounds to zero prints unsigned.
inline std::string fixed(double x, int prec) {
    std::string t = fmt::format("{:.{}f}", x, prec);
    if (t[0] == '-' && t.find_first_not_of("-0.") == std::string::npos) return t.substr(1);
    return t;
}

/// "(x, y, z)" in fixed point.
inline std::string v3(const Vec3& v, int prec = 6) {
    return fmt::format("({}, {}, {})", fixed(v[0], prec), fixed(v[1], prec), fixed(v[2], prec));
}

/// The satellites of a campaign by number (campaign.hpp): 0 the problem's thrower.
inline const char* satellite(int i) { return i == 0 ? "thrower" : "catcher"; }

} // namespace massx::render
