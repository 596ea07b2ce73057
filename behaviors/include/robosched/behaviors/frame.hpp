#pragma once
/// @file frame.hpp
/// Reference frames of actions (Sec. 3.2): world, object frames and transfer frames.

#include <functional>
#include <string>
#include <vector>

#include "robosched/behaviors/pose.hpp"
#include "robosched/behaviors/trajectory.hpp"

namespace robosched {

/// An affine frame: origin plus three axes as the columns of `axes`. Object frames are rigid
/// (orthonormal axes); a transfer frame's x axis is not normalised, so a trajectory expressed
/// in it stretches with the distance between its two objects.
struct Frame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  ///< Rotation part (unit axes).

  /// The rigid frame of a pose.
  static Frame FromPose(const Pose& pose);
  /// Maps a pose given in world coordinates into this frame: fM_world <T>_world.
  Pose ToFrame(const Pose& world) const;
  /// Maps a pose given in this frame back to world coordinates.
  Pose ToWorld(const Pose& local) const;
};

/// Builds the transfer frame between a preceding frame with origin `o_p` and hull radius `d_p`
/// and a subsequent frame with origin `o_s` and hull radius `d_s`: origin at the point where
/// the segment o_p -> o_s leaves the preceding hull, x axis to where it enters the subsequent
/// hull (not normalised), z the unit vector orthogonal to x closest to `up`, y = z cross x.
/// When x is (nearly) parallel to `up`, z is taken from the world x axis instead.
/// When the hulls overlap, x degenerates to a tiny vector along o_p -> o_s of length 1e-6 m.
Frame TransferFrame(const Eigen::Vector3d& o_p, double d_p, const Eigen::Vector3d& o_s, double d_s,
                    const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

/// The rigid frame of a progress transfer: origin `exit`, x the unit vector to `entry`, z the
/// unit vector orthogonal to x closest to `up` (world x axis when x is parallel to `up`),
/// y = z cross x. When exit and entry (nearly, 1e-9 m) coincide, x is taken along `fallback`
/// (made horizontal when it can be), else the world x axis.
Frame ProgressFrame(const Eigen::Vector3d& exit, const Eigen::Vector3d& entry,
                    const Eigen::Vector3d& fallback = Eigen::Vector3d::UnitX(),
                    const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

/// How a transfer segment is represented (docs/learning.md, "Transfer representations").
enum class TransferRepresentation {
  /// The paper's frame (TransferFrame): samples are affine coordinates in a frame whose x axis
  /// spans the two hull cut points on the centre line, so every coordinate along x stretches
  /// with the gap between the hulls.
  kPaper,
  /// Arc-length progress between the demonstrated exit and entry points: samples are stored in
  /// the rigid ProgressFrame of the demo's exit and entry points; in a new scene only the
  /// progress along the path is stretched (or shrunk) to the new exit-entry distance, lateral
  /// and vertical offsets stay in metres.
  kProgress,
};
/// "paper", "progress".
const char* ToString(TransferRepresentation r);

/// What an action's frame is built from; the refs name conditions of the transition.
struct FrameSpec {
  enum class Kind { kWorld, kObject, kTransfer };
  Kind kind = Kind::kWorld;
  std::string from;          ///< kObject: the object; kTransfer: the preceding object.
  std::string to;            ///< kTransfer: the subsequent object.
  double from_hull_m = 0.0;  ///< kTransfer: hull radius d_max of the preceding frame.
  double to_hull_m = 0.0;    ///< kTransfer: hull radius d_max of the subsequent frame.
  /// kTransfer: representation of the samples (behavior files without it: kPaper).
  TransferRepresentation transfer = TransferRepresentation::kPaper;
  /// kProgress: the demonstrated exit point in the rigid frame of `from`, m.
  Eigen::Vector3d exit = Eigen::Vector3d::Zero();
  /// kProgress: the demonstrated entry point in the rigid frame of `to`, m.
  Eigen::Vector3d entry = Eigen::Vector3d::Zero();
  /// kProgress: the demonstrated exit-entry distance L, m.
  double length_m = 0.0;
};

/// Builds the frame an action's spec names from the world pose of each ref: object frames are
/// the rigid frame of the pose, paper transfer frames TransferFrame of the two origins with the
/// spec's hull radii, progress transfer frames ProgressFrame of the exit and entry points mapped
/// with their objects' frames, world the identity. `pose_of` may throw for a ref it does not know.
Frame BuildFrame(const FrameSpec& spec, const std::function<Pose(const std::string&)>& pose_of);

/// The exit-entry distance L' of a progress transfer in the scene `pose_of` describes, m.
double ProgressLength(const FrameSpec& spec,
                      const std::function<Pose(const std::string&)>& pose_of);

/// Arc-length progress u_j in [0, 1] of each sample of a segment (0 at the first, 1 at the
/// last; j / (n - 1) when the segment does not move; {0} for one sample).
std::vector<double> ArcLengthProgress(const Trajectory& segment);

/// The world poses of an action's samples (`segment`, in the frame `spec` names). For every kind
/// but a progress transfer this is frame.ToWorld of each sample. A progress transfer with new
/// exit-entry distance L' maps (x, y, z) at arc-length progress u to (x + u (L' - L), y, z) in
/// its new ProgressFrame: identity when L' = L, equivariant under rigid motions of the scene.
std::vector<Pose> SegmentToWorld(const FrameSpec& spec, const Trajectory& segment,
                                 const std::function<Pose(const std::string&)>& pose_of);

}  // namespace robosched
