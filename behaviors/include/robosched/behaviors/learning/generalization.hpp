#pragma once
/// @file generalization.hpp
/// Reproduction of a learned behavior in a new scene (Sec. 3.2): match the behavior's object
/// conditions to scene objects, build object and transfer frames from them, map each action's
/// segment back to world and blend consecutive segments with a sigmoid weight.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "robosched/behaviors/behavior.hpp"
#include "robosched/behaviors/frame.hpp"
#include "robosched/behaviors/learning/demonstration_io.hpp"

namespace robosched {

/// SegmentToWorld (frame.hpp) as a trajectory: each sample's world pose with its time offset by
/// t0_s and its gripper value, written straight into the result (defined in frame.cpp).
Trajectory SegmentTrajectoryToWorld(const FrameSpec& spec, const Trajectory& segment,
                                    const std::function<Pose(const std::string&)>& pose_of,
                                    double t0_s = 0.0);

}  // namespace robosched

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
  /// Retime each reproduced segment so that its peak linear and angular speed stay within the
  /// limit: `max_speed` where set, else the behavior's `max_speed`, else the demonstrated
  /// segment's own peak (known for object frames and progress transfers; a paper transfer is
  /// only retimed against an explicit limit). Only intervals that would be too fast are slowed.
  bool retime = true;
  SpeedLimit max_speed;
};

/// Documented limits of the quality report (docs/learning.md, "Quality report").
inline constexpr double kMaxStretch = 3.0;      ///< warn when a stretch factor exceeds it
inline constexpr double kHullMarginM = 0.02;    ///< warn when the path leaves the hull by more
inline constexpr double kStraightEpsM = 1e-12;  ///< below: a segment counts as not moving

/// Quality numbers of one reproduced segment (and of the same segment in the demonstration).
struct SegmentQuality {
  std::size_t index = 0;    ///< Position along TransitionPath.
  std::string frame;        ///< "object cube_red", "transfer cube_red -> bin_red (progress)".
  std::size_t samples = 0;  ///< Samples of the segment, both boundary samples included.
  double length_m = 0.0;    ///< Path length.
  double duration_s = 0.0;
  double peak_speed_mps = 0.0;
  double peak_angular_speed_rps = 0.0;
  double peak_acceleration_mps2 = 0.0;
  /// Distance between the segment's end points over the demonstration's (1 for object frames).
  double stretch = 1.0;
  /// Worst distance of a sample from the straight line between the segment's end points (the
  /// convex hull of its end points), m.
  double max_deviation_m = 0.0;
  double demo_length_m = 0.0;
  double demo_duration_s = 0.0;
  double demo_peak_speed_mps = 0.0;
  double demo_max_deviation_m = 0.0;
};

/// Per-segment numbers and the warnings of one reproduction.
struct QualityReport {
  std::vector<SegmentQuality> segments;
  std::vector<std::string> warnings;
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

/// Maps one action's samples to world with the frame its spec names in `poses`
/// (SegmentToWorld); times offset by t0_s.
Trajectory ActionToWorld(const Action& action, const FramePoses& poses, double t0_s = 0.0);

/// The whole reproduced trajectory along TransitionPath, blended. Samples shared by consecutive
/// actions (last of one = first of the next, same time) appear once; sample times are the
/// demonstration's (each action's relative times offset by the previous action's end).
Trajectory Reproduce(const Behavior& behavior, const FramePoses& poses,
                     const GeneralizeOptions& options = {});

/// The reproduction in `poses` measured against the reproduction in `demo_poses` (the
/// demonstration's scene), segment by segment, with a warning for every stretch factor beyond
/// kMaxStretch (or below 1 / kMaxStretch) and every segment whose path leaves the hull of its end
/// points by more than kHullMarginM beyond the demonstration's own deviation.
QualityReport AssessReproduction(const Behavior& behavior, const FramePoses& poses,
                                 const FramePoses& demo_poses,
                                 const GeneralizeOptions& options = {});

/// The report as JSON (one object: "segments" array, "warnings" array; SI units in the keys).
std::string QualityReportJson(const QualityReport& report);
/// One line per segment, then "warning: ..." lines.
std::string DescribeQuality(const QualityReport& report);

/// The behavior with every transfer segment re-expressed in `representation`, using the
/// demonstration scene `demo_poses` (each transfer is mapped to world there and expressed in the
/// other representation's frame). Object-frame segments are unchanged.
Behavior ConvertTransfers(const Behavior& behavior, const FramePoses& demo_poses,
                          TransferRepresentation representation);

/// MatchScene + Reproduce.
Trajectory Generalize(const Behavior& behavior, const Scene& scene,
                      const GeneralizeOptions& options = {}, const Scene* demo_scene = nullptr);

/// The blend weight of the side being corrected at normalised distance tau from the boundary:
/// 1 at tau = 0, 0 for tau >= 1, a normalised logistic in between.
double BlendWeight(double tau, double steepness);

}  // namespace robosched::learning
