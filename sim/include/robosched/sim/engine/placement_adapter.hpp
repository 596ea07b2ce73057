#pragma once
/// @file placement_adapter.hpp
/// Builds the physics questions of the engine: where a released object comes to rest
/// (PlacementRequest) and which deploy slot holds a deposit stably (DeployRequest), from the
/// scenario's objects, the table and the workcell state; the placement model answers. Without a
/// placement model nothing is asked. Part of the simulator engine (docs/architecture.md).

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "robosched/sim/engine/workcell_state.hpp"
#include "robosched/sim/placement.hpp"

namespace robosched::engine {

/// Where a deposit goes: the slot, the object's pose there and, with physics, how it settled.
struct DeployTarget {
  SlotKey slot;
  Pose pose;
  std::optional<PlacementResult> settled;
};

/// Not copyable (it refers to the scenario, the kernel and the workcell it was made for).
class PlacementAdapter {
 public:
  /// `model` may be nullptr: no physics (released objects keep their pose).
  PlacementAdapter(const Scenario& scenario, const PlacementModel* model, const Kernel& kernel,
                   const WorkcellState& world);
  PlacementAdapter(const PlacementAdapter&) = delete;
  PlacementAdapter& operator=(const PlacementAdapter&) = delete;

  bool enabled() const { return model_ != nullptr; }
  /// True when the object has a size (only those are simulated).
  static bool HasShape(const Resource& r) { return (r.size_m.array() > 0.0).all(); }
  /// Containers (type `bin`, or feature container: "true") are open boxes parts drop into.
  static bool IsContainer(const Resource& r);

  /// The scenario's table as the physics sees it.
  const TableSpec& table() const { return table_; }
  /// The deploy area's surface: its surface_z_m, else with a placement model the table top.
  std::optional<double> SurfaceOf(const DeployArea& area) const;
  /// The rigid body of a scenario object (its shape from the physics properties).
  PhysicsBody BodyOf(const Resource& r, bool dynamic) const;
  /// Every object lying in the world except `skip`, as static bodies; containers as a floor and
  /// four walls; `deployed`: with the objects in deploy slots.
  std::vector<PhysicsBody> WorldBodies(ResourceIndex skip, bool deployed = true) const;

  /// Settles `obj` released at `released` (needs enabled() and HasShape).
  PlacementResult SettleRelease(ResourceIndex obj, const Pose& released) const;
  /// A container in the scene (other than `skip`) whose footprint holds `at`.
  std::optional<std::string> ContainerUnder(ResourceIndex skip, const Eigen::Vector3d& at) const;

  /// Where a deposit of `obj` for a switch to `for_process` goes. Without physics (or a shape):
  /// `first_free` with its geometric target; with physics the first slot in SlotOrder with room
  /// where the object rests stably, else `first_free`.
  DeployTarget ChooseSlot(ResourceIndex obj, SlotKey first_free, ProcessId for_process) const;
  /// The same with the slots tried in `order` (WorkcellState::DepositOrder) instead of
  /// SlotOrder; `first_free` is the first slot of `order` with room.
  DeployTarget ChooseSlot(ResourceIndex obj, SlotKey first_free, ProcessId for_process,
                          const std::vector<SlotKey>& order) const;

 private:
  const PhysicalProperties& PhysicsOf(const Resource& r) const;
  /// The pose a released object is meant to rest in: straight below the release, on the top
  /// of the highest body under it (or the table).
  Pose RestingTarget(const Resource& obj, const Pose& released,
                     const std::vector<PhysicsBody>& world) const;

  const Scenario& sc_;
  const PlacementModel* model_;
  const Kernel& kernel_;
  const WorkcellState& world_;
  TableSpec table_;
  std::map<std::string, PhysicalProperties> physics_;  ///< Per object id.
};

}  // namespace robosched::engine
