#pragma once
/// @file resource_builders.hpp
/// Small builders of resources and conditions for the scheduler tests.

#include <string>

#include "robosched/behaviors/condition.hpp"
#include "robosched/behaviors/resource.hpp"

namespace robosched::testing {

/// A scene object of `type` with a colour feature (non-preemptive).
inline Resource Object(const std::string& id, const std::string& type, const std::string& color) {
  Resource r;
  r.id = id;
  r.type = type;
  r.features["color"] = color;
  return r;
}

/// A robot component whose type is its id (preemptive).
inline Resource Robot(const std::string& id) {
  Resource r;
  r.id = id;
  r.type = id;
  r.kind = ResourceKind::kRobotComponent;
  r.preemptive = true;
  return r;
}

/// A condition on `type`, with colour equality unless `color` is empty, under `ref`.
inline Condition Cond(const std::string& type, const std::string& color = "",
                      const std::string& ref = "") {
  Condition c;
  c.ref = ref;
  c.type = type;
  if (!color.empty()) {
    FeatureRequirement f;
    f.name = "color";
    f.value = color;
    c.features.push_back(f);
  }
  return c;
}

}  // namespace robosched::testing
