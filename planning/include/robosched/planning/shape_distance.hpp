#pragma once
/// @file shape_distance.hpp
/// Collision shapes and their distances: the exact distance (FCL) and the analytic lower
/// bound the continuous check steps with (the bound and its proof: docs/planning.md,
/// "Continuous collision checking").

#include <Eigen/Geometry>
#include <memory>
#include <stdexcept>

#include "robosched/planning/robot_model.hpp"

namespace robosched::planning {

/// Bad scene input (duplicate or unknown id, bad shape) or a start state in collision.
struct CollisionSceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Shape helpers. The pose is the shape's frame (box centre; cylinder centre, axis along z).
Geometry BoxShape(const Eigen::Vector3d& size_m,
                  const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
Geometry CylinderShape(double radius_m, double length_m,
                       const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
Geometry SphereShape(double radius_m,
                     const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
Geometry MeshShape(std::shared_ptr<const TriangleMesh> mesh,
                   const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());

/// Exact distance (FCL) of two shapes, each placed at its `origin`; <= 0 when touching.
/// Throws CollisionSceneError on an invalid shape.
double ShapeDistance(const Geometry& a, const Geometry& b);
/// The analytic lower bound of ShapeDistance(a, b) used by the continuous check (meshes
/// count as their bounding box). Never larger than the true distance.
double ShapeDistanceLowerBound(const Geometry& a, const Geometry& b);

}  // namespace robosched::planning
