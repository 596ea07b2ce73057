// RunCommandLine: every kind of error ends in its exit code from exit_codes.hpp, with a message
// that says whether the input or robosched is at fault.
#include "exit_codes.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "robosched/behaviors/yaml_error.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched::cli {
namespace {

struct Outcome {
  int code;
  std::string err;
};

/// Runs `args` on an app with a command `go` whose callback calls `body` (its option
/// --positive takes a number > 0) and a command `need` with a required option.
Outcome Parse(
    const std::vector<std::string>& args, const std::function<void()>& body = [] {}) {
  CLI::App app{"test"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "test 1");
  auto* go = app.add_subcommand("go", "the command");
  double positive = 1.0;
  go->add_option("--positive", positive, "a number > 0")->check(CLI::PositiveNumber);
  go->callback(body);
  std::string needed;
  app.add_subcommand("need", "a command with a required option")
      ->add_option("--needed", needed, "required")
      ->required();
  std::vector<const char*> argv = {"test"};
  for (const auto& a : args) argv.push_back(a.c_str());
  std::FILE* err = std::tmpfile();
  const int code = RunCommandLine(app, static_cast<int>(argv.size()), argv.data(), err);
  std::rewind(err);
  std::string text;
  for (int c; (c = std::fgetc(err)) != EOF;) text += static_cast<char>(c);
  std::fclose(err);
  return {code, text};
}

TEST(ExitCodes, DoneHelpAndVersionAreZero) {
  EXPECT_EQ(Parse({"go"}).code, kExitOk);
  EXPECT_EQ(Parse({"--help"}).code, kExitOk);
  EXPECT_EQ(Parse({"go", "--help"}).code, kExitOk);
  EXPECT_EQ(Parse({"--version"}).code, kExitOk);
}

TEST(ExitCodes, CommandLineErrorsAreBadInput) {
  const Outcome range = Parse({"go", "--positive", "-3"});
  EXPECT_EQ(range.code, kExitBadInput);
  EXPECT_NE(range.err.find("--positive"), std::string::npos) << range.err;
  const Outcome conversion = Parse({"go", "--positive", "abc"});
  EXPECT_EQ(conversion.code, kExitBadInput) << conversion.err;
  EXPECT_EQ(Parse({"need"}).code, kExitBadInput);  // a required option missing
  EXPECT_EQ(Parse({}).code, kExitBadInput);        // no command
  EXPECT_EQ(Parse({"nonesuch"}).code, kExitBadInput);
  const Outcome thrown = Parse({"go"}, [] { throw CLI::ValidationError("--x", "expected y"); });
  EXPECT_EQ(thrown.code, kExitBadInput);
  EXPECT_NE(thrown.err.find("--x: expected y"), std::string::npos) << thrown.err;
}

TEST(ExitCodes, LibraryErrorsOfTheInputAreBadInput) {
  const Outcome input = Parse({"go"}, [] { throw InputError("f.yaml", 3, "quantum_s", "bad"); });
  EXPECT_EQ(input.code, kExitBadInput);
  EXPECT_NE(input.err.find("robosched: error: f.yaml:3"), std::string::npos) << input.err;
  EXPECT_EQ(Parse({"go"}, [] { throw std::invalid_argument("unknown scheduler 'x'"); }).code,
            kExitBadInput);
  const Outcome io = Parse({"go"}, [] { throw std::runtime_error("r.csv: cannot open"); });
  EXPECT_EQ(io.code, kExitBadInput);
  EXPECT_EQ(io.err.find("internal"), std::string::npos) << io.err;
}

TEST(ExitCodes, BrokenInvariantsAreInternalErrors) {
  for (const std::function<void()>& body : std::vector<std::function<void()>>{
           [] { throw InvariantViolation("object held twice"); },
           [] { throw std::logic_error("unreachable"); },
           [] {
             static_cast<void>(std::vector<int>{}.at(3));
           },  // std::out_of_range: a bug, not the input
       }) {
    const Outcome o = Parse({"go"}, body);
    EXPECT_EQ(o.code, kExitInternalError);
    EXPECT_NE(o.code, kExitBadInput);
    EXPECT_NE(o.err.find("internal error"), std::string::npos) << o.err;
  }
}

TEST(ExitCodes, ACommandsOutcomeIsItsCode) {
  EXPECT_EQ(Parse({"go"}, [] { throw CLI::RuntimeError(kExitStuck); }).code, kExitStuck);
  EXPECT_EQ(Parse({"go"}, [] { throw CLI::RuntimeError(kExitRobotFault); }).code, kExitRobotFault);
  EXPECT_EQ(Parse({"go"}, [] { throw CLI::RuntimeError(kExitValidationFailed); }).code,
            kExitValidationFailed);
}

}  // namespace
}  // namespace robosched::cli
