#include "exit_codes.hpp"

#include <fmt/format.h>

#include <exception>
#include <new>
#include <sstream>
#include <stdexcept>

#include "robosched/behaviors/yaml_error.hpp"

namespace robosched::cli {
namespace {

int Internal(std::FILE* err, const char* what) {
  fmt::print(err, "robosched: internal error (a bug in robosched, please report it): {}\n", what);
  return kExitInternalError;
}

int BadInput(std::FILE* err, const char* what) {
  fmt::print(err, "robosched: error: {}\n", what);
  return kExitBadInput;
}

}  // namespace

int RunCommandLine(CLI::App& app, int argc, const char* const* argv, std::FILE* err) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    // A command's outcome (1 validation failed, 3 stuck, 4 robot fault, 2 already reported).
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every error of the command line (a missing or unreadable
    // file, a value out of range, a malformed list) is bad input.
    std::ostringstream out, msg;
    const int code = app.exit(e, out, msg);
    fmt::print(stdout, "{}", out.str());
    fmt::print(err, "{}", msg.str());
    return code == static_cast<int>(CLI::ExitCodes::Success) ? kExitOk : kExitBadInput;
  } catch (const InputError& e) {
    return BadInput(err, e.what());
  } catch (const std::invalid_argument& e) {
    // A library refused a value it was given (an unknown scheduler, a bad driver spec, ...).
    return BadInput(err, e.what());
  } catch (const std::logic_error& e) {
    // A broken invariant (InvariantViolation), an index out of range: a bug, not the input.
    return Internal(err, e.what());
  } catch (const std::bad_alloc&) {
    return Internal(err, "out of memory");
  } catch (const std::runtime_error& e) {
    // Files that cannot be read or written, results that do not match: the input's fault.
    return BadInput(err, e.what());
  } catch (const std::exception& e) {
    return Internal(err, e.what());
  }
  return kExitOk;
}

}  // namespace robosched::cli
