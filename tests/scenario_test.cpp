#include "massx/scenario.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

using namespace massx;

namespace {

std::string base(const std::string& extra = "", const std::string& frame = "paper") {
    return R"({"name": "t", "frame": ")" + frame +
           R"(", "orbit": {"mean_motion": 0.0011}, "thrower": {"mass": 20, "position": [1, 2, 3],
              "velocity": [0.1, 0.2, 0.3]}, "payload": {"mass": 1})" + extra + "}";
}

std::string error_of(const std::string& text) {
    try {
        (void)parse_scenario(text, "s.json");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(scenario, defaults) {
    const Scenario s = parse_scenario(base(), "s.json");
    EXPECT_EQ(s.name, "t");
    EXPECT_EQ(s.frame, Frame::paper);
    EXPECT_EQ(s.problem.epoch, 0.0);
    EXPECT_EQ(s.problem.catcher.mass, 20.0);
    EXPECT_EQ(s.problem.catcher.state, State::Zero());
    EXPECT_EQ(s.problem.payload_mass, 1.0);
    EXPECT_FALSE(s.throw_spec.t_m.has_value());
}

TEST(scenario, orbit_from_radius_defaults_to_earth) {
    const std::string t = R"({"name": "t", "orbit": {"radius": 7000000}, "thrower": {"mass": 1,
        "position": [0,0,0], "velocity": [0,0,0]}, "payload": {"mass": 1}})";
    EXPECT_NEAR(parse_scenario(t, "s").problem.omega, std::sqrt(3.986004418e14 / 343e18), 1e-18);
}

TEST(scenario, frames_convert_to_paper) {
    // rsw position (1, 2, 3) = radial 1, along 2, normal 3 → paper (2, 3, 1)
    const Scenario s = parse_scenario(base("", "rsw"), "s.json");
    EXPECT_EQ(Vec3(s.problem.thrower.state.head<3>()), Vec3(2, 3, 1));
    const Scenario l = parse_scenario(base("", "lvlh"), "s.json");
    EXPECT_EQ(Vec3(l.problem.thrower.state.tail<3>()), Vec3(0.1, -0.2, -0.3));
}

TEST(scenario, same_physics_in_two_frames_gives_same_answer) {
    const std::string paper = R"({"name": "p", "frame": "paper", "orbit": {"mean_motion": 0.0011},
      "thrower": {"mass": 20, "position": [242, 67, 140], "velocity": [-0.2244, 0.11, 0.11]},
      "catcher": {"mass": 15, "position": [10, -5, 3], "velocity": [0.01, 0, -0.02]},
      "payload": {"mass": 1}})";
    // the same in RSW: (radial, along, normal) = (z, x, y)
    const std::string rsw = R"({"name": "r", "frame": "rsw", "orbit": {"mean_motion": 0.0011},
      "thrower": {"mass": 20, "position": [140, 242, 67], "velocity": [0.11, -0.2244, 0.11]},
      "catcher": {"mass": 15, "position": [3, 10, -5], "velocity": [-0.02, 0.01, 0]},
      "payload": {"mass": 1}})";
    const auto a = exchange(parse_scenario(paper, "p").problem, 1806, 2424);
    const auto b = exchange(parse_scenario(rsw, "r").problem, 1806, 2424);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_LE((a.thrown.dv - b.thrown.dv).norm(), 1e-13);
    EXPECT_LE((a.relative - b.relative).norm(), 1e-10);
    EXPECT_LE((from_paper(b.thrown.dv, Frame::rsw) -
               Vec3(a.thrown.dv[2], a.thrown.dv[0], a.thrown.dv[1])).norm(), 1e-13);
}

TEST(scenario, errors_name_the_path_and_value) {
    EXPECT_NE(error_of(base(R"(, "catchr": {})")).find("did you mean \"catcher\""), std::string::npos);
    EXPECT_NE(error_of(base(R"(, "catcher": {"mass": -3})")).find("/catcher/mass: must be positive, got -3"),
              std::string::npos);
    EXPECT_NE(error_of(base(R"(, "epoch": "NaN")")).find("/epoch: must be a number"), std::string::npos);
    EXPECT_NE(error_of(base(R"(, "epoch": 1e400)")).find("/epoch"), std::string::npos);
    EXPECT_NE(error_of(base(R"(, "throw": {"t_e": 5, "t_m": 5})")).find("/throw/t_m"), std::string::npos);
    EXPECT_NE(error_of(base(R"(, "search": {"t_e": [3, 3]})")).find("/search/t_e: empty window"),
              std::string::npos);
    EXPECT_NE(error_of(base(R"(, "search": {"flight_time": [0, 1e16]})")).find("periods"),
              std::string::npos);
    EXPECT_NE(error_of(base(R"(, "name": "again")")).find("duplicate key \"name\""), std::string::npos);
    EXPECT_NE(error_of(base("", "lvhl")).find("did you mean \"lvlh\""), std::string::npos);
    EXPECT_NE(error_of("{").find("malformed JSON"), std::string::npos);
    EXPECT_NE(error_of(std::string(100000, '[') + std::string(100000, ']')).find("nesting"),
              std::string::npos);
    EXPECT_NE(error_of(R"({"name": "t", "orbit": {"mean_motion": 0}})").find("/orbit/mean_motion"),
              std::string::npos);
}
