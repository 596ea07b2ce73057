#pragma once
/// @file behavior_fixtures.hpp
/// The behavior and scenario YAML that the simulator tests build by hand, from named pieces:
/// the head of a behavior file, a world-frame transition that takes a part, the arm and the
/// gripper, the usual close/open tool block and the usual robot block. Each piece returns the
/// exact text the tests used to spell out inline (line numbers in error messages included).

#include <string>
#include <vector>

namespace robosched::testing {

/// The head of a behavior file up to `transitions:`: `name`, then `extra_lines` (e.g. a
/// placement policy, each line ending in '\n'), the states as a flow list, the first state
/// initial and the last one final.
inline std::string BehaviorHead(const std::string& name, const std::vector<std::string>& states,
                                const std::string& extra_lines = "") {
  std::string s = "behavior: ";
  s += name;
  s += '\n';
  s += extra_lines;
  s += "states: [";
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (i > 0) s += ", ";
    s += states[i];
  }
  s += "]\ninitial: ";
  s += states.front();
  s += "\nfinal: [";
  s += states.back();
  s += "]\ntransitions:\n";
  return s;
}

/// The condition of a part the behavior `behavior` takes once: a cube of `color` it was never
/// applied to (the inside of the flow map after `ref: part, `).
inline std::string FreshCube(const std::string& behavior, const std::string& color) {
  std::string s = "type: cube, features: {color: ";
  s += color;
  s += "}, applied: {";
  s += behavior;
  s += ": {at_most: 0}}";
  return s;
}

/// One transition `from` -> `to` in the world frame: conditions `part` (the inside of its flow
/// map after `ref: part, `), then `extra_conditions` (whole condition lines), the arm and the
/// gripper; the action follows `samples` (the lines under `samples:`, and a `tools:` block).
inline std::string WorldTransition(const std::string& from, const std::string& to,
                                   const std::string& part, const std::string& samples,
                                   const std::string& extra_conditions = "") {
  std::string s = "  - from: ";
  s += from;
  s += "\n    to: ";
  s += to;
  s += "\n    conditions:\n      - {ref: part, ";
  s += part;
  s += "}\n";
  s += extra_conditions;
  s += "      - {ref: arm, type: arm}\n"
       "      - {ref: gripper, type: gripper}\n"
       "    action:\n"
       "      frame: {kind: world}\n"
       "      samples:\n";
  s += samples;
  return s;
}

/// A pick behavior of one world-frame transition start -> done on a fresh cube of `color`.
inline std::string PickBehavior(const std::string& name, const std::string& color,
                                const std::string& samples,
                                const std::string& extra_conditions = "") {
  return BehaviorHead(name, {"start", "done"}) +
         WorldTransition("start", "done", FreshCube(name, color), samples, extra_conditions);
}

/// The tool block of a transition that closes on `part` at sample 0 and opens at `open_at`.
inline std::string CloseThenOpen(int open_at) {
  std::string s =
      "      tools:\n"
      "        - {sample: 0, command: close, object: part}\n"
      "        - {sample: ";
  s += std::to_string(open_at);
  s += ", command: open}\n";
  return s;
}

/// The robot block of the hand-built cells: home at `home` (the inside of a YAML flow list),
/// 0.1 m/s, 1 rad/s, grasp 0.5 s, release 0.25 s.
inline std::string RobotBlock(const std::string& home) {
  std::string s = "robot:\n  home: {position: [";
  s += home;
  s += "]}\n"
       "  linear_speed_m_per_s: 0.1\n"
       "  angular_speed_rad_per_s: 1.0\n"
       "  grasp_s: 0.5\n"
       "  release_s: 0.25\n";
  return s;
}

}  // namespace robosched::testing
