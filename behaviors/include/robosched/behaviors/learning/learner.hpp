#pragma once
/// @file learner.hpp
/// Single-shot learning: demonstration + scene -> segments in frames -> Behavior (Sec. 3).

#include <string>
#include <vector>

#include "robosched/behaviors/behavior.hpp"
#include "robosched/behaviors/learning/demonstration_io.hpp"
#include "robosched/behaviors/learning/segmentation.hpp"

namespace robosched::learning {

/// Ref (and resource type) of the robot arm: the frame of the initial TCP pose.
inline constexpr const char* kArmRef = "arm";
/// Ref (and resource type) of the gripper.
inline constexpr const char* kGripperRef = "gripper";

struct LearnOptions {
  std::string name = "learned";                ///< Behavior name (also the applied-count key).
  const DistanceFunction* distance = nullptr;  ///< nullptr: EuclideanDistance.
  double gripper_threshold = 0.5;  ///< gripper crossing it upwards = close, downwards = open.
  /// Put the conditions of every object the behavior uses on its first transition too, so the
  /// objects are bound when the process is created (its start conditions name them).
  bool bind_all_objects_at_start = true;
  /// Representation of the transfer segments (docs/learning.md, "Transfer representations").
  TransferRepresentation transfer = TransferRepresentation::kProgress;
};

/// Everything learning produced, for inspection and plots.
struct LearnedDemonstration {
  std::vector<ReferenceFrame> frames;  ///< f_0..f_{m-1}: objects in scene order, then "arm".
  Segmentation segmentation;
  std::vector<std::string> object_refs;  ///< Object ids used by the behavior.
  std::vector<std::string> grasped;      ///< Object ids closed on (carry applied at_most 0).
  Behavior behavior;
  /// What the behavior will not do as the demonstrator may think (still usable), one sentence
  /// each: no gripper events, a close outside the object's hull, a grasp never released.
  std::vector<std::string> warnings;
};

/// The reference frames of a scene: each object's initial pose (d_max = hull_radius_m) in scene
/// order, then the initial TCP pose as frame "arm" (d_max = tcp_hull_radius_m).
std::vector<ReferenceFrame> BuildReferenceFrames(const Scene& scene);

/// Segments the demonstration, expresses each segment in its frame and builds the behavior:
/// one state per segment plus a final state, one transition per segment.
/// Throws std::invalid_argument when the demonstration cannot be segmented or cannot be learned
/// as the demonstrator thinks: it never comes within any object's hull, or the gripper closes
/// farther than twice the hull radius from every object (it would grasp nothing).
LearnedDemonstration Learn(const Trajectory& demo, const Scene& scene,
                           const LearnOptions& options = {});

/// Learn(...).behavior with default options, the given name and transfer representation.
Behavior LearnBehavior(const Trajectory& demo, const Scene& scene, const std::string& name,
                       TransferRepresentation transfer = TransferRepresentation::kProgress);

/// Reads `<task_dir>/demo.csv` and `<task_dir>/scene.yaml` and learns a behavior named `name`
/// (e.g. LearnTask(".../experiments/demos/pick_red", "pick_red")). Throws InputError on bad
/// files (file and line/field named), std::invalid_argument when learning fails.
Behavior LearnTask(const std::string& task_dir, const std::string& name,
                   TransferRepresentation transfer = TransferRepresentation::kProgress);

/// One line per segment: index, sample range, kind, frame(s) and object ids.
std::string DescribeSegments(const LearnedDemonstration& learned, const Trajectory& demo);

}  // namespace robosched::learning
