#include "robosched/behaviors/condition.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace robosched {
namespace {

bool Satisfies(const FeatureRequirement& req, const Resource& r) {
  auto it = r.features.find(req.name);
  if (it == r.features.end()) return false;
  const FeatureValue& v = it->second;
  switch (req.op) {
    case FeatureRequirement::Op::kEquals:
      return v == req.value;
    case FeatureRequirement::Op::kRange: {
      const double* d = std::get_if<double>(&v);
      return d != nullptr && *d >= req.min && *d <= req.max;
    }
    case FeatureRequirement::Op::kOneOf:
      return std::find(req.one_of.begin(), req.one_of.end(), v) != req.one_of.end();
  }
  return false;
}

}  // namespace

bool Condition::SameRequirements(const Condition& other) const {
  return type == other.type && features == other.features && applied == other.applied;
}

bool Match(const Condition& c, const Resource& r) {
  if (c.type != r.type) return false;
  for (const auto& f : c.features) {
    if (!Satisfies(f, r)) return false;
  }
  for (const auto& a : c.applied) {
    const int n = r.AppliedCount(a.behavior);
    if (n < a.at_least) return false;
    if (a.at_most && n > *a.at_most) return false;
  }
  return true;
}

std::string Describe(const Condition& c) {
  std::string out = c.type;
  std::vector<std::string> parts;
  for (const auto& f : c.features) {
    switch (f.op) {
      case FeatureRequirement::Op::kEquals:
        parts.push_back(fmt::format("{}={}", f.name, ToString(f.value)));
        break;
      case FeatureRequirement::Op::kRange:
        parts.push_back(fmt::format("{} in [{}, {}]", f.name, f.min, f.max));
        break;
      case FeatureRequirement::Op::kOneOf: {
        std::vector<std::string> vals;
        for (const auto& v : f.one_of) vals.push_back(ToString(v));
        parts.push_back(fmt::format("{} in {{{}}}", f.name, fmt::join(vals, ", ")));
        break;
      }
    }
  }
  for (const auto& a : c.applied) {
    if (a.at_least > 0) parts.push_back(fmt::format("applied({})>={}", a.behavior, a.at_least));
    if (a.at_most) parts.push_back(fmt::format("applied({})<={}", a.behavior, *a.at_most));
  }
  if (!parts.empty()) out += fmt::format("{{{}}}", fmt::join(parts, ", "));
  if (!c.ref.empty()) out = c.ref + ":" + out;
  return out;
}

}  // namespace robosched
