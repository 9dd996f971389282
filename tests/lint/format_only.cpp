// A rendering unit that only formats (lint.renderer_accepts_formatting): check_renderer.py must
// pass on it. It uses what a renderer may: the closed-form shape and period, the frame
// conversions, status names, nlohmann::json and the standard library.
#include "massx/cw.hpp"
#include "massx/exchange.hpp"
#include "massx/frames.hpp"
#include "massx/throw.hpp"

#include <nlohmann/json.hpp>

#include <sstream>
#include <string>

namespace massx::lint {

std::string render_only(const ExchangeResult& r, double omega, Frame f) {
    const Shape s = shape(r.relative);
    const Vec3 dv = from_paper(r.thrown.dv, f);
    nlohmann::ordered_json j{{"t_e", r.t_e}, {"t_m", r.t_m}, {"period", period(omega)},
                             {"status", std::string(to_string(r.thrown.status))},
                             {"dv", {dv[0], dv[1], dv[2]}}, {"A", s.A}, {"B", s.B}};
    std::ostringstream text;
    text << "throw at " << r.t_e << " s: " << explain(r.thrown.status) << "\n" << j.dump(2) << "\n";
    return text.str();
}

} // namespace massx::lint
