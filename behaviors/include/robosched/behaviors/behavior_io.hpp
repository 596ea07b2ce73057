#pragma once
/// @file behavior_io.hpp
/// Behavior files (YAML); the schema is documented in docs/behavior-format.md.

#include <string>

#include "robosched/behaviors/behavior.hpp"
#include "robosched/behaviors/yaml_error.hpp"

namespace YAML {
class Node;
}

namespace robosched {

/// Loads a behavior file. Throws InputError naming file, line and field on bad input.
Behavior LoadBehavior(const std::string& path);
/// Parses a behavior from YAML text; `source` names it in errors.
Behavior ParseBehavior(const std::string& yaml_text, const std::string& source);
/// Parses a behavior from an already loaded node (used for behaviors inlined in scenarios).
Behavior ParseBehaviorNode(const YAML::Node& node, const std::string& source);
/// Writes a behavior in the same schema; LoadBehavior(SaveBehavior(b)) reproduces b.
std::string SaveBehavior(const Behavior& behavior);

/// Parses a condition node; `field` is its path in the file, e.g. "transitions[0].conditions[1]".
Condition ParseCondition(const YAML::Node& node, const std::string& source,
                         const std::string& field);

}  // namespace robosched
