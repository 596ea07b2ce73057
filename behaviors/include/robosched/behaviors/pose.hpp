#pragma once
/// @file pose.hpp
/// Rigid poses of tool, objects and frames. Positions are in metres; orientations are unit
/// quaternions stored by Eigen and written everywhere in robosched as (w, x, y, z).

#include <Eigen/Geometry>

namespace robosched {

/// A rigid transform: position in metres and orientation as a unit quaternion. Copyable value.
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();

  /// The identity pose.
  static Pose Identity() { return {}; }
  /// Builds a pose from a position and a (w, x, y, z) quaternion; the quaternion is normalised.
  static Pose FromWxyz(const Eigen::Vector3d& p, double w, double x, double y, double z);

  /// this * other: other expressed in this frame, mapped to this frame's parent.
  Pose operator*(const Pose& other) const;
  /// The inverse transform.
  Pose Inverse() const;
  /// The same transform as an Eigen isometry (for kinematics and collision libraries).
  Eigen::Isometry3d ToIsometry() const {
    Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
    iso.translate(position);
    iso.rotate(orientation);
    return iso;
  }
  /// Maps a point given in this frame to the parent frame.
  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const { return position + orientation * p; }
};

/// Euclidean distance between two positions, metres.
double TranslationDistance(const Pose& a, const Pose& b);
/// Rotation angle between two orientations, radians in [0, pi].
double RotationDistance(const Pose& a, const Pose& b);
/// Linear interpolation of position and slerp of orientation, s in [0, 1].
Pose Interpolate(const Pose& a, const Pose& b, double s);
/// Rotation about the world z axis by yaw radians.
Eigen::Quaterniond YawRotation(double yaw_rad);

}  // namespace robosched
