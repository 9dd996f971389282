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

TEST(scenario, catch_before_throw_is_refused_where_both_times_are_used) {
    // solve-drift-stop takes only t_e: the file loads, and t_m is refused when it is used
    for (const char* times : {R"({"t_e": 5, "t_m": 5})", R"({"t_e": 5, "t_m": 2})"}) {
        const Scenario s = parse_scenario(base(std::string(R"(, "throw": )") + times), "s.json");
        EXPECT_EQ(resolve_throw_time(s, std::nullopt), 5.0);
        try {
            (void)resolve_throw_times(s, std::nullopt, std::nullopt);
            ADD_FAILURE() << "t_m <= t_e accepted: " << times;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(
                          "s.json: /throw/t_m: the catch must come after the throw: t_m = "),
                      std::string::npos)
                << e.what();
        }
    }
}

TEST(scenario, problem_limits_are_named_by_json_path) {
    // the limits are the library's (validate_fields); the reader names the field by its path
    EXPECT_NE(error_of(base(R"(, "catcher": {"mass": 0})"))
                  .find("s.json: /catcher/mass: must be positive, got 0"),
              std::string::npos);
    EXPECT_NE(error_of(base(R"(, "epoch": 2e12)"))
                  .find("s.json: /epoch: 2000000000000 s is beyond 1000000000000 s"),
              std::string::npos);
    EXPECT_NE(error_of(base(R"(, "catcher": {"mass": 1e20})"))
                  .find("s.json: /catcher/mass: 1e+20 kg is more than 1e+15 times "
                        "the smallest mass (1 kg)"),
              std::string::npos);
    // an orbit of 15.5 rad/s: outside the limits, and most likely revolutions per day
    const std::string fast = R"({"name": "t", "orbit": {"mean_motion": 15.5},
        "thrower": {"mass": 20, "position": [1, 2, 3], "velocity": [0.1, 0.2, 0.3]},
        "payload": {"mass": 1}})";
    EXPECT_NE(error_of(fast).find("s.json: /orbit/mean_motion: mean motion 15.5 1/s is outside "
                                  "[1e-09, 1] 1/s; 15.5 looks like revolutions per day"),
              std::string::npos)
        << error_of(fast);
    const std::string slow = R"({"name": "t", "orbit": {"radius": 1e300}, "thrower": {"mass": 20,
        "position": [1, 2, 3], "velocity": [0.1, 0.2, 0.3]}, "payload": {"mass": 1}})";
    EXPECT_NE(error_of(slow).find("s.json: /orbit/radius: mean motion 0 1/s is outside"),
              std::string::npos)
        << error_of(slow);
}

TEST(scenario, a_state_component_is_named_in_the_scenario_frame) {
    // rsw (radial, along, normal): normal is paper y, along is paper x
    const std::string far = R"({"name": "t", "frame": "rsw", "orbit": {"mean_motion": 0.0011},
        "thrower": {"mass": 20, "position": [1, 2, -3e8], "velocity": [0.1, -2e4, 0.3]},
        "payload": {"mass": 1}})";
    EXPECT_NE(error_of(far).find("s.json: /thrower/position/2: 300000000 m in magnitude is beyond "
                                 "100000000 m"),
              std::string::npos)
        << error_of(far);
    const std::string fast = R"({"name": "t", "frame": "lvlh", "orbit": {"mean_motion": 0.0011},
        "thrower": {"mass": 20, "position": [1, 2, 3], "velocity": [0.1, 0.2, 0.3]},
        "catcher": {"velocity": [0, 0, -2e4]}, "payload": {"mass": 1}})";
    EXPECT_NE(error_of(fast).find("s.json: /catcher/velocity/2: 20000 m/s in magnitude is beyond "
                                  "10000 m/s"),
              std::string::npos)
        << error_of(fast);
}

TEST(scenario, problem_error_names_the_field) {
    ExchangeProblem p = parse_scenario(base(), "s.json").problem;
    auto field_of = [](const ExchangeProblem& q) -> std::string {
        try {
            validate(q);
        } catch (const ProblemError& e) {
            const std::string what = e.what();
            // what() is "exchange: FIELD[i]: DETAIL"
            EXPECT_EQ(what.substr(what.size() - std::string(e.detail()).size()), e.detail());
            std::string id(field_name(e.field()));
            if (e.component() >= 0) id += "[" + std::to_string(e.component()) + "]";
            EXPECT_EQ(what.rfind("exchange: " + id + ": ", 0), 0u) << what;
            return id;
        }
        return "";
    };
    EXPECT_EQ(field_of(p), "");
    ExchangeProblem q = p;
    q.omega = 2.0;
    EXPECT_EQ(field_of(q), "omega");
    q = p;
    q.epoch = std::nan("");
    EXPECT_EQ(field_of(q), "epoch");
    q = p;
    q.payload_mass = -1.0;
    EXPECT_EQ(field_of(q), "payload.mass");
    q = p;
    q.thrower.mass = INFINITY;
    EXPECT_EQ(field_of(q), "thrower.mass");
    q = p;
    q.catcher.state[4] = 1e5;
    EXPECT_EQ(field_of(q), "catcher.state[4]");
    q = p;
    q.thrower.state[0] = std::nan("");
    EXPECT_EQ(field_of(q), "thrower.state[0]");
    q = p;
    q.catcher.state = q.thrower.state; // a relation, not a limit: validate only
    EXPECT_EQ(field_of(q), "catcher.state");
    EXPECT_NO_THROW(validate_fields(q));
}

