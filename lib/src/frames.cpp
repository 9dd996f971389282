#include "massx/frames.hpp"

#include <array>

namespace massx {

namespace {
constexpr std::array<std::string_view, 4> names{"paper", "rsw", "qsw", "lvlh"};
}

std::string_view frame_name(Frame f) {
    switch (f) {
    case Frame::paper: return "paper";
    case Frame::rsw: return "rsw";
    case Frame::lvlh: return "lvlh";
    }
    return "paper";
}

std::optional<Frame> parse_frame(std::string_view name) {
    if (name == "paper") return Frame::paper;
    if (name == "rsw" || name == "qsw") return Frame::rsw;
    if (name == "lvlh") return Frame::lvlh;
    return std::nullopt;
}

std::span<const std::string_view> frame_names() { return names; }

std::array<std::string_view, 3> axis_directions(Frame f) {
    switch (f) {
    case Frame::paper: return {"along-track", "orbit normal", "radial"};
    case Frame::rsw: return {"radial", "along-track", "orbit normal"};
    case Frame::lvlh: return {"along-track", "-orbit normal", "-radial"};
    }
    return {"along-track", "orbit normal", "radial"};
}

Mat3 frame_to_paper(Frame f) {
    Mat3 r;
    switch (f) {
    case Frame::paper: r.setIdentity(); break;
    case Frame::rsw: // paper x = rsw y (along-track), paper y = rsw z (normal), paper z = rsw x
        r << 0, 1, 0, //
            0, 0, 1,  //
            1, 0, 0;
        break;
    case Frame::lvlh: // paper x = lvlh x, paper y = −lvlh y, paper z = −lvlh z
        r << 1, 0, 0, //
            0, -1, 0, //
            0, 0, -1;
        break;
    }
    return r;
}

Vec3 to_paper(const Vec3& v, Frame from) { return frame_to_paper(from) * v; }
Vec3 from_paper(const Vec3& v, Frame to) { return frame_to_paper(to).transpose() * v; }

State to_paper(const State& s, Frame from) {
    State out;
    out << to_paper(Vec3(s.head<3>()), from), to_paper(Vec3(s.tail<3>()), from);
    return out;
}

State from_paper(const State& s, Frame to) {
    State out;
    out << from_paper(Vec3(s.head<3>()), to), from_paper(Vec3(s.tail<3>()), to);
    return out;
}

} // namespace massx
