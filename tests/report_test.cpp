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
    ExchangeReport rep = exchange_report(sc, r);
    rep.warnings.clear();
    nlohmann::ordered_json j;
    EXPECT_TRUE(render_exchange(sc, rep, Format::json, &j).empty());
    ASSERT_TRUE(j.contains("warnings"));
    EXPECT_TRUE(j["warnings"].is_array() && j["warnings"].empty());
    // the text form of the same report parses to the same numbers, bit for bit
    const auto back = nlohmann::json::parse(render_exchange(sc, rep, Format::json));
    EXPECT_EQ(back["throw"]["dv"][0].get<double>(), r.thrown.dv[0]);
    EXPECT_EQ(back["after"]["relative"]["C"][1].get<double>(), r.relative[1]);
    const Warning w{"throw_speed", 2.0, 1.0, "fast"};
    rep.warnings = {w};
    (void)render_exchange(sc, rep, Format::json, &j);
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
    const DriftStopReport r = drift_stop_report(sc, 0.0, q, false);
    nlohmann::ordered_json j;
    (void)render_drift_stop(sc, r, Format::json, &j);
    EXPECT_EQ(j["window"]["flight_time"], nlohmann::json::array({300.0, 15000.0}));
    EXPECT_EQ(j["requested"], 4);
    EXPECT_EQ(j["found"], 2);
    const std::string text = render_drift_stop(sc, r, Format::text);
    EXPECT_NE(text.find("found 2 of the 4 roots requested"), std::string::npos) << text;
    EXPECT_THROW((void)drift_stop_request(sc, 1, 100.0), std::invalid_argument); // ends before lo = 300
    EXPECT_THROW((void)drift_stop_request(sc, 1, std::nan("")), std::invalid_argument);
}

TEST(report, text_has_no_negative_zero) {
    // the relative C1 after a drift stop is 0 to roundoff, of either sign
    const Scenario sc = paper21_scenario();
    const DriftStopRequest q = drift_stop_request(sc, 2, std::nullopt);
    const DriftStopReport r = drift_stop_report(sc, 0.0, q, false);
    const std::string text = render_drift_stop(sc, r, Format::text);
    EXPECT_EQ(text.find("-0.0000 "), std::string::npos) << text;
    EXPECT_EQ(text.find("[-0.0000,"), std::string::npos) << text;
}

TEST(report, renderers_show_the_reports_numbers_and_compute_none_of_their_own) {
    const Scenario sc = paper21_scenario();
    ExchangeReport rep = exchange_report(sc, exchange(sc.problem, 0.0, 8070.2));
    ASSERT_TRUE(rep.safety);
    EXPECT_EQ(rep.safety->min_distance.distance,
              scenario_safety(sc, rep.exchange, default_safety_revs).min_distance.distance);
    // a renderer that ran the safety scan again would print the true distance, not this one
    rep.safety->min_distance.distance = 12345.5;
    nlohmann::ordered_json j;
    (void)render_exchange(sc, rep, Format::json, &j);
    EXPECT_EQ(j["safety"]["min_distance"]["distance"], 12345.5);
    EXPECT_NE(render_exchange(sc, rep, Format::csv).find(",12345.5,"), std::string::npos);
    EXPECT_NE(render_exchange(sc, rep, Format::text).find("closest thrower-catcher   12345.500 m"),
              std::string::npos);
    // one safety per drift-stop root, each the root's own
    DriftStopReport ds = drift_stop_report(sc, 0.0, drift_stop_request(sc, 2, std::nullopt), false);
    ASSERT_EQ(ds.safety.size(), ds.result.solutions.size());
    ASSERT_EQ(ds.safety.size(), 2u);
    EXPECT_EQ(ds.safety[1].min_distance.t,
              scenario_safety(sc, ds.result.solutions[1], default_safety_revs).min_distance.t);
    ds.safety[1].min_distance.distance = 777.25;
    (void)render_drift_stop(sc, ds, Format::json, &j);
    EXPECT_EQ(j["solutions"][1]["safety"]["min_distance"]["distance"], 777.25);
    EXPECT_NE(j["solutions"][0]["safety"]["min_distance"]["distance"], 777.25);
}

