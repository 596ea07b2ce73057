#pragma once
/// @file yaml_fields.hpp
/// Helpers that read YAML fields and report bad input with file, line and field.

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "robosched/behaviors/pose.hpp"
#include "robosched/behaviors/yaml_error.hpp"

namespace robosched::yaml {

/// 1-based line of a node (0 when the node has no mark).
int Line(const YAML::Node& node);
/// Throws InputError at `node` for `field`.
[[noreturn]] void Fail(const std::string& source, const YAML::Node& node, const std::string& field,
                       const std::string& what);
/// Requires a map and rejects keys not in `allowed`.
void ExpectMap(const std::string& source, const YAML::Node& node, const std::string& field,
               std::initializer_list<const char*> allowed);
/// Requires a sequence.
void ExpectSequence(const std::string& source, const YAML::Node& node, const std::string& field);
/// A required child; `field` is the dotted path used in errors.
YAML::Node Required(const std::string& source, const YAML::Node& map, const char* key,
                    const std::string& field);
std::string String(const std::string& source, const YAML::Node& node, const std::string& field);
/// A finite number; NaN and infinities are refused.
double Number(const std::string& source, const YAML::Node& node, const std::string& field);
/// A finite number >= 0.
double NonNegative(const std::string& source, const YAML::Node& node, const std::string& field);
/// A finite number > 0.
double Positive(const std::string& source, const YAML::Node& node, const std::string& field);
int Integer(const std::string& source, const YAML::Node& node, const std::string& field);
bool Bool(const std::string& source, const YAML::Node& node, const std::string& field);
/// A list of exactly n finite numbers.
std::vector<double> Numbers(const std::string& source, const YAML::Node& node,
                            const std::string& field, std::size_t n);
/// {position: [x, y, z], orientation: [w, x, y, z]}; orientation optional (identity).
/// A quaternion of norm 0 is refused; others are normalised.
Pose ReadPose(const std::string& source, const YAML::Node& node, const std::string& field);

/// Loads a YAML file; syntax errors become InputError with the line.
YAML::Node LoadFile(const std::string& path);
/// Parses YAML text; `source` names it in errors.
YAML::Node LoadText(const std::string& text, const std::string& source);

}  // namespace robosched::yaml
