// report.hpp: JSON numbers read back to the same doubles, every JSON report has a warnings
// array, the drift-stop window is echoed with its sources, and text never prints "-0".

#include "massx/report.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

using namespace massx;

namespace {

Scenario paper21_scenario() {
    return parse_scenario(R"({"name": "t", "orbit": {"mean_motion": 0.0011},
        "thrower": {"mass": 20, "position": [242, 67, 62], "velocity": [-0.1254, 0.11, 0.11]},
        "payload": {"mass": 1}, "throw": {"t_e": 0, "t_m": 8070.2}})",
                          "test");
}

} // namespace

TEST(report, json_numbers_round_trip_and_warnings_are_always_there) {
    const Scenario sc = paper21_scenario();
    const ExchangeResult r = exchange(sc.problem, 0.0, 8070.2);
    nlohmann::ordered_json j;
    EXPECT_TRUE(render_exchange(sc, r, {}, Format::json, &j).empty());
    ASSERT_TRUE(j.contains("warnings"));
    EXPECT_TRUE(j["warnings"].is_array() && j["warnings"].empty());
    // the text form of the same report parses to the same numbers, bit for bit
    const auto back = nlohmann::json::parse(render_exchange(sc, r, {}, Format::json));
    EXPECT_EQ(back["throw"]["dv"][0].get<double>(), r.thrown.dv[0]);
    EXPECT_EQ(back["after"]["relative"]["C"][1].get<double>(), r.relative[1]);
    const Warning w{"throw_speed", 2.0, 1.0, "fast"};
    (void)render_exchange(sc, r, {w}, Format::json, &j);
    ASSERT_EQ(j["warnings"].size(), 1u);
    EXPECT_EQ(j["warnings"][0]["quantity"], "throw_speed");
    EXPECT_EQ(j["warnings"][0]["value"], 2.0);
    EXPECT_EQ(warning_lines({w}), "warning: fast\n");
}

TEST(report, drift_stop_echoes_the_window_and_its_sources) {
    Scenario sc = paper21_scenario();
    sc.search.flight_time = Window{300.0, 20000.0};
    const DriftStopRequest q = drift_stop_request(sc, 4, 15000.0);
    EXPECT_EQ(q.options.flight_lo, 300.0);
    EXPECT_EQ(*q.options.flight_hi, 15000.0);
    EXPECT_EQ(q.lo_source, "search.flight_time");
    EXPECT_EQ(q.hi_source, "--window");
    const DriftStopResult r = solve_drift_stop(sc.problem, 0.0, q.options);
    nlohmann::ordered_json j;
    (void)render_drift_stop(sc, r, q, false, {}, Format::json, &j);
    EXPECT_EQ(j["window"]["flight_time"], nlohmann::json::array({300.0, 15000.0}));
    EXPECT_EQ(j["requested"], 4);
    EXPECT_EQ(j["found"], 2);
    const std::string text = render_drift_stop(sc, r, q, false, {}, Format::text);
    EXPECT_NE(text.find("found 2 of the 4 roots requested"), std::string::npos) << text;
    EXPECT_THROW((void)drift_stop_request(sc, 1, 100.0), InputError); // ends before lo = 300
    EXPECT_THROW((void)drift_stop_request(sc, 1, std::nan("")), InputError);
}

TEST(report, text_has_no_negative_zero) {
    // the relative C1 after a drift stop is 0 to roundoff, of either sign
    const Scenario sc = paper21_scenario();
    const DriftStopRequest q = drift_stop_request(sc, 2, std::nullopt);
    const DriftStopResult r = solve_drift_stop(sc.problem, 0.0, q.options);
    const std::string text = render_drift_stop(sc, r, q, false, {}, Format::text);
    EXPECT_EQ(text.find("-0.0000 "), std::string::npos) << text;
    EXPECT_EQ(text.find("[-0.0000,"), std::string::npos) << text;
}
