#pragma once
/// @file frame.hpp
/// Reference frames of actions (Sec. 3.2): world, object frames and transfer frames.

#include <functional>
#include <string>

#include "robosched/behaviors/pose.hpp"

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

/// What an action's frame is built from; the refs name conditions of the transition.
struct FrameSpec {
  enum class Kind { kWorld, kObject, kTransfer };
  Kind kind = Kind::kWorld;
  std::string from;          ///< kObject: the object; kTransfer: the preceding object.
  std::string to;            ///< kTransfer: the subsequent object.
  double from_hull_m = 0.0;  ///< kTransfer: hull radius d_max of the preceding frame.
  double to_hull_m = 0.0;    ///< kTransfer: hull radius d_max of the subsequent frame.
};

/// Builds the frame an action's spec names from the world pose of each ref: object frames are
/// the rigid frame of the pose, transfer frames TransferFrame of the two origins with the spec's
/// hull radii, world the identity. `pose_of` may throw for a ref it does not know.
Frame BuildFrame(const FrameSpec& spec, const std::function<Pose(const std::string&)>& pose_of);

}  // namespace robosched
