#pragma once
/// @file cli_shared.hpp
/// What several commands share: how `run` and `execute` print a run's result, how `validate`
/// and `execute` read an obstacle option.

#include <string>

#include "robosched/sim/scenario.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched::cli {

/// Per-process metrics and run totals as text (a table), csv (one row per process) or json.
std::string PrintRun(const RunResult& r, const std::string& format);

/// "x,y,z,sx,sy,sz" (metres): an axis-aligned obstacle box centred at (x, y, z), named
/// obstacle_<index + 1>. Throws CLI::ValidationError naming --add-obstacle.
WorkcellBox ParseObstacle(const std::string& text, std::size_t index);

}  // namespace robosched::cli
