// robosched: the command line. Each command group registers itself (commands.hpp), every
// command then gets -q/-v (cli_shared.hpp); every exit code comes from exit_codes.hpp.
#include "cli_shared.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "robosched/common/allocator_tuning.hpp"
#include "robosched/version.hpp"

int main(int argc, char** argv) {
  // Large inputs: malloc on huge pages, fewer page faults (allocator_tuning.hpp).
  robosched::TuneAllocatorOrReexec(argv, robosched::kTuneFromInputBytes);
  using namespace robosched::cli;
  CLI::App app{
      "robosched: behaviors learned from one demonstration, run as interruptible processes on a "
      "robot manipulator and scheduled like an operating system schedules programs.\n"
      "Units: metres, seconds, radians; quaternions are written (w, x, y, z)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "robosched " ROBOSCHED_VERSION_STRING);
  app.footer(kExitCodesHelp);
  RegisterCoreCommands(app);
  RegisterLearningCommands(app);
  RegisterRobotCommands(app);
  RegisterValidateCommands(app);
  RegisterReachCommand(app);
  RegisterSweepCommands(app);
  RegisterFakeRobotCommand(app);
  RegisterExecuteCommands(app);
  RegisterCalibrateJournalCommand(app);
  RegisterPlotCommands(app);
  RegisterCalibrateCommand(app);
  AddVerbosityFlags(app);  // last: every command registered above gets -q and -v
  return RunCommandLine(app, argc, argv);
}
