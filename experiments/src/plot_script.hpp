#pragma once
/// @file plot_script.hpp
/// The matplotlib scripts in experiments/, run by the commands that draw plots.

#include <string>
#include <vector>

namespace robosched::cli {

/// The experiments/ folder: $ROBOSCHED_EXPERIMENTS_DIR, else the source tree's.
std::string ExperimentsDir();

/// Runs `experiments/<script>` with the arguments under $ROBOSCHED_PYTHON, else /usr/bin/python3
/// (Debian's, which python3-matplotlib installs into). Throws std::runtime_error naming `png`,
/// the command and its exit code when the script fails.
void RunPlotScript(const std::string& script, const std::vector<std::string>& args,
                   const std::string& png);

}  // namespace robosched::cli
