#include "robosched/behaviors/pose.hpp"

#include <algorithm>
#include <cmath>

namespace robosched {

Pose Pose::FromWxyz(const Eigen::Vector3d& p, double w, double x, double y, double z) {
  Pose pose;
  pose.position = p;
  pose.orientation = Eigen::Quaterniond(w, x, y, z).normalized();
  return pose;
}

Pose Pose::operator*(const Pose& other) const {
  Pose out;
  out.position = position + orientation * other.position;
  out.orientation = (orientation * other.orientation).normalized();
  return out;
}

Pose Pose::Inverse() const {
  Pose out;
  out.orientation = orientation.conjugate();
  out.position = -(out.orientation * position);
  return out;
}

double TranslationDistance(const Pose& a, const Pose& b) {
  return (a.position - b.position).norm();
}

double RotationDistance(const Pose& a, const Pose& b) {
  const double d = std::abs(a.orientation.dot(b.orientation));
  return 2.0 * std::acos(std::min(1.0, d));
}

Pose Interpolate(const Pose& a, const Pose& b, double s) {
  Pose out;
  out.position = a.position + s * (b.position - a.position);
  out.orientation = a.orientation.slerp(s, b.orientation).normalized();
  return out;
}

Eigen::Quaterniond YawRotation(double yaw_rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
}

}  // namespace robosched
