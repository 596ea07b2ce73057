#pragma once
/// @file targets.hpp
/// Parser fuzz targets: one per text format robosched reads (docs/fuzzing.md). Each calls the
/// format's real parsing entry point on arbitrary bytes. The format's documented input-error
/// exception is a normal outcome (kRefused); every other exception escapes to the caller
/// (libFuzzer turns it into a crash report, the corpus replay test into a failure). A target
/// also checks what the parser promises about what it accepts (re-encoding is stable, the
/// model is finite) and aborts with a message when a promise is broken.

#include <cstddef>
#include <string_view>
#include <vector>

namespace robosched::fuzz {

/// How one input went.
enum class Outcome {
  kAccepted,  ///< Parsed, and the checks on the parsed value passed.
  kRefused,   ///< The documented input-error exception (InputError, RobotModelError, ...).
};

Outcome FuzzScenarioYaml(std::string_view bytes);  ///< ParseScenario; refuses with InputError.
Outcome FuzzBehaviorYaml(std::string_view bytes);  ///< ParseBehavior; InputError.
Outcome FuzzDemoCsv(std::string_view bytes);       ///< learning::ParseTrajectoryCsv; InputError.
Outcome FuzzUrdf(std::string_view bytes);          ///< RobotModel::ParseUrdf; RobotModelError.
Outcome FuzzProtocolLine(std::string_view bytes);  ///< Decode{Robot,Client}Message; ProtocolError.
Outcome FuzzJournal(std::string_view bytes);       ///< ReadJournal; JournalError.

/// A target by name, as `./robosched fuzz TARGET` and the corpus folders call it.
struct Target {
  const char* name;  ///< "scenario", "behavior", ...; corpus/<name>/.
  Outcome (*run)(std::string_view bytes);
  std::size_t max_len;  ///< Longest input the fuzzer generates (bytes).
};

/// Every target, in a fixed order.
const std::vector<Target>& Targets();

/// Called when a parser broke a promise about an accepted input: prints `what` and aborts
/// (a finding, with the stack of the check).
[[noreturn]] void BrokenPromise(const char* target, const char* what);

}  // namespace robosched::fuzz
