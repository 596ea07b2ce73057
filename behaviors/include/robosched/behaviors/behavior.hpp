#pragma once
/// @file behavior.hpp
/// Behaviors as Mealy machines B = [S, C, A, delta, omega, s0, sF] (Sec. 2.1).

#include <optional>
#include <string>
#include <vector>

#include "robosched/behaviors/condition.hpp"
#include "robosched/behaviors/frame.hpp"
#include "robosched/behaviors/trajectory.hpp"

namespace robosched {

/// A gripper command issued when the action reaches a sample.
struct ToolCommand {
  enum class Kind { kOpen, kClose };
  std::size_t sample = 0;
  Kind kind = Kind::kClose;
  std::string object;  ///< kClose: the condition ref of the object grasped.
};

/// The output omega of a transition: a trajectory segment in a frame built from the resources
/// matched by the transition's conditions, with tool commands at given samples. An abstract
/// action (classic CPU-scheduling jobs) has no trajectory, only a fixed duration.
struct Action {
  FrameSpec frame;
  Trajectory segment;  ///< Poses relative to `frame`; times relative to the segment start.
  std::vector<ToolCommand> tools;
  std::optional<double> fixed_duration_s;  ///< Abstract action: burst time, seconds.

  bool IsAbstract() const { return fixed_duration_s.has_value(); }
};

/// T(s_i, s_j) with its conditions c_i0..c_in and one action.
struct Transition {
  std::size_t from = 0;
  std::size_t to = 0;
  std::vector<Condition> conditions;
  Action action;
};

/// What a process does when an object it releases does not come to rest stably (physics only,
/// docs/physics.md): end as failed, roll the transition back and run it again, or carry on.
enum class UnstablePlacementPolicy { kFail, kRetry, kContinue };
/// "fail", "retry", "continue".
const char* ToString(UnstablePlacementPolicy policy);

/// A behavior's reaction to an unstable placement. Copyable value.
struct PlacementPolicy {
  UnstablePlacementPolicy on_unstable = UnstablePlacementPolicy::kFail;
  int max_retries = 0;  ///< kRetry: runs of the transition after the first (>= 1); else 0.
};

/// Speed limits for reproducing a learned behavior in a new scene (docs/learning.md, "Timing").
/// Unset: the demonstration's own peak speed of each segment.
struct SpeedLimit {
  std::optional<double> linear_mps;   ///< Peak TCP speed, m/s (> 0).
  std::optional<double> angular_rps;  ///< Peak TCP angular speed, rad/s (> 0).
};

/// An immutable Mealy machine. Build with BehaviorBuilder or LoadBehavior; then const.
class Behavior {
 public:
  Behavior() = default;

  const std::string& name() const { return name_; }
  const std::vector<std::string>& states() const { return states_; }
  std::size_t initial_state() const { return initial_; }
  bool IsFinal(std::size_t state) const;
  const std::vector<Transition>& transitions() const { return transitions_; }
  /// What a process of this behavior does when a release it makes is unstable.
  const PlacementPolicy& placement_policy() const { return placement_policy_; }
  /// The behavior's `max_speed` (generalization retimes segments to stay within it).
  const SpeedLimit& max_speed() const { return max_speed_; }
  /// Outgoing transitions of a state in declared order (indices into transitions()).
  std::vector<std::size_t> Outgoing(std::size_t state) const;
  /// Index of a state by name, or nullopt.
  std::optional<std::size_t> StateIndex(const std::string& name) const;

  /// Conditions that must be matchable for a process to be created: those of the first
  /// outgoing transition of the initial state.
  const std::vector<Condition>& StartConditions() const;

  /// Checks structural invariants; returns an empty string or the first problem found.
  std::string Validate() const;

 private:
  friend class BehaviorBuilder;
  std::string name_;
  std::vector<std::string> states_;
  std::size_t initial_ = 0;
  std::vector<bool> final_;
  std::vector<Transition> transitions_;
  PlacementPolicy placement_policy_;
  SpeedLimit max_speed_;
};

/// Assembles a Behavior; Build() validates and throws std::invalid_argument on a bad machine.
class BehaviorBuilder {
 public:
  explicit BehaviorBuilder(std::string name);
  /// Adds a state and returns its index.
  std::size_t AddState(const std::string& name, bool is_final = false);
  void SetInitial(std::size_t state);
  void AddTransition(Transition t);
  void SetPlacementPolicy(PlacementPolicy policy);
  void SetMaxSpeed(SpeedLimit limit);
  Behavior Build() &&;

 private:
  Behavior b_;
};

}  // namespace robosched
