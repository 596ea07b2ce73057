#include "robosched/sim/engine/placement_adapter.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace robosched::engine {

PlacementAdapter::PlacementAdapter(const Scenario& scenario, const PlacementModel* model,
                                   const Kernel& kernel, const WorkcellState& world)
    : sc_(scenario), model_(model), kernel_(kernel), world_(world) {
  if (!sc_.workcell.table) {
    table_.present = false;
  } else {
    const WorkcellBox& b = *sc_.workcell.table;
    table_.top_z_m = b.pose.position.z() + b.size_m.z() / 2.0;
    table_.center_xy_m = b.pose.position.head<2>();
    table_.size_xy_m = b.size_m.head<2>();
    table_.thickness_m = b.size_m.z();
  }
  if (model_) {  // only settling needs the objects' physical properties
    for (const auto& o : sc_.objects) physics_[o.resource.id] = o.physics;
  }
}

bool PlacementAdapter::IsContainer(const Resource& r) {
  const auto f = r.features.find("container");
  return r.type == "bin" || (f != r.features.end() && ToString(f->second) == "true");
}

std::optional<double> PlacementAdapter::SurfaceOf(const DeployArea& area) const {
  if (area.surface_z_m) return area.surface_z_m;
  if (model_ && sc_.workcell.table) return table_.top_z_m;
  return std::nullopt;
}

const PhysicalProperties& PlacementAdapter::PhysicsOf(const Resource& r) const {
  static const PhysicalProperties kDefault;
  const auto it = physics_.find(r.id);
  return it == physics_.end() ? kDefault : it->second;
}

PhysicsBody PlacementAdapter::BodyOf(const Resource& r, bool dynamic) const {
  using K = PhysicalProperties::ShapeKind;
  const PhysicalProperties& ph = PhysicsOf(r);
  PhysicsBody b;
  b.id = r.id;
  if (ph.shape == K::kSphere) {
    b.shape = Shape::Sphere(r.size_m.minCoeff() / 2.0);
  } else if (ph.shape == K::kCylinder ||
             (ph.shape == K::kAuto && r.type.find("cylinder") != std::string::npos)) {
    b.shape = Shape::Cylinder(std::min(r.size_m.x(), r.size_m.y()) / 2.0, r.size_m.z());
  } else {
    b.shape = Shape::Box(r.size_m);
  }
  b.pose = r.pose;
  b.mass_kg = ph.mass_kg;
  b.friction = ph.friction;
  b.restitution = ph.restitution;
  b.dynamic = dynamic;
  return b;
}

std::vector<PhysicsBody> PlacementAdapter::WorldBodies(ResourceIndex skip, bool deployed) const {
  std::vector<PhysicsBody> out;
  const auto& res = kernel_.resources();
  for (ResourceIndex r = 0; r < res.size(); ++r) {
    const Place place = world_.place(r);
    if (r == skip || res[r].preemptive || place == Place::kAbsent || !HasShape(res[r])) continue;
    if (place != Place::kScene && (place != Place::kDeployed || !deployed)) continue;
    // An object that fell off the table lies on the floor, out of this world's reach.
    if (sc_.workcell.table && res[r].pose.position.z() < table_.top_z_m) continue;
    if (IsContainer(res[r])) {
      // An open box: a floor and four walls, 5 mm thick, within the bounding box.
      const Eigen::Vector3d e = res[r].size_m;
      constexpr double kWall = 0.005;
      const std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, 5> parts = {{
          {{e.x(), e.y(), kWall}, {0, 0, (kWall - e.z()) / 2}},
          {{kWall, e.y(), e.z()}, {(e.x() - kWall) / 2, 0, 0}},
          {{kWall, e.y(), e.z()}, {(kWall - e.x()) / 2, 0, 0}},
          {{e.x(), kWall, e.z()}, {0, (e.y() - kWall) / 2, 0}},
          {{e.x(), kWall, e.z()}, {0, (kWall - e.y()) / 2, 0}},
      }};
      for (std::size_t k = 0; k < parts.size(); ++k) {
        PhysicsBody b;
        b.id = fmt::format("{}/{}", res[r].id, k == 0 ? "floor" : "wall");
        b.shape = Shape::Box(parts[k].first);
        b.pose = res[r].pose;
        b.pose.position = res[r].pose.Apply(parts[k].second);
        out.push_back(std::move(b));
      }
      continue;
    }
    out.push_back(BodyOf(res[r], false));
  }
  return out;
}

