#pragma once
/// @file workcell_state.hpp
/// The workcell as the engine knows it: where every object is (scene, gripper, deploy slot,
/// unknown), the object in the gripper and for whom, the TCP pose, and the deploy slots with
/// their stacks and the deposit of each process. Object poses themselves are kept by the
/// kernel's resource table; this state reads them. Part of the simulator engine
/// (docs/architecture.md).

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "robosched/scheduler/kernel.hpp"
#include "robosched/sim/scenario.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched::engine {

/// Where an object is.
enum class Place { kAbsent, kScene, kGripper, kDeployed, kUnknown };

/// A deploy slot: (area index, slot index).
using SlotKey = std::pair<std::size_t, int>;

/// An object set down in a deploy slot during a context switch, for the process it belongs to.
struct Deposit {
  ResourceIndex object = 0;
  std::size_t area = 0;
  int slot = 0;  ///< Slot of the area; the object's level is its index in the slot's stack.
  Pose offset;   ///< Object pose relative to the TCP while grasped.
};

/// Not copyable (it refers to the scenario and the kernel it was made for).
class WorkcellState {
 public:
  /// The TCP starts at the scenario's home pose; the robot components (resources 0 and 1) are
  /// in the scene.
  WorkcellState(const Scenario& scenario, const Kernel& kernel);
  WorkcellState(const WorkcellState&) = delete;
  WorkcellState& operator=(const WorkcellState&) = delete;

  // ---- where objects are ------------------------------------------------------------------
  Place place(ResourceIndex r) const { return r < place_.size() ? place_[r] : Place::kAbsent; }
  void SetPlace(ResourceIndex r, Place p);
  /// Every object lying in the scene or a deploy slot (the world a motion moves through).
  std::vector<ObjectState> World() const;
  /// "cube: in the scene at (x, y, z) m", "... in the gripper (held for P)", ...
  std::string Whereabouts(ResourceIndex r) const;

  // ---- the gripper and the TCP ------------------------------------------------------------
  const std::optional<ResourceIndex>& held() const { return held_; }
  ProcessId held_by() const { return held_by_; }
  bool Holds(ProcessId p) const { return held_ && held_by_ == p; }
  const Pose& grasp_offset() const { return grasp_offset_; }
  /// `obj` is now in the gripper for `p`, at `offset` from the TCP.
  void Grasp(ResourceIndex obj, ProcessId p, const Pose& offset);
  /// Empties the gripper; the caller says where the object went (SetPlace).
  ResourceIndex Release();
  const Pose& tcp() const { return tcp_; }
  void set_tcp(const Pose& tcp) { tcp_ = tcp; }

  // ---- deploy slots -----------------------------------------------------------------------
  const std::vector<ResourceIndex>& stack(SlotKey slot) const {
    return slots_[slot.first][static_cast<std::size_t>(slot.second)];
  }
  std::size_t area_count() const { return slots_.size(); }
  std::size_t slot_count(std::size_t area) const { return slots_[area].size(); }
  /// The deposit of process `p`, nullptr when it has none.
  const Deposit* deposit(ProcessId p) const {
    const auto i = static_cast<std::size_t>(p);
    return p != kNoProcess && i < deposits_.size() && deposits_[i] ? &*deposits_[i] : nullptr;
  }
  /// The processes that have a deposit, increasing.
  const std::vector<ProcessId>& depositors() const { return depositors_; }
  /// Sets the held object down in `slot` for its holder: the gripper is empty afterwards.
  void DepositHeld(SlotKey slot);
  /// Takes `p`'s deposit off the top of its slot (it is about to be regrasped).
  Deposit TakeDeposit(ProcessId p);
  /// Every deploy slot in the order deposits try them: empty slots first, then slots with room
  /// on top (stacking), then full ones, each group in area and slot order. The slot holding the
  /// deposit of `for_process` (about to be regrasped) has no room.
  std::vector<SlotKey> SlotOrder(ProcessId for_process) const;
  bool HasRoom(SlotKey slot, ProcessId for_process) const;
  /// Without physics: the first slot of SlotOrder with room.
  std::optional<SlotKey> FreeSlot(ProcessId for_process = kNoProcess) const;
  /// The first slot of `order` with room.
  std::optional<SlotKey> FirstWithRoom(const std::vector<SlotKey>& order,
                                       ProcessId for_process) const;
  /// The order in which a deposit of the held object for a switch to `for_process` tries the
  /// slots, after the scenario's `deploy`. fixed_row: SlotOrder. nearest_free: SlotOrder with
  /// its empty slots, and then its slots with room on top, each sorted by path cost, least
  /// first, equal costs in area and slot order (full slots last, in area and slot order). The
  /// cost of a slot is motion.MoveDuration(tcp, drop) plus, when `onward` is given,
  /// motion.MoveDuration(drop, *onward), where drop is the TCP pose that sets the object down
  /// at GeometricTarget(held, slot, surface(area)) with the current grasp offset.
  using SurfaceOf = std::function<std::optional<double>(const DeployArea&)>;
  std::vector<SlotKey> DepositOrder(ProcessId for_process, const MotionModel& motion,
                                    const std::optional<Pose>& onward,
                                    const SurfaceOf& surface) const;
  /// True when p's deposit has others on top of it (it cannot be regrasped yet).
  bool Buried(ProcessId p) const { return !depositors_.empty() && BuriedDeposit(p); }
  /// "X waits for its cube in deploy[0] under cube_b (deployed by Y)".
  std::string DescribeBuried(ProcessId p) const;
  /// Without physics: where an object deposited in `slot` rests. Empty slot: the slot pose, or
  /// with a `surface` the slot pose moved so that the object's lowest point is on it; stacked:
  /// the slot's x, y and orientation with the lowest point on the top occupant's highest point.
  Pose GeometricTarget(ResourceIndex obj, SlotKey slot, std::optional<double> surface) const;

 private:
  /// Buried, once some process has a deposit.
  bool BuriedDeposit(ProcessId p) const;

  const Scenario& sc_;
  const Kernel& kernel_;
  std::vector<Place> place_ = {Place::kScene, Place::kScene};
  /// Per deploy area, per slot: the objects in it, bottom first (at most the area's stack).
  std::vector<std::vector<std::vector<ResourceIndex>>> slots_;
  std::vector<std::optional<Deposit>> deposits_;  ///< Per process id.
  std::vector<ProcessId> depositors_;             ///< Increasing.
  std::optional<ResourceIndex> held_;
  ProcessId held_by_ = kNoProcess;
  Pose grasp_offset_;
  Pose tcp_;
};

}  // namespace robosched::engine
