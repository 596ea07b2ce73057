#pragma once
/// @file exit_codes.hpp
/// The exit codes of every robosched command, in one place (listed in `robosched --help` and
/// the README, "Exit codes"), and the one place that turns an error into one of them.

#include <CLI/CLI.hpp>
#include <cstdio>

namespace robosched::cli {

/// What a command's exit code means.
enum ExitCode : int {
  kExitOk = 0,                ///< Done (also --help and --version).
  kExitValidationFailed = 1,  ///< validate/execute: a motion of the schedule failed validation.
  kExitBadInput = 2,          ///< Bad input: a file, a field or an option; the message says which.
  kExitStuck = 3,             ///< The schedule did not complete (deadlock, time limit).
  kExitRobotFault = 4,        ///< execute: a robot fault stopped the run.
  kExitInternalError = 70,    ///< A bug in robosched (a broken invariant); not the input's fault.
};

/// The footer of `robosched --help`: the table above for users.
inline constexpr const char* kExitCodesHelp =
    "Exit codes: 0 done; 1 validation failed (validate, execute); 2 bad input (file, field or "
    "option named in the message); 3 stuck (the schedule does not complete); 4 a robot fault "
    "stopped the run (execute); 70 internal error (a bug in robosched, please report it).";

/// Parses the command line and runs the chosen command; returns its exit code. Errors of the
/// command line and bad input (InputError, std::invalid_argument, std::runtime_error) give
/// kExitBadInput with their message on `err`; CLI::RuntimeError(code) gives `code` (the
/// command's outcome, already reported); a broken invariant or another std::logic_error gives
/// kExitInternalError and says it is an internal error.
int RunCommandLine(CLI::App& app, int argc, const char* const* argv, std::FILE* err = stderr);

}  // namespace robosched::cli
