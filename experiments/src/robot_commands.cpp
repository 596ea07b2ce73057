// Placeholder until the robot command group lands; replaced by its implementation.
#include "commands.hpp"

namespace robosched::cli {
void RegisterRobotCommands(CLI::App& /*app*/) {}
}  // namespace robosched::cli
