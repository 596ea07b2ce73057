#pragma once
/// @file yaml_fields.hpp
/// Helpers that read YAML fields and report bad input with file, line and field.

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "robosched/behaviors/input_limits.hpp"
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
/// A time or duration in seconds: finite, in [min_s, input::kMaxInputSeconds] (100 years), so
/// the integer nanosecond clock holds it.
double Seconds(const std::string& source, const YAML::Node& node, const std::string& field,
               double min_s = 0.0);
/// A time or duration in seconds > 0 (and at most 100 years).
double PositiveSeconds(const std::string& source, const YAML::Node& node, const std::string& field);
/// A length or coordinate in metres: finite, in [min_m, input::kMaxLengthM] (1 km).
double Metres(const std::string& source, const YAML::Node& node, const std::string& field,
              double min_m = -input::kMaxLengthM);
/// A finite number in [lo, hi]; `unit` is named in the message.
double InRange(const std::string& source, const YAML::Node& node, const std::string& field,
               double lo, double hi, std::string_view unit);
/// An integer in [-10^9, 10^9].
int Integer(const std::string& source, const YAML::Node& node, const std::string& field);
/// An integer in [lo, hi].
int IntegerInRange(const std::string& source, const YAML::Node& node, const std::string& field,
                   int lo, int hi);
bool Bool(const std::string& source, const YAML::Node& node, const std::string& field);
/// A list of exactly n finite numbers.
std::vector<double> Numbers(const std::string& source, const YAML::Node& node,
                            const std::string& field, std::size_t n);
/// {position: [x, y, z], orientation: [w, x, y, z]}; orientation optional (identity).
/// Coordinates are metres within +-input::kMaxLengthM. A quaternion of norm 0 is refused;
/// others are normalised.
Pose ReadPose(const std::string& source, const YAML::Node& node, const std::string& field);

/// Loads a YAML file within input::kYamlLimits (file size, line length; see LoadText).
YAML::Node LoadFile(const std::string& path);
/// Parses YAML text; `source` names it in errors. Every YAML file robosched reads comes through
/// here: text over input::kYamlLimits, syntax errors, nesting deeper than yaml-cpp's guard and a
/// key given twice in one map become InputError with the line (for a repeated key: the key's
/// path, both lines).
YAML::Node LoadText(const std::string& text, const std::string& source);

}  // namespace robosched::yaml
