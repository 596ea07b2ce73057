#pragma once
/// @file condition.hpp
/// Conditions c in C and the matching function match(c, r) of Sec. 2.1.

#include <optional>
#include <string>
#include <vector>

#include "robosched/behaviors/resource.hpp"

namespace robosched {

/// A requirement on one feature of a resource.
struct FeatureRequirement {
  enum class Op { kEquals, kRange, kOneOf };
  std::string name;
  Op op = Op::kEquals;
  FeatureValue value;                ///< kEquals
  double min = 0.0, max = 0.0;       ///< kRange, inclusive bounds on a numeric feature
  std::vector<FeatureValue> one_of;  ///< kOneOf

  bool operator==(const FeatureRequirement&) const = default;
};

/// How often a named behavior must already have been applied to the resource (Sec. 2.3).
struct AppliedRequirement {
  std::string behavior;
  int at_least = 0;
  std::optional<int> at_most;

  bool operator==(const AppliedRequirement&) const = default;
};

/// A condition: a resource type plus required features and applied-behavior counts.
///
/// `ref` names the matched resource inside a behavior: every condition of a process that
/// carries the same ref is matched by the same resource, so "the cube picked in state 0" is
/// the cube placed in state 2. Conditions with an empty ref match afresh each transition.
struct Condition {
  std::string ref;
  std::string type;
  std::vector<FeatureRequirement> features;
  std::vector<AppliedRequirement> applied;

  /// True when both conditions require the same of a resource (the ref is ignored):
  /// identical conditions form the groups G_g of Equations (1) and (2).
  bool SameRequirements(const Condition& other) const;
};

/// match(c, r): true iff resource r satisfies every requirement of condition c.
bool Match(const Condition& c, const Resource& r);

/// Human-readable description, e.g. `cube{color=red, applied(pick_red)<=0}`.
std::string Describe(const Condition& c);

}  // namespace robosched
