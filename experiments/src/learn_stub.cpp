// Placeholder until single-shot learning registers its commands.
#include "commands.hpp"

namespace robosched::cli {
void RegisterLearningCommands(CLI::App&) {}
}  // namespace robosched::cli
