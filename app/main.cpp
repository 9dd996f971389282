// massx command-line front end: parses the command line with the command table's declarations
// (lib/src/commands/), runs the one given, and maps its outcome or exception to an exit code.
// Exit codes: 0 success, 1 a valid question with no answer, 2 bad input or usage, 3 internal.

#include "massx/commands.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <thread>

#include <unistd.h>

namespace {

enum Exit : int { ok = 0, no_answer = 1, bad_input = 2, internal = 3 };

/// The report on standard output, flushed before anything goes to standard error.
void print(const std::string& s) {
    std::fwrite(s.data(), 1, s.size(), stdout);
    std::fflush(stdout);
}

} // namespace

int main(int argc, char** argv) try {
    const massx::CommandLine cl =
        massx::parse_command_line(argc, argv, std::max(1U, std::thread::hardware_concurrency()));
    if (cl.exit >= 0) {
        print(cl.out);
        std::cerr << cl.err;
        return cl.exit;
    }
    const massx::Invocation& inv = cl.invocation;
    try {
        // a long run says how far it is on a terminal
        inv.args->common.progress = ::isatty(STDERR_FILENO) != 0;
        massx::Outcome out;
        if (inv.command->reads_scenario) {
            const massx::Scenario sc = massx::load_scenario(inv.args->common.scenario);
            out = massx::run_command(inv, sc);
        } else {
            out = massx::run_command(*inv.command, *inv.args, nullptr);
        }
        if (!out.text.empty()) print(out.text);
        else if (!out.json.is_null()) print(out.json.dump(2) + "\n");
        std::cerr << massx::warning_lines(out.warnings) << out.log;
        if (!out.answered) {
            // once: the text report already says why; a JSON report has it as "reason"
            if (out.text.find(out.reason) == std::string::npos)
                std::cerr << "massx " << inv.command->name << ": " << out.reason << "\n";
            return Exit::no_answer;
        }
        return Exit::ok;
    } catch (const massx::InputError& e) {
        std::cerr << "massx: error: " << e.what() << "\n";
        return Exit::bad_input;
    } catch (const std::exception& e) {
        // anything else is a defect of massx, not the user's input (errors.hpp)
        std::cerr << "massx: internal error: " << e.what() << "\n";
        return Exit::internal;
    }
} catch (const std::exception& e) { // building the command line itself failed
    std::cerr << "massx: internal error: " << e.what() << "\n";
    return Exit::internal;
} catch (...) {
    std::cerr << "massx: internal error\n";
    return Exit::internal;
}
