// Object frames and transfer frames (Sec. 3.2; PAPER-NOTES "Transfer frames").

#include "robosched/behaviors/frame.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace robosched {
namespace {

constexpr double kEps = 1e-12;

void ExpectNear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double eps = kEps) {
  EXPECT_NEAR(a.x(), b.x(), eps);
  EXPECT_NEAR(a.y(), b.y(), eps);
  EXPECT_NEAR(a.z(), b.z(), eps);
}

TEST(Frame, ObjectFrameMapsToAndFromWorld) {
  // A frame at (1, 2, 0) rotated 90 degrees about z: its x axis is world y.
  const Pose object = Pose::FromWxyz({1, 2, 0}, std::cos(M_PI / 4), 0, 0, std::sin(M_PI / 4));
  const Frame f = Frame::FromPose(object);
  Pose local;
  local.position = {0.5, 0, 0.1};
  const Pose world = f.ToWorld(local);
  ExpectNear(world.position, {1.0, 2.5, 0.1});
  const Pose back = f.ToFrame(world);
  ExpectNear(back.position, local.position);
  EXPECT_NEAR(back.orientation.angularDistance(local.orientation), 0.0, 1e-9);
  // Orientations are rotated by the frame's rotation.
  EXPECT_NEAR(world.orientation.angularDistance(object.orientation), 0.0, 1e-9);
}

TEST(TransferFrame, OriginAtHullExitAndXNotNormalised) {
  const Eigen::Vector3d op(0, 0, 0), os(1, 0, 0);
  const Frame f = TransferFrame(op, 0.1, os, 0.2);
  ExpectNear(f.origin, {0.1, 0, 0});       // leaves the preceding hull
  ExpectNear(f.axes.col(0), {0.7, 0, 0});  // to where it enters the subsequent hull
  ExpectNear(f.axes.col(2), {0, 0, 1});    // z: unit, orthogonal to x, closest to up
  ExpectNear(f.axes.col(1), {0, 1, 0});    // right-handed
  // A transfer trajectory stretches with the distance: local x = 1 is the subsequent hull.
  Pose local;
  local.position = {1, 0, 0};
  ExpectNear(f.ToWorld(local).position, {0.8, 0, 0});
  // Doubling the distance doubles the stretch but keeps unit y and z.
  const Frame g = TransferFrame(op, 0.1, {2, 0, 0}, 0.2);
  ExpectNear(g.axes.col(0), {1.7, 0, 0});
  EXPECT_NEAR(g.axes.col(1).norm(), 1.0, kEps);
  EXPECT_NEAR(g.axes.col(2).norm(), 1.0, kEps);
}

TEST(TransferFrame, ZIsClosestToUpWhenRising) {
  // A rising segment: z must be orthogonal to x, unit, with a positive up component, and
  // the frame must be right-handed.
  const Frame f = TransferFrame({0, 0, 0}, 0.0, {1, 0, 1}, 0.0);
  const Eigen::Vector3d x = f.axes.col(0), y = f.axes.col(1), z = f.axes.col(2);
  ExpectNear(x, {1, 0, 1});
  EXPECT_NEAR(x.dot(z), 0.0, kEps);
  EXPECT_NEAR(z.norm(), 1.0, kEps);
  ExpectNear(z, Eigen::Vector3d(-1, 0, 1) / std::sqrt(2.0));
  ExpectNear(x.normalized().cross(y), z);
}

TEST(TransferFrame, VerticalSegmentFallsBackToAnotherAxis) {
  const Frame f = TransferFrame({0, 0, 0}, 0.0, {0, 0, 1}, 0.0);
  const Eigen::Vector3d x = f.axes.col(0), y = f.axes.col(1), z = f.axes.col(2);
  ASSERT_TRUE(std::isfinite(z.norm()));
  EXPECT_NEAR(z.norm(), 1.0, kEps);
  EXPECT_NEAR(y.norm(), 1.0, kEps);
  EXPECT_NEAR(x.dot(z), 0.0, kEps);
  EXPECT_NEAR(x.dot(y), 0.0, kEps);
}

TEST(TransferFrame, OverlappingHullsDegenerateToTinyX) {
  const Frame f = TransferFrame({0, 0, 0}, 0.6, {1, 0, 0}, 0.6);
  ExpectNear(f.axes.col(0), {1e-6, 0, 0}, 1e-15);
  EXPECT_TRUE(std::isfinite(f.axes.determinant()));
}

TEST(TransferFrame, RotationPartIsTheUnitAxes) {
  const Frame f = TransferFrame({0.1, 0.2, 0.0}, 0.05, {0.6, -0.3, 0.2}, 0.1);
  const Eigen::Matrix3d r = f.rotation.toRotationMatrix();
  ExpectNear(r.col(0), f.axes.col(0).normalized(), 1e-9);
  ExpectNear(r.col(1), f.axes.col(1), 1e-9);
  ExpectNear(r.col(2), f.axes.col(2), 1e-9);
  // Round trip through a non-rigid frame.
  Pose local;
  local.position = {0.3, -0.2, 0.4};
  ExpectNear(f.ToFrame(f.ToWorld(local)).position, local.position, 1e-9);
}

}  // namespace
}  // namespace robosched
