#include "robosched/sim/layout_warnings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "robosched/sim/engine/placement_adapter.hpp"

namespace robosched {
namespace {

/// An oriented box: centre, axes (columns) and half extents.
struct Box {
  std::string id;
  Eigen::Vector3d centre;
  Eigen::Matrix3d axes;
  Eigen::Vector3d half;
};

/// Shapes that merely touch (a cube resting against a wall) are not reported.
constexpr double kTouchM = 1e-3;

Box MakeBox(const std::string& id, const Pose& pose, const Eigen::Vector3d& size) {
  return {id, pose.position, pose.orientation.toRotationMatrix(),
          (size / 2.0 - Eigen::Vector3d::Constant(kTouchM)).cwiseMax(0.0)};
}

/// Separating-axis test of two oriented boxes (the 15 axes of Gottschalk et al., OBBTree).
bool Overlap(const Box& a, const Box& b) {
  const Eigen::Vector3d d = b.centre - a.centre;
  std::array<Eigen::Vector3d, 15> axes;
  int n = 0;
  for (int i = 0; i < 3; ++i) axes[static_cast<std::size_t>(n++)] = a.axes.col(i);
  for (int i = 0; i < 3; ++i) axes[static_cast<std::size_t>(n++)] = b.axes.col(i);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      axes[static_cast<std::size_t>(n++)] = a.axes.col(i).cross(b.axes.col(j));
  }
  for (const Eigen::Vector3d& axis : axes) {
    if (axis.squaredNorm() < 1e-12) continue;  // parallel edges: covered by the face axes
    const Eigen::Vector3d u = axis.normalized();
    double ra = 0.0, rb = 0.0;
    for (int i = 0; i < 3; ++i) {
      ra += a.half[i] * std::abs(a.axes.col(i).dot(u));
      rb += b.half[i] * std::abs(b.axes.col(i).dot(u));
    }
    if (std::abs(d.dot(u)) > ra + rb) return false;
  }
  return true;
}

}  // namespace

std::vector<std::string> LayoutWarnings(const Scenario& sc) {
  std::vector<std::string> out;
  std::vector<Box> obstacles;
  for (const auto& o : sc.workcell.obstacles) obstacles.push_back(MakeBox(o.id, o.pose, o.size_m));
  for (const auto& o : sc.objects) {
    const Box box = MakeBox(o.resource.id, o.resource.pose, o.resource.size_m);
    for (const auto& ob : obstacles) {
      if (Overlap(ob, box)) {
        out.push_back(fmt::format(
            "obstacle '{}' overlaps {} '{}': the robot cannot reach into it", ob.id,
            engine::PlacementAdapter::IsContainer(o.resource) ? "bin" : "object", o.resource.id));
      }
    }
  }
  for (std::size_t i = 0; i < sc.objects.size(); ++i) {
    const auto& a = sc.objects[i];
    if (a.arrival_s > 0.0) continue;
    for (std::size_t j = i + 1; j < sc.objects.size(); ++j) {
      const auto& b = sc.objects[j];
      if (b.arrival_s > 0.0) continue;
      // A part inside a bin overlaps the bin's box by design.
      if (engine::PlacementAdapter::IsContainer(a.resource) ||
          engine::PlacementAdapter::IsContainer(b.resource))
        continue;
      if (Overlap(MakeBox(a.resource.id, a.resource.pose, a.resource.size_m),
                  MakeBox(b.resource.id, b.resource.pose, b.resource.size_m))) {
        out.push_back(
            fmt::format("objects '{}' and '{}' overlap at t = 0", a.resource.id, b.resource.id));
      }
    }
  }
  // A deposited object may be any object that is not a container.
  const ScenarioObject* largest = nullptr;
  double largest_m = 0.0;
  for (const auto& o : sc.objects) {
    if (engine::PlacementAdapter::IsContainer(o.resource)) continue;
    const double across = o.resource.size_m.head<2>().maxCoeff();
    if (across > largest_m) {
      largest_m = across;
      largest = &o;
    }
  }
  for (const auto& a : sc.deploy_areas) {
    if (largest == nullptr || a.slots < 2 || a.pitch_m >= largest_m) continue;
    out.push_back(fmt::format(
        "deploy area '{}': its slots are {:.3f} m apart, narrower than '{}' ({:.3f} m across): "
        "an object deposited there touches its neighbours (pitch_m >= {:.3f})",
        a.id, a.pitch_m, largest->resource.id, largest_m, largest_m));
  }
  return out;
}

}  // namespace robosched
