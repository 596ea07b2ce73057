// Placeholder until the sweep command group lands; replaced by its implementation.
#include "commands.hpp"

namespace robosched::cli {
void RegisterSweepCommands(CLI::App& /*app*/) {}
}  // namespace robosched::cli
