#include "robosched/behaviors/frame.hpp"

#include <cmath>

namespace robosched {

Frame Frame::FromPose(const Pose& pose) {
  Frame f;
  f.origin = pose.position;
  f.rotation = pose.orientation.normalized();
  f.axes = f.rotation.toRotationMatrix();
  return f;
}

Pose Frame::ToFrame(const Pose& world) const {
  Pose local;
  local.position = axes.inverse() * (world.position - origin);
  local.orientation = (rotation.conjugate() * world.orientation).normalized();
  return local;
}

Pose Frame::ToWorld(const Pose& local) const {
  Pose world;
  world.position = origin + axes * local.position;
  world.orientation = (rotation * local.orientation).normalized();
  return world;
}

Frame TransferFrame(const Eigen::Vector3d& o_p, double d_p, const Eigen::Vector3d& o_s, double d_s,
                    const Eigen::Vector3d& up) {
  constexpr double kMinLength = 1e-6;
  Eigen::Vector3d dir = o_s - o_p;
  const double dist = dir.norm();
  dir = dist > 0.0 ? Eigen::Vector3d(dir / dist) : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d p_cut_p = o_p + d_p * dir;
  const Eigen::Vector3d p_cut_s = o_s - d_s * dir;
  Eigen::Vector3d x = p_cut_s - p_cut_p;
  if (x.dot(dir) < kMinLength) x = kMinLength * dir;  // overlapping hulls
  const Eigen::Vector3d x_unit = x.normalized();
  const Eigen::Vector3d up_unit = up.normalized();
  Eigen::Vector3d z = up_unit - up_unit.dot(x_unit) * x_unit;
  if (z.norm() < 1e-9) {
    // x parallel to gravity: take the world x axis (or y) projected orthogonal to x.
    Eigen::Vector3d ref = std::abs(x_unit.dot(Eigen::Vector3d::UnitX())) < 0.9
                              ? Eigen::Vector3d::UnitX()
                              : Eigen::Vector3d::UnitY();
    z = ref - ref.dot(x_unit) * x_unit;
  }
  z.normalize();
  const Eigen::Vector3d y = z.cross(x_unit);
  Frame f;
  f.origin = p_cut_p;
  f.axes.col(0) = x;
  f.axes.col(1) = y;
  f.axes.col(2) = z;
  Eigen::Matrix3d r;
  r.col(0) = x_unit;
  r.col(1) = y;
  r.col(2) = z;
  f.rotation = Eigen::Quaterniond(r).normalized();
  return f;
}

Frame BuildFrame(const FrameSpec& spec, const std::function<Pose(const std::string&)>& pose_of) {
  switch (spec.kind) {
    case FrameSpec::Kind::kWorld:
      return Frame{};
    case FrameSpec::Kind::kObject:
      return Frame::FromPose(pose_of(spec.from));
    case FrameSpec::Kind::kTransfer:
      return TransferFrame(pose_of(spec.from).position, spec.from_hull_m, pose_of(spec.to).position,
                           spec.to_hull_m);
  }
  return Frame{};
}

}  // namespace robosched
