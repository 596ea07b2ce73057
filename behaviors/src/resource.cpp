#include "robosched/behaviors/resource.hpp"

#include <fmt/format.h>

namespace robosched {

std::string ToString(const FeatureValue& value) {
  if (const double* d = std::get_if<double>(&value)) return fmt::format("{}", *d);
  return std::get<std::string>(value);
}

int Resource::AppliedCount(const std::string& behavior) const {
  auto it = applied.find(behavior);
  return it == applied.end() ? 0 : it->second;
}

}  // namespace robosched
