#pragma once
/// @file shape_bounds.hpp
/// Internal to robosched::planning: one collision shape as the scene checks it (FCL
/// geometry, bounding box, enclosing capsule) and the distance bounds of two placed shapes
/// (docs/planning.md, "Continuous collision checking").

#include <fcl/geometry/collision_geometry.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "robosched/planning/shape_distance.hpp"

namespace robosched::planning::collision {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Safety margin subtracted from the analytic lower bounds: covers floating-point rounding of
/// their few dozen operations (relative error ~1e-15 on metre-sized inputs).
constexpr double kBoundSlackM = 1e-9;

/// One shape in the frame of whatever drives it (a link, or the world for obstacles).
struct Part {
  std::shared_ptr<const fcl::CollisionGeometryd> geometry;
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
  Eigen::Vector3d box_center = Eigen::Vector3d::Zero();  ///< Bounding box in the shape frame.
  Eigen::Vector3d box_half = Eigen::Vector3d::Zero();
  double radius = 0.0;  ///< Largest distance of a shape point from the driving frame's origin.
  /// Enclosing capsule (cylinders, spheres): every shape point lies within `cap_radius` of
  /// the segment from -cap_half to +cap_half along the shape frame's z axis.
  bool capsule = false;
  double cap_half = 0.0, cap_radius = 0.0;
  // World state, updated per query (scratch of the const queries).
  mutable fcl::Transform3d world = fcl::Transform3d::Identity();
  mutable Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();

  /// Places the part at `frame * local` and updates its world-frame bounding box.
  void Place(const Eigen::Isometry3d& frame) const {
    world = frame * local;
    UpdateBox();
  }
  /// The world-frame axis-aligned box of the shape's local bounding box at `world`.
  void UpdateBox() const {
    const Eigen::Vector3d c = world * box_center;
    const Eigen::Vector3d h = world.linear().cwiseAbs() * box_half;
    lo = c - h;
    hi = c + h;
  }
};

/// Gap between two axis-aligned boxes (members lo, hi); 0 when they overlap.
template <typename A, typename B>
double BoxGap(const A& a, const B& b) {
  double sq = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double g = std::max(a.lo[i] - b.hi[i], b.lo[i] - a.hi[i]);
    if (g > 0.0) sq += g * g;
  }
  return std::sqrt(sq);
}

template <typename A, typename B>
bool BoxesOverlap(const A& a, const B& b) {
  return a.lo.x() <= b.hi.x() && b.lo.x() <= a.hi.x() && a.lo.y() <= b.hi.y() &&
         b.lo.y() <= a.hi.y() && a.lo.z() <= b.hi.z() && b.lo.z() <= a.hi.z();
}

/// FCL geometry and bounds of one shape; `origin` is the shape's pose in the driving frame.
/// Throws CollisionSceneError naming `what` on an invalid shape.
Part MakePart(const Geometry& g, const Eigen::Isometry3d& origin, const std::string& what);
/// Lower bound of the distance of two placed parts: the largest of the oriented-box,
/// capsule-box and capsule-capsule bounds, minus kBoundSlackM.
double PartLowerBound(const Part& a, const Part& b);
/// PartLowerBound(a, b) > gap, evaluating its bounds cheapest first and stopping at the first
/// that proves it (the boolean pretest of the narrowphase).
bool PartsApart(const Part& a, const Part& b, double gap);
/// Exact distance of two placed parts (FCL; <= 0 when touching).
double ExactDistance(const Part& a, const Part& b);
/// Throws CollisionSceneError when `pose` has a non-finite entry.
void CheckFinite(const Eigen::Isometry3d& pose, const std::string& what);

}  // namespace robosched::planning::collision
