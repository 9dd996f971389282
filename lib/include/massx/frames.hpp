#pragma once
/// Named orbital frames for input and output. Internally massx works in the paper's frame only.
///
/// All three are right-handed and centred on the reference point O; they differ by a fixed
/// rotation, so velocities transform like positions.
///   paper: x along-track, y orbit normal (angular momentum), z radial (away from Earth)
///   rsw  : x radial (away from Earth), y along-track, z orbit normal (RSW / QSW / Hill)
///   lvlh : x along-track, y = −orbit normal, z towards Earth (CCSDS LVLH)

#include "massx/cw.hpp"

#include <array>
#include <optional>
#include <span>
#include <string_view>

namespace massx {

enum class Frame { paper, rsw, lvlh };

/// The frame's name as written in scenario files: "paper", "rsw", "lvlh".
[[nodiscard]] std::string_view frame_name(Frame f);

/// Parses a frame name; "qsw" is accepted as an alias of "rsw". Empty when unknown.
[[nodiscard]] std::optional<Frame> parse_frame(std::string_view name);

/// Every accepted frame name, for messages and suggestions.
[[nodiscard]] std::span<const std::string_view> frame_names();

/// What each axis of the frame points along, x, y, z: e.g. rsw {"radial", "along-track",
/// "orbit normal"}; lvlh's y and z are "-orbit normal" and "-radial" (towards Earth).
[[nodiscard]] std::array<std::string_view, 3> axis_directions(Frame f);

/// Rotation R with v_paper = R · v_frame.
[[nodiscard]] Mat3 frame_to_paper(Frame f);

[[nodiscard]] Vec3 to_paper(const Vec3& v, Frame from);
[[nodiscard]] Vec3 from_paper(const Vec3& v, Frame to);
[[nodiscard]] State to_paper(const State& s, Frame from);
[[nodiscard]] State from_paper(const State& s, Frame to);

} // namespace massx
