// robosched: the command line. Each command group registers itself (commands.hpp).
#include <fmt/format.h>

#include <exception>

#include "commands.hpp"
#include "robosched/behaviors/yaml_error.hpp"
#include "robosched/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "robosched: behaviors learned from one demonstration, run as interruptible processes on a "
      "robot manipulator and scheduled like an operating system schedules programs.\n"
      "Units: metres, seconds, radians; quaternions are written (w, x, y, z)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "robosched " ROBOSCHED_VERSION_STRING);
  robosched::cli::RegisterCoreCommands(app);
  robosched::cli::RegisterLearningCommands(app);
  robosched::cli::RegisterRobotCommands(app);
  robosched::cli::RegisterValidateCommands(app);
  robosched::cli::RegisterSweepCommands(app);
  robosched::cli::RegisterFakeRobotCommand(app);
  robosched::cli::RegisterExecuteCommands(app);
  robosched::cli::RegisterPlotCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const robosched::InputError& e) {
    fmt::print(stderr, "robosched: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "robosched: error: {}\n", e.what());
    return 2;
  }
  return 0;
}