// Issue 24: gravity, precision, the campaign's goal and model are parsed once, into enums; their
// names render as the scenario wrote them.
TEST(scenario, enums_are_parsed_once) {
    const Scenario d = parse_scenario(base(), "s.json");
    EXPECT_EQ(d.truth.gravity, Gravity::j2);
    EXPECT_EQ(d.truth.precision, Precision::double_precision);
    const Scenario s = parse_scenario(
        base(R"(, "truth": {"gravity": "two-body", "precision": "extended", "rtol": 1e-16})"), "s.json");
    EXPECT_EQ(s.truth.gravity, Gravity::two_body);
    EXPECT_EQ(s.truth.precision, Precision::extended);
    EXPECT_EQ(s.truth.rtol, 1e-16); // below double's floor: read after the precision
    const std::string orbit = R"("orbit": {"mean_motion": 0.0011})";
    const std::string tilted = R"("orbit": {"mean_motion": 0.0011, "inclination_deg": 51.6})";
    std::string t = base(R"(, "campaign": {"target": {"A": 10, "B": 0}})");
    const Scenario r = parse_scenario(t, "s.json");
    ASSERT_TRUE(r.campaign.has_value());
    EXPECT_EQ(r.campaign->goal, CampaignGoal::reshape);
    EXPECT_EQ(r.campaign->model, CampaignModel::cw);
    t = base(R"(, "campaign": {"model": "truth", "target": {"A": 10, "B": 0}})");
    t.replace(t.find(orbit), orbit.size(), tilted);
    EXPECT_EQ(parse_scenario(t, "s.json").campaign->model, CampaignModel::truth);
    t = base(R"(, "campaign": {"goal": "keep", "box": {"along_track": 100, "cross_track": 100, "radial": 100},
              "duration": 86400})");
    t.replace(t.find(orbit), orbit.size(), tilted);
    const Scenario k = parse_scenario(t, "s.json");
    EXPECT_EQ(k.campaign->goal, CampaignGoal::keep);
    EXPECT_EQ(k.campaign->model, CampaignModel::truth);
    // the names, as the scenario format (scenario.hpp) and the reports spell them
    EXPECT_EQ(to_string(Gravity::two_body), "two-body");
    EXPECT_EQ(to_string(Gravity::j2), "j2");
    EXPECT_EQ(to_string(Precision::double_precision), "double");
    EXPECT_EQ(to_string(Precision::extended), "extended");
    EXPECT_EQ(to_string(CampaignGoal::reshape), "reshape");
    EXPECT_EQ(to_string(CampaignGoal::keep), "keep");
    EXPECT_EQ(to_string(CampaignModel::cw), "cw");
    EXPECT_EQ(to_string(CampaignModel::truth), "truth");
    EXPECT_EQ(to_string(RetargetStatus::ok), "ok");
    EXPECT_EQ(to_string(RetargetStatus::no_convergence_hit), "no_convergence_hit");
    EXPECT_EQ(to_string(RetargetStatus::no_convergence_drift), "no_convergence_drift");
    EXPECT_EQ(parse_gravity("two-body"), Gravity::two_body);
    EXPECT_EQ(parse_gravity("j2"), Gravity::j2);
    EXPECT_FALSE(parse_gravity("J2").has_value());
    EXPECT_FALSE(parse_gravity("").has_value());
    EXPECT_EQ(parse_precision("extended"), Precision::extended);
    EXPECT_FALSE(parse_precision("quad").has_value());
    // a model other than truth for a keep: the message quotes it as written
    t = base(R"(, "campaign": {"goal": "keep", "model": "cw", "box": {"along_track": 100, "cross_track": 100,
              "radial": 100}, "duration": 86400})");
    t.replace(t.find(orbit), orbit.size(), tilted);
    EXPECT_NE(error_of(t).find("/campaign/model: model \"cw\" for keep"), std::string::npos) << error_of(t);
}