Pose PlacementAdapter::RestingTarget(const Resource& obj, const Pose& released,
                                     const std::vector<PhysicsBody>& world) const {
  double support = sc_.workcell.table ? table_.top_z_m : -1e9;
  const double bottom = released.position.z() - obj.size_m.z() / 2.0;
  for (const auto& b : world) {
    const Eigen::Vector3d half =
        b.shape.kind == ShapeKind::kBox
            ? Eigen::Vector3d(b.shape.box_extents_m / 2.0)
            : Eigen::Vector3d(b.shape.radius_m, b.shape.radius_m, b.shape.height_m / 2.0);
    const Eigen::Vector3d d = b.pose.orientation.inverse() * (released.position - b.pose.position);
    if (std::abs(d.x()) > half.x() || std::abs(d.y()) > half.y()) continue;
    const double top = ShapeZRange(b.shape, b.pose).second;
    if (top <= bottom + 1e-6) support = std::max(support, top);
  }
  Pose target = released;
  if (support > -1e8) target.position.z() = support + obj.size_m.z() / 2.0;
  return target;
}

PlacementResult PlacementAdapter::SettleRelease(ResourceIndex obj, const Pose& released) const {
  const Resource& r = kernel_.resources()[obj];
  PlacementRequest req;
  req.object = BodyOf(r, true);
  req.object.pose = released;
  req.table = table_;
  req.world = WorldBodies(obj);
  req.target = RestingTarget(r, released, req.world);
  return model_->Settle(req);
}

std::optional<std::string> PlacementAdapter::ContainerUnder(ResourceIndex skip,
                                                            const Eigen::Vector3d& at) const {
  const auto& res = kernel_.resources();
  for (ResourceIndex r = 0; r < res.size(); ++r) {
    if (r == skip || res[r].preemptive || world_.place(r) != Place::kScene) continue;
    if (!IsContainer(res[r]) || !HasShape(res[r])) continue;
    const Eigen::Vector3d d = res[r].pose.orientation.inverse() * (at - res[r].pose.position);
    if (std::abs(d.x()) <= res[r].size_m.x() / 2 && std::abs(d.y()) <= res[r].size_m.y() / 2 &&
        at.z() > (sc_.workcell.table ? table_.top_z_m : -1e9)) {
      return res[r].id;
    }
  }
  return std::nullopt;
}

DeployTarget PlacementAdapter::ChooseSlot(ResourceIndex obj, SlotKey first_free,
                                          ProcessId for_process) const {
  return ChooseSlot(obj, first_free, for_process, world_.SlotOrder(for_process));
}

DeployTarget PlacementAdapter::ChooseSlot(ResourceIndex obj, SlotKey first_free,
                                          ProcessId for_process,
                                          const std::vector<SlotKey>& order) const {
  const Resource& r = kernel_.resources()[obj];
  const DeployTarget fallback{
      first_free,
      world_.GeometricTarget(obj, first_free, SurfaceOf(sc_.deploy_areas[first_free.first])),
      std::nullopt};
  if (!model_ || !HasShape(r)) return fallback;
  DeployRequest req;
  for (const auto& [a, k] : order) {
    DeploySlot ds;
    ds.pose = sc_.deploy_areas[a].SlotPose(k);
    ds.surface_z_m = SurfaceOf(sc_.deploy_areas[a]);
    const auto& stack = world_.stack({a, k});
    // No room (full, or the slot of the object about to be regrasped): offered as full.
    ds.max_stack = world_.HasRoom({a, k}, for_process)
                       ? sc_.deploy_areas[a].stack
                       : std::max<int>(1, static_cast<int>(stack.size()));
    for (ResourceIndex o : stack) {
      if (HasShape(kernel_.resources()[o]))
        ds.occupants.push_back(BodyOf(kernel_.resources()[o], false));
    }
    req.slots.push_back(std::move(ds));
  }
  req.object = BodyOf(r, true);
  req.table = table_;
  req.world = WorldBodies(obj, /*deployed=*/false);  // occupants come with their slots
  const DeployChoice c = ChooseDeploySlot(*model_, req);
  if (c.found) return {order[static_cast<std::size_t>(c.slot)], c.target, c.placement};
  return fallback;
}

}  // namespace robosched::engine
