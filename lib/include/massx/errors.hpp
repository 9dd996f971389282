#pragma once
/// The two kinds of failure massx reports (docs/cli.md "Exit codes"):
///   - InputError: bad input from the user — a scenario field, a file, a command-line value.
///     Its message names the field or option and the value. Exit code 2.
///   - anything else that escapes (std::logic_error, std::runtime_error, a std::invalid_argument
///     that is not an InputError): a defect in massx. Exit code 3, said to be internal.
/// A valid question without an answer is neither: it is a result with a status (exit 1).

#include <stdexcept>

namespace massx {

class InputError : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

} // namespace massx
