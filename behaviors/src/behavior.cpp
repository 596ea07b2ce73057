#include "robosched/behaviors/behavior.hpp"

#include <fmt/format.h>

#include <set>
#include <stdexcept>

namespace robosched {

bool Behavior::IsFinal(std::size_t state) const { return state < final_.size() && final_[state]; }

std::vector<std::size_t> Behavior::Outgoing(std::size_t state) const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < transitions_.size(); ++i) {
    if (transitions_[i].from == state) out.push_back(i);
  }
  return out;
}

std::optional<std::size_t> Behavior::StateIndex(const std::string& name) const {
  for (std::size_t i = 0; i < states_.size(); ++i) {
    if (states_[i] == name) return i;
  }
  return std::nullopt;
}

const std::vector<Condition>& Behavior::StartConditions() const {
  static const std::vector<Condition> kNone;
  for (const auto& t : transitions_) {
    if (t.from == initial_) return t.conditions;
  }
  return kNone;
}

const char* ToString(UnstablePlacementPolicy policy) {
  switch (policy) {
    case UnstablePlacementPolicy::kFail:
      return "fail";
    case UnstablePlacementPolicy::kRetry:
      return "retry";
    case UnstablePlacementPolicy::kContinue:
      return "continue";
  }
  return "?";
}

std::string Behavior::Validate() const {
  if (name_.empty()) return "behavior has no name";
  if (placement_policy_.on_unstable == UnstablePlacementPolicy::kRetry
          ? placement_policy_.max_retries < 1
          : placement_policy_.max_retries != 0) {
    return "max_retries must be >= 1 with on_unstable_placement retry and 0 otherwise";
  }
  if (states_.empty()) return "behavior has no states";
  if (initial_ >= states_.size()) return "initial state out of range";
  bool any_final = false;
  for (bool f : final_) any_final = any_final || f;
  if (!any_final) return "behavior has no final state";
  if (IsFinal(initial_)) return "initial state is final";
  std::set<std::string> names;
  for (const auto& s : states_) {
    if (!names.insert(s).second) return fmt::format("state '{}' declared twice", s);
  }
  for (std::size_t i = 0; i < transitions_.size(); ++i) {
    const Transition& t = transitions_[i];
    if (t.from >= states_.size() || t.to >= states_.size()) {
      return fmt::format("transition {} names a state out of range", i);
    }
    if (IsFinal(t.from))
      return fmt::format("transition {} leaves final state '{}'", i, states_[t.from]);
    std::set<std::string> refs;
    for (const auto& c : t.conditions) {
      if (c.type.empty()) return fmt::format("transition {} has a condition without type", i);
      if (!c.ref.empty() && !refs.insert(c.ref).second) {
        return fmt::format("transition {} names ref '{}' twice", i, c.ref);
      }
    }
    auto has_ref = [&](const std::string& r) { return refs.count(r) > 0; };
    const Action& a = t.action;
    if (a.IsAbstract()) {
      if (!(*a.fixed_duration_s >= 0.0)) return fmt::format("transition {}: negative duration", i);
      continue;
    }
    if (a.segment.empty()) return fmt::format("transition {}: action has no samples", i);
    for (std::size_t k = 1; k < a.segment.samples.size(); ++k) {
      if (a.segment.samples[k].t_s < a.segment.samples[k - 1].t_s) {
        return fmt::format("transition {}: sample {} goes back in time", i, k);
      }
    }
    if (a.frame.kind == FrameSpec::Kind::kObject && !has_ref(a.frame.from)) {
      return fmt::format("transition {}: frame object '{}' is not a condition ref", i,
                         a.frame.from);
    }
    if (a.frame.kind == FrameSpec::Kind::kTransfer &&
        (!has_ref(a.frame.from) || !has_ref(a.frame.to))) {
      return fmt::format("transition {}: transfer frame refs '{}', '{}' must be condition refs", i,
                         a.frame.from, a.frame.to);
    }
    for (const auto& tc : a.tools) {
      if (tc.sample >= a.segment.size()) {
        return fmt::format("transition {}: tool command at sample {} past the end", i, tc.sample);
      }
      if (tc.kind == ToolCommand::Kind::kClose && !tc.object.empty() && !has_ref(tc.object)) {
        return fmt::format("transition {}: grasped object '{}' is not a condition ref", i,
                           tc.object);
      }
    }
  }
  if (Outgoing(initial_).empty()) return "initial state has no outgoing transition";
  return {};
}

BehaviorBuilder::BehaviorBuilder(std::string name) { b_.name_ = std::move(name); }

std::size_t BehaviorBuilder::AddState(const std::string& name, bool is_final) {
  b_.states_.push_back(name);
  b_.final_.push_back(is_final);
  return b_.states_.size() - 1;
}

void BehaviorBuilder::SetInitial(std::size_t state) { b_.initial_ = state; }

void BehaviorBuilder::AddTransition(Transition t) { b_.transitions_.push_back(std::move(t)); }

void BehaviorBuilder::SetPlacementPolicy(PlacementPolicy policy) { b_.placement_policy_ = policy; }

void BehaviorBuilder::SetMaxSpeed(SpeedLimit limit) { b_.max_speed_ = limit; }

Behavior BehaviorBuilder::Build() && {
  const std::string problem = b_.Validate();
  if (!problem.empty())
    throw std::invalid_argument(fmt::format("behavior '{}': {}", b_.name_, problem));
  return std::move(b_);
}

}  // namespace robosched
