// Placeholder until the validate command group lands; replaced by its implementation.
#include "commands.hpp"

namespace robosched::cli {
void RegisterValidateCommands(CLI::App& /*app*/) {}
}  // namespace robosched::cli
