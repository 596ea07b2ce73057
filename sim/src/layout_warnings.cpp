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

/// The space a deposit may take in each slot of `area`: a box as large as every object that may
/// be deposited (per axis), at the slot pose, or resting on the area's surface_z_m when given.
class SlotBoxes {
 public:
  SlotBoxes(const DeployArea& area, const Eigen::Vector3d& size) : area_(area), size_(size) {
    if (area.surface_z_m) {
      const Pose turned{Eigen::Vector3d::Zero(), area.pose.orientation};
      lift_ =
          *area.surface_z_m - ShapeZRange(Shape::Box(size), turned).first - area.pose.position.z();
    }
  }
  Box Slot(int k) const { return At(area_.SlotPose(k), size_); }
  /// Every slot of the row together.
  Box Row() const {
    const double span = area_.pitch_m * (area_.slots - 1);
    Pose centre = area_.pose;
    centre.position = area_.pose.Apply(Eigen::Vector3d(span / 2.0, 0.0, 0.0));
    return At(centre, size_ + Eigen::Vector3d(span, 0.0, 0.0));
  }

 private:
  Box At(Pose p, const Eigen::Vector3d& size) const {
    p.position.z() += lift_;
    return MakeBox(area_.id, p, size);
  }
  const DeployArea& area_;
  Eigen::Vector3d size_;
  double lift_ = 0.0;
};

/// Deploy slots off the table, slots that overlap an obstacle or an object present at t = 0,
/// and slots of two areas that overlap (the areas may lie anywhere in the workcell).
void DeploySlotWarnings(const Scenario& sc, std::vector<std::string>& out) {
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  for (const auto& o : sc.objects) {
    if (!engine::PlacementAdapter::IsContainer(o.resource)) size = size.cwiseMax(o.resource.size_m);
  }
  std::vector<SlotBoxes> areas;
  for (const auto& a : sc.deploy_areas) areas.emplace_back(a, size);
  for (std::size_t ai = 0; ai < sc.deploy_areas.size(); ++ai) {
    const DeployArea& a = sc.deploy_areas[ai];
    if (const auto& t = sc.workcell.table) {
      int off = 0, first = -1;
      for (int k = 0; k < a.slots; ++k) {
        const Eigen::Vector3d d =
            t->pose.orientation.inverse() * (a.SlotPose(k).position - t->pose.position);
        if (std::abs(d.x()) <= t->size_m.x() / 2.0 && std::abs(d.y()) <= t->size_m.y() / 2.0)
          continue;
        if (off++ == 0) first = k;
      }
      if (off > 0) {
        const Eigen::Vector3d p = a.SlotPose(first).position;
        out.push_back(fmt::format(
            "deploy area '{}': {} of its {} slots lie off the table (the first, slot {}, at "
            "({:.3f}, {:.3f}) m): an object deposited there falls",
            a.id, off, a.slots, first, p.x(), p.y()));
      }
    }
    std::vector<std::pair<std::string, Box>> bodies;
    for (const auto& ob : sc.workcell.obstacles)
      bodies.emplace_back("obstacle", MakeBox(ob.id, ob.pose, ob.size_m));
    for (const auto& o : sc.objects) {
      if (o.arrival_s > 0.0) continue;
      bodies.emplace_back(engine::PlacementAdapter::IsContainer(o.resource) ? "bin" : "object",
                          MakeBox(o.resource.id, o.resource.pose, o.resource.size_m));
    }
    const Box row = areas[ai].Row();
    for (const auto& [what, body] : bodies) {
      if (!Overlap(row, body)) continue;
      for (int k = 0; k < a.slots; ++k) {
        if (!Overlap(areas[ai].Slot(k), body)) continue;
        out.push_back(fmt::format(
            "deploy area '{}': slot {} overlaps {} '{}': a deposit there collides with it", a.id, k,
            what, body.id));
        break;
      }
    }
    for (std::size_t bi = ai + 1; bi < sc.deploy_areas.size(); ++bi) {
      const DeployArea& b = sc.deploy_areas[bi];
      const Box other = areas[bi].Row();
      if (!Overlap(row, other)) continue;
      bool found = false;
      for (int i = 0; i < a.slots && !found; ++i) {
        const Box slot = areas[ai].Slot(i);
        if (!Overlap(slot, other)) continue;
        for (int j = 0; j < b.slots && !found; ++j) {
          if (!Overlap(slot, areas[bi].Slot(j))) continue;
          out.push_back(fmt::format(
              "deploy areas '{}' and '{}' overlap: slot {}[{}] and slot {}[{}] take the same "
              "space",
              a.id, b.id, a.id, i, b.id, j));
          found = true;
        }
      }
    }
  }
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
  if (largest != nullptr) DeploySlotWarnings(sc, out);
  return out;
}

}  // namespace robosched
