// The command table (commands.hpp): every subcommand is reachable from the command line, the
// sweep and Python's options, by the table alone, and an unknown name is an error everywhere
// (no lookup falls back to another command).
#include "massx/commands.hpp"
#include "massx/sweep.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

namespace {

massx::CommandLine parse(std::vector<std::string> words) {
    words.insert(words.begin(), "massx");
    std::vector<const char*> argv;
    for (const auto& w : words) argv.push_back(w.c_str());
    return massx::parse_command_line(static_cast<int>(argv.size()), argv.data(), 1);
}

/// The words a subcommand needs besides its scenario (optimize's objective).
std::vector<std::string> minimal(const massx::Command& c) {
    if (&c == &massx::optimize_command) return {std::string(c.name), "min-dv"};
    return {std::string(c.name)};
}

} // namespace

TEST(command_table, names_are_unique_and_found_by_the_table_alone) {
    std::set<std::string> seen;
    for (const massx::Command* c : massx::command_table()) {
        ASSERT_NE(c, nullptr);
        EXPECT_TRUE(seen.insert(std::string(c->name)).second) << c->name;
        EXPECT_EQ(massx::find_command(c->name), c);
        ASSERT_NE(c->setup, nullptr);
        ASSERT_NE(c->run, nullptr);
    }
    EXPECT_EQ(seen.size(), 8U);
    EXPECT_EQ(massx::find_command("nosuch"), nullptr);
    EXPECT_EQ(massx::find_command(""), nullptr);
    EXPECT_EQ(massx::find_command("exchang"), nullptr);
}

TEST(command_table, every_command_is_reachable_from_the_command_line) {
    for (const massx::Command* c : massx::command_table()) {
        auto words = minimal(*c);
        words.emplace_back(c->reads_scenario ? "scenario.json" : "grid.json");
        const massx::CommandLine cl = parse(words);
        EXPECT_EQ(cl.exit, -1) << c->name << ": " << cl.err;
        EXPECT_EQ(cl.invocation.command, c);
        ASSERT_TRUE(cl.invocation.args);
        EXPECT_EQ(cl.invocation.args->common.scenario, c->reads_scenario ? "scenario.json" : "");
        const massx::CommandLine help = parse({std::string(c->name), "--help"});
        EXPECT_EQ(help.exit, 0);
        EXPECT_NE(help.out.find(std::string(c->name)), std::string::npos) << help.out;
    }
}

TEST(command_table, every_scenario_command_is_reachable_from_the_sweep) {
    for (const massx::Command* c : massx::command_table()) {
        if (!c->reads_scenario) {
            EXPECT_THROW((void)massx::parse_command_words({std::string(c->name)}, 1), massx::UsageError);
            continue;
        }
        const massx::Invocation i = massx::parse_command_words(minimal(*c), 1);
        EXPECT_EQ(i.command, c);
        EXPECT_FALSE(c->columns.empty()) << c->name << " has no sweep columns";
        const massx::Invocation g = massx::parse_command(minimal(*c), "grid.json");
        EXPECT_EQ(g.command, c);
        EXPECT_TRUE(g.args->common.json) << "a sweep point answers in JSON";
    }
    EXPECT_EQ(massx::command_names().size(), massx::command_table().size() - 1);
}

TEST(command_table, an_unknown_name_is_an_error_everywhere) {
    const massx::CommandLine cl = parse({"exchang", "scenario.json"});
    EXPECT_EQ(cl.exit, 2);
    EXPECT_NE(cl.err.find("unknown subcommand \"exchang\"; did you mean exchange?"), std::string::npos) << cl.err;
    EXPECT_EQ(cl.invocation.command, nullptr);
    EXPECT_EQ(parse({}).exit, 2);
    EXPECT_THROW((void)massx::parse_command_words({"exchang"}, 1), massx::UsageError);
    EXPECT_THROW((void)massx::parse_command_words({}, 1), massx::UsageError);
    EXPECT_THROW((void)massx::parse_command({"exchang"}, "grid.json"), massx::InputError);
    EXPECT_THROW((void)massx::parse_command({"sweep"}, "grid.json"), massx::InputError);
}

TEST(command_table, a_run_refuses_options_of_another_command) {
    const massx::ExchangeOptions o;
    const massx::Scenario sc;
    EXPECT_THROW((void)massx::run_command(massx::truth_command, o, &sc), std::logic_error);
    EXPECT_THROW((void)massx::run_command(massx::exchange_command, o, nullptr), std::logic_error);
}

