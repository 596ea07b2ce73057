#include "robosched/sim/engine/workcell_state.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>

#include "robosched/sim/placement.hpp"

namespace robosched::engine {

WorkcellState::WorkcellState(const Scenario& scenario, const Kernel& kernel)
    : sc_(scenario), kernel_(kernel), tcp_(scenario.home) {
  for (const auto& a : sc_.deploy_areas) slots_.emplace_back(static_cast<std::size_t>(a.slots));
}

void WorkcellState::SetPlace(ResourceIndex r, Place p) {
  if (place_.size() <= r) place_.resize(r + 1, Place::kAbsent);
  place_[r] = p;
}

std::vector<ObjectState> WorkcellState::World() const {
  std::vector<ObjectState> out;
  const auto& res = kernel_.resources();
  for (ResourceIndex r = 0; r < res.size(); ++r) {
    if (res[r].preemptive || r >= place_.size()) continue;
    if (place_[r] != Place::kScene && place_[r] != Place::kDeployed) continue;
    out.push_back({res[r].id, res[r].type, res[r].size_m, res[r].pose});
  }
  return out;
}

std::string WorkcellState::Whereabouts(ResourceIndex r) const {
  const Resource& o = kernel_.resources()[r];
  switch (place(r)) {
    case Place::kScene:
      return fmt::format("{}: in the scene at ({:.4f}, {:.4f}, {:.4f}) m", o.id,
                         o.pose.position.x(), o.pose.position.y(), o.pose.position.z());
    case Place::kGripper:
      return fmt::format("{}: in the gripper (held for {})", o.id,
                         held_by_ == kNoProcess ? "-" : kernel_.process(held_by_).name);
    case Place::kDeployed:
      for (std::size_t q = 0; q < deposits_.size(); ++q) {
        const auto& d = deposits_[q];
        if (d && d->object == r) {
          return fmt::format("{}: in deploy slot {}[{}] (for {})", o.id,
                             sc_.deploy_areas[d->area].id, d->slot,
                             kernel_.process(static_cast<ProcessId>(q)).name);
        }
      }
      return fmt::format("{}: in a deploy slot", o.id);
    case Place::kUnknown:
      return fmt::format(
          "{}: unknown, needs perception (last seen at ({:.4f}, {:.4f}, "
          "{:.4f}) m)",
          o.id, o.pose.position.x(), o.pose.position.y(), o.pose.position.z());
    case Place::kAbsent:
      break;
  }
  return fmt::format("{}: not in the world", o.id);
}

void WorkcellState::Grasp(ResourceIndex obj, ProcessId p, const Pose& offset) {
  held_ = obj;
  held_by_ = p;
  grasp_offset_ = offset;
  SetPlace(obj, Place::kGripper);
}

ResourceIndex WorkcellState::Release() {
  const ResourceIndex obj = *held_;
  held_.reset();
  held_by_ = kNoProcess;
  return obj;
}

void WorkcellState::DepositHeld(SlotKey slot) {
  const ProcessId owner = held_by_;
  const auto i = static_cast<std::size_t>(owner);
  if (deposits_.size() <= i) deposits_.resize(i + 1);
  if (!deposits_[i]) {
    depositors_.insert(std::lower_bound(depositors_.begin(), depositors_.end(), owner), owner);
  }
  deposits_[i] = Deposit{*held_, slot.first, slot.second, grasp_offset_};
  slots_[slot.first][static_cast<std::size_t>(slot.second)].push_back(*held_);
  SetPlace(*held_, Place::kDeployed);
  Release();
}

Deposit WorkcellState::TakeDeposit(ProcessId p) {
  auto& d = deposits_.at(static_cast<std::size_t>(p));
  const Deposit out = *d;
  d.reset();
  depositors_.erase(std::lower_bound(depositors_.begin(), depositors_.end(), p));
  slots_[out.area][static_cast<std::size_t>(out.slot)].pop_back();
  return out;
}

std::vector<SlotKey> WorkcellState::SlotOrder(ProcessId for_process) const {
  std::array<std::vector<SlotKey>, 3> groups;
  std::optional<SlotKey> own;
  if (const Deposit* d = deposit(for_process)) own = SlotKey(d->area, d->slot);
  for (std::size_t a = 0; a < slots_.size(); ++a) {
    const std::size_t cap = static_cast<std::size_t>(sc_.deploy_areas[a].stack);
    for (std::size_t k = 0; k < slots_[a].size(); ++k) {
      const SlotKey key(a, static_cast<int>(k));
      const std::size_t n = slots_[a][k].size();
      groups[n == 0 ? 0 : (n < cap && key != own) ? 1 : 2].push_back(key);
    }
  }
  std::vector<SlotKey> out = groups[0];
  out.insert(out.end(), groups[1].begin(), groups[1].end());
  out.insert(out.end(), groups[2].begin(), groups[2].end());
  return out;
}

bool WorkcellState::HasRoom(SlotKey slot, ProcessId for_process) const {
  const auto& s = stack(slot);
  if (s.empty()) return true;
  if (const Deposit* d = deposit(for_process); d && d->area == slot.first && d->slot == slot.second)
    return false;
  return s.size() < static_cast<std::size_t>(sc_.deploy_areas[slot.first].stack);
}

std::optional<SlotKey> WorkcellState::FreeSlot(ProcessId for_process) const {
  return FirstWithRoom(SlotOrder(for_process), for_process);
}

std::optional<SlotKey> WorkcellState::FirstWithRoom(const std::vector<SlotKey>& order,
                                                    ProcessId for_process) const {
  for (const auto& k : order) {
    if (HasRoom(k, for_process)) return k;
  }
  return std::nullopt;
}

std::vector<SlotKey> WorkcellState::DepositOrder(ProcessId for_process, const MotionModel& motion,
                                                 const std::optional<Pose>& onward,
                                                 const SurfaceOf& surface) const {
  std::vector<SlotKey> order = SlotOrder(for_process);
  if (sc_.deploy == DeployPolicy::kFixedRow || !held_) return order;
  // SlotOrder's groups: empty slots, then slots with room on top, then the rest.
  const auto empty_end =
      std::find_if(order.begin(), order.end(), [&](const SlotKey& k) { return !stack(k).empty(); });
  const auto room_end = std::find_if(empty_end, order.end(),
                                     [&](const SlotKey& k) { return !HasRoom(k, for_process); });
  const Pose to_tcp = grasp_offset_.Inverse();
  std::vector<std::pair<SimTime, SlotKey>> costed;
  auto sort_by_cost = [&](std::vector<SlotKey>::iterator from, std::vector<SlotKey>::iterator to) {
    costed.clear();
    for (auto it = from; it != to; ++it) {
      const Pose drop = GeometricTarget(*held_, *it, surface(sc_.deploy_areas[it->first])) * to_tcp;
      SimTime cost = motion.MoveDuration(tcp_, drop);
      if (onward) cost += motion.MoveDuration(drop, *onward);
      costed.emplace_back(cost, *it);
    }
    // Stable: equal costs keep SlotOrder's area and slot order.
    std::stable_sort(costed.begin(), costed.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t i = 0; i < costed.size(); ++i)
      *(from + static_cast<std::ptrdiff_t>(i)) = costed[i].second;
  };
  sort_by_cost(order.begin(), empty_end);
  sort_by_cost(empty_end, room_end);
  return order;
}

bool WorkcellState::BuriedDeposit(ProcessId p) const {
  const Deposit* d = deposit(p);
  if (d == nullptr) return false;
  const auto& s = stack({d->area, d->slot});
  return !s.empty() && s.back() != d->object;
}

std::string WorkcellState::DescribeBuried(ProcessId p) const {
  const Deposit& d = *deposit(p);
  std::vector<std::string> above;
  bool seen = false;
  for (ResourceIndex r : stack({d.area, d.slot})) {
    if (seen) {
      std::string owner = "nobody";
      for (std::size_t q = 0; q < deposits_.size(); ++q) {
        if (deposits_[q] && deposits_[q]->object == r)
          owner = kernel_.process(static_cast<ProcessId>(q)).name;
      }
      above.push_back(fmt::format("{} (deployed by {})", kernel_.resources()[r].id, owner));
    }
    seen = seen || r == d.object;
  }
  return fmt::format("{} waits for its {} in {}[{}] under {}", kernel_.process(p).name,
                     kernel_.resources()[d.object].id, sc_.deploy_areas[d.area].id, d.slot,
                     fmt::join(above, ", "));
}

Pose WorkcellState::GeometricTarget(ResourceIndex obj, SlotKey slot,
                                    std::optional<double> surface) const {
  const DeployArea& area = sc_.deploy_areas[slot.first];
  Pose target = area.SlotPose(slot.second);
  const auto& s = stack(slot);
  if (s.empty() && !surface) return target;
  const double bottom = ShapeZRange(Shape::Box(kernel_.resources()[obj].size_m),
                                    Pose{Eigen::Vector3d::Zero(), target.orientation})
                            .first;
  if (!s.empty()) {
    const Resource& top = kernel_.resources()[s.back()];
    target.position.z() = ShapeZRange(Shape::Box(top.size_m), top.pose).second - bottom;
  } else {
    target.position.z() = *surface - bottom;
  }
  return target;
}

}  // namespace robosched::engine
