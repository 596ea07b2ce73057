#pragma once
/// @file gripper_steps.hpp
/// Counting gripper actions on both sides of the event interface: in a fake robot's log and in
/// a run's trace, so that tests can check every action was done exactly once.

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "robosched/sim/simulator.hpp"

namespace robosched::testing {

/// Count per (object, close).
using GripperSteps = std::map<std::pair<std::string, bool>, int>;

/// Successful gripper steps in a fake robot's --log file.
inline GripperSteps RobotSteps(const std::string& log_path) {
  GripperSteps steps;
  std::ifstream log(log_path);
  std::string line;
  while (std::getline(log, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.value("event", "") == "gripper" && j.value("ok", false))
      steps[{j.value("object", ""), j.value("close", false)}]++;
  }
  return steps;
}

/// Grasps and regrasps (close), releases and deposits (open) in a trace.
inline GripperSteps TraceSteps(const std::vector<TraceEvent>& trace) {
  GripperSteps steps;
  for (const auto& e : trace) {
    const std::string obj = e.detail.substr(0, e.detail.find(' '));
    if (e.event == "grasp" || e.event == "regrasp") steps[{obj, true}]++;
    if (e.event == "release" || e.event == "deploy") steps[{obj, false}]++;
  }
  return steps;
}

}  // namespace robosched::testing
