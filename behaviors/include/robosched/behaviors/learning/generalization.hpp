#pragma once
/// @file generalization.hpp
/// Reproduction of a learned behavior in a new scene (Sec. 3.2): match the behavior's object
/// conditions to scene objects, build object and transfer frames from them, map each action's
/// segment back to world and blend consecutive segments with a sigmoid weight.

#include <map>
#include <string>
#include <vector>

#include "robosched/behaviors/behavior.hpp"
#include "robosched/behaviors/frame.hpp"
#include "robosched/behaviors/learning/demonstration_io.hpp"

namespace robosched::learning {

/// World pose of the resource bound to each condition ref ("arm": the home / start TCP pose).
using FramePoses = std::map<std::string, Pose>;

/// Blending between consecutive segments.
struct GeneralizeOptions {
  /// Length of the blend window, seconds. Where an object-frame segment meets a transfer segment
  /// the window lies on the transfer side only (object-frame segments are reproduced exactly);
  /// between two segments of the same kind it lies on both sides. Clamped to half a segment's
  /// duration. 0 disables blending (segments are concatenated as mapped).
  double blend_window_s = 0.5;
  /// Steepness k of the logistic 1 / (1 + exp(-k (tau - 1/2))) over the normalised window tau.
  double sigmoid_steepness = 10.0;
};

/// The result of matching a behavior's conditions to a scene.
struct SceneMatch {
  FramePoses poses;                              ///< ref -> pose (incl. "arm").
  std::map<std::string, std::string> object_of;  ///< ref -> id of the matched scene object.
};

/// The frame of an action from the poses of its refs (object: rigid frame of the pose; transfer:
/// TransferFrame of the two origins with the spec's hull radii; world: identity).
/// Throws std::invalid_argument naming a ref missing from `poses`.
Frame BuildFrame(const FrameSpec& spec, const FramePoses& poses);

/// The transitions followed from the initial state (first outgoing transition of each state)
/// until a final state; throws std::invalid_argument on a cycle or a dead end.
std::vector<std::size_t> TransitionPath(const Behavior& behavior);

/// Matches every object ref of the behavior (conditions other than arm/gripper) to a distinct
/// scene object satisfying all conditions on that ref (type, features, applied counts).
/// Tie-break: nearest to the demo pose of the ref when `demo_scene` knows it, otherwise an
/// object whose id equals the ref first; then by id. "arm" is bound to scene.tcp_start.
/// Throws std::runtime_error naming the missing object and what it must be.
SceneMatch MatchScene(const Behavior& behavior, const Scene& scene,
                      const Scene* demo_scene = nullptr);

/// Maps one action's samples to world with `frame`; times offset by t0_s.
Trajectory ActionToWorld(const Action& action, const Frame& frame, double t0_s = 0.0);

/// The whole reproduced trajectory along TransitionPath, blended. Samples shared by consecutive
/// actions (last of one = first of the next, same time) appear once; sample times are the
/// demonstration's (each action's relative times offset by the previous action's end).
Trajectory Reproduce(const Behavior& behavior, const FramePoses& poses,
                     const GeneralizeOptions& options = {});

/// MatchScene + Reproduce.
Trajectory Generalize(const Behavior& behavior, const Scene& scene,
                      const GeneralizeOptions& options = {}, const Scene* demo_scene = nullptr);

/// The blend weight of the side being corrected at normalised distance tau from the boundary:
/// 1 at tau = 0, 0 for tau >= 1, a normalised logistic in between.
double BlendWeight(double tau, double steepness);

}  // namespace robosched::learning
