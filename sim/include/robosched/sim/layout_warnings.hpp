#pragma once
/// @file layout_warnings.hpp
/// A workcell layout that is surely wrong, found before anything runs: an obstacle that
/// overlaps an object or a bin, objects that overlap each other at t = 0 (one inside a bin is
/// fine), deploy slots closer together than the largest object that may be deposited there,
/// deploy slots off the table, deploy slots that overlap an obstacle, an object present at
/// t = 0 or a slot of another deploy area.
/// Warnings only: they change no result and no exit code.

#include <string>
#include <vector>

#include "robosched/sim/scenario.hpp"

namespace robosched {

/// One line per problem, naming the bodies and the sizes (metres), in the scenario's order.
std::vector<std::string> LayoutWarnings(const Scenario& scenario);

}  // namespace robosched