TEST(report, a_campaign_retargeted_in_truth_is_held_to_the_limits_of_check_exchange) {
    ExchangeProblem p;
    p.epoch = 100.0;
    CampaignLimits lim;
    lim.min_gap = 200.0;
    lim.flight_lo = 100.0;
    lim.flight_hi = 1000.0;
    lim.horizon = 10000.0;
    lim.max_throw_speed = 1.0;
    auto step = [](double t_e, double t_m, double speed) {
        TruthCampaignStep s;
        s.t_e = t_e;
        s.t_m = t_m;
        s.dv = Vec3(speed, 0.0, 0.0);
        return s;
    };
    auto reason = [&](std::vector<TruthCampaignStep> steps) {
        TruthCampaign tc;
        tc.steps = std::move(steps);
        check_truth_limits(tc, p, lim);
        EXPECT_EQ(tc.ok, tc.reason.empty());
        return tc.reason;
    };
    // within the slack of campaign_time_slack and 1e-9 relative on the speed
    EXPECT_EQ(reason({step(100.0, 600.0, 0.5), step(800.0, 1800.0 + 5e-7, 1.0 + 5e-10)}), "");
    EXPECT_EQ(reason({step(100.0, 600.0, 0.5), step(800.0, 1800.01, 0.5)}),
              "exchange 2 retargeted in truth breaks a limit: its flight time 1000.010 s leaves [100, 1000] s");
    EXPECT_EQ(reason({step(100.0, 600.0, 1.0 + 1e-8)}),
              "exchange 1 retargeted in truth breaks a limit: its throw speed 1.000000 m/s exceeds "
              "max_throw_speed = 1 m/s");
    EXPECT_EQ(reason({step(9500.0, 10200.0, 0.5)}),
              "exchange 1 retargeted in truth breaks a limit: its catch at 10200.000 s is beyond the horizon");
    EXPECT_EQ(reason({step(100.0, 600.0, 0.5), step(700.0, 1200.0, 0.5)}),
              "exchange 2 retargeted in truth breaks a limit: its throw at 700.000 s is less than min_gap = "
              "200 s after the previous catch");
    // the first exchange that breaks one is named; the speed before the flight time
    EXPECT_EQ(reason({step(100.0, 1200.0, 2.0), step(1500.0, 1550.0, 0.5)}),
              "exchange 1 retargeted in truth breaks a limit: its throw speed 2.000000 m/s exceeds "
              "max_throw_speed = 1 m/s");
    // the same check as check_campaign's on a CW flight
    const CampaignCheck c = check_exchange(p.epoch, lim, 600.0, 700.0, 1200.0, 0.5);
    EXPECT_EQ(c.gap_short, 100.0);
    EXPECT_EQ(c.flight_out, 0.0);
    EXPECT_EQ(c.speed_excess, 0.0);
}

TEST(report, text_reports_print_no_negative_zero) {
    // what prints as zero has no sign; in a table the sign's column becomes a space
    EXPECT_EQ(without_negative_zeros("x  -0.000000  y"), "x   0.000000  y");
    EXPECT_EQ(without_negative_zeros("(-0.0000, 1.0)"), "(0.0000, 1.0)");
    EXPECT_EQ(without_negative_zeros("= -0.0 m"), "=  0.0 m");
    // numbers that are not zero, or not alone, keep their sign
    for (const char* kept : {"-0.5", "-0.000012", "-0.000e-05", "3-0.00", "-0.", "-10.000", "1e-0.5"})
        EXPECT_EQ(without_negative_zeros(kept), kept) << kept;
    // through a subcommand's text: the propagated table of a keep's thrower has such cells
    const Scenario sc = paper21_scenario();
    const std::string t = without_negative_zeros(render_propagate(sc, "thrower", Constants::Zero(),
                                                                  {{0.0, State::Constant(-0.0)}}, Format::text));
    EXPECT_EQ(t.find("-0.0"), std::string::npos) << t;
}