TEST(command_table, the_checks_refuse_what_the_command_line_refuses) {
    // each value once through the command line and once through check(): the same words
    struct Case {
        std::vector<std::string> words;
        std::string message;
    };
    const std::vector<Case> cases{
        {{"exchange", "--te", "nan"}, "--te: must be a finite number, got nan"},
        {{"solve-drift-stop", "--roots", "0"}, "--roots: Value 0 not in range 1 to 1000"},
        {{"propagate", "--step", "-1"}, "--step: must be a positive finite number, got -1"},
        {{"propagate", "--body", "payload"}, "--body: payload not in {thrower,catcher}"},
        {{"truth", "--gravity", "j3"}, "--gravity: j3 not in {two-body,j2}"},
        {{"error-budget", "--plan", "cheapest"}, "--plan: cheapest not in {drift-stop,closest,min-dv,min-time}"},
        {{"exchange", "--safety-revs", "0"}, "--safety-revs: must be a positive finite number, got 0"}};
    for (const auto& k : cases) {
        try {
            (void)massx::parse_command_words(k.words, 1);
            ADD_FAILURE() << k.words[0] << " accepted";
        } catch (const massx::UsageError& e) {
            EXPECT_EQ(std::string(e.what()), k.message);
        }
    }
    auto refused = [](const auto& o) -> std::string {
        try {
            massx::check(o);
        } catch (const massx::InputError& e) {
            return e.what();
        }
        return "";
    };
    massx::ExchangeOptions ex;
    ex.te = std::nan("");
    EXPECT_EQ(refused(ex), cases[0].message);
    massx::DriftStopCommandOptions ds;
    ds.roots = 0;
    EXPECT_EQ(refused(ds), cases[1].message);
    massx::PropagateOptions pr;
    pr.step = -1.0;
    EXPECT_EQ(refused(pr), cases[2].message);
    pr = {};
    pr.body = "payload";
    EXPECT_EQ(refused(pr), cases[3].message);
    massx::TruthOptions tr;
    tr.gravity = "j3";
    EXPECT_EQ(refused(tr), cases[4].message);
    massx::ErrorBudgetOptions eb;
    eb.plan = "cheapest";
    EXPECT_EQ(refused(eb), cases[5].message);
    ex = {};
    ex.common.safety_revs = 0.0;
    EXPECT_EQ(refused(ex), cases[6].message);
    EXPECT_EQ(refused(massx::ExchangeOptions{}), "");
    EXPECT_EQ(massx::integer_option_message("--roots", -1, "-1"), "Value -1 not in range 1 to 1000");
    EXPECT_EQ(massx::integer_option_message("--roots", 1000, "1000"), "");
}

TEST(command_table, every_sweep_column_points_into_its_commands_report) {
    // the report's JSON is the schema: each column a sweep row takes must be found in the report
    // of some bundled scenario (a campaign's second exchange only where there is one)
    const std::string dir = std::string(MASSX_SOURCE_DIR) + "/configs/";
    const std::vector<std::string> configs{"paper-3.json", "paper-2.1-iss.json", "campaign-reshape.json",
                                           "campaign-reshape-iss.json"};
    for (const massx::Command* c : massx::command_table()) {
        if (!c->reads_scenario) continue;
        auto words = minimal(*c);
        if (c == &massx::error_budget_command) words = {"error-budget", "--samples", "100", "--threads", "1"};
        if (c == &massx::truth_command) words = {"truth", "--plan", "drift-stop", "--retarget"};
        std::set<std::string> found;
        for (const auto& cfg : configs) {
            const massx::Scenario sc = massx::load_scenario(dir + cfg);
            const massx::Invocation i = massx::parse_command(words, "grid.json");
            massx::Outcome o;
            try {
                o = massx::run_command(i, sc);
            } catch (const massx::InputError&) {
                continue; // e.g. truth without an inclination, campaign without a campaign block
            }
            for (const massx::SweepColumn& col : c->columns)
                if (o.json.contains(nlohmann::ordered_json::json_pointer(std::string(col.pointer))))
                    found.insert(std::string(col.name));
        }
        for (const massx::SweepColumn& col : c->columns)
            EXPECT_TRUE(found.count(std::string(col.name))) << c->name << ": column " << col.name << " at "
                                                            << col.pointer << " is in no report";
    }
}
