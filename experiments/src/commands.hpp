#pragma once
/// @file commands.hpp
/// Each group of subcommands registers itself on the robosched CLI.

#include <CLI/CLI.hpp>

namespace robosched::cli {

/// run, table: the simulator and the paper's experiment.
void RegisterCoreCommands(CLI::App& app);
/// learn, generalize: single-shot learning from a demonstration.
void RegisterLearningCommands(CLI::App& app);

}  // namespace robosched::cli
