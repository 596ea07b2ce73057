#include "robosched/sim/engine/invariant_checker.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "robosched/sim/placement.hpp"

namespace robosched::engine {

void InvariantChecker::OnInstantEnd(ProcessId active, bool running) {
  CheckObjects(active);
  CheckStacks();
  CheckProcesses(active, running);
}

void InvariantChecker::CheckObjects(ProcessId active) const {
  const auto& res = kernel_.resources();
  int in_gripper = 0;
  for (ResourceIndex r = 0; r < res.size(); ++r) {
    const ProcessId o = kernel_.owner(r);
    if (o != kNoProcess && kernel_.process(o).status == ProcessStatus::kTerminated) {
      throw InvariantViolation(
          fmt::format("{} held by terminated {}", res[r].id, kernel_.process(o).name));
    }
    if (res[r].preemptive) {
      if (o != kNoProcess && o != active) {
        throw InvariantViolation(
            fmt::format("{} held by non-active {}", res[r].id, kernel_.process(o).name));
      }
      continue;
    }
    const Place place = world_.place(r);
    if (place == Place::kAbsent) throw InvariantViolation(res[r].id + " has no place");
    if (place == Place::kGripper) {
      ++in_gripper;
      if (!world_.held() || *world_.held() != r)
        throw InvariantViolation(res[r].id + " in gripper but robot holds other");
    }
    int slots_holding = 0;
    for (std::size_t a = 0; a < world_.area_count(); ++a) {
      for (std::size_t k = 0; k < world_.slot_count(a); ++k) {
        const auto& stack = world_.stack({a, static_cast<int>(k)});
        slots_holding += static_cast<int>(std::count(stack.begin(), stack.end(), r));
      }
    }
    if ((place == Place::kDeployed) != (slots_holding == 1) || slots_holding > 1)
      throw InvariantViolation(res[r].id + " deploy-slot bookkeeping is inconsistent");
    if (place == Place::kDeployed) {
      // Exactly one live process has it deployed, in the slot that holds it.
      int owners = 0;
      for (std::size_t q = 0; q < contexts_.size(); ++q) {
        const Deposit* d = world_.deposit(static_cast<ProcessId>(q));
        if (d == nullptr || d->object != r) continue;
        ++owners;
        const auto& stack = world_.stack({d->area, d->slot});
        if (std::find(stack.begin(), stack.end(), r) == stack.end())
          throw InvariantViolation(res[r].id + " is not in the slot its process deployed it to");
        if (kernel_.process(static_cast<ProcessId>(q)).status == ProcessStatus::kTerminated)
          throw InvariantViolation(res[r].id + " deployed for a terminated process");
      }
      if (owners != 1)
        throw InvariantViolation(fmt::format("{} deployed for {} processes", res[r].id, owners));
    }
  }
  if (in_gripper > 1) throw InvariantViolation("more than one object in the gripper");
}

void InvariantChecker::CheckStacks() const {
  const auto& res = kernel_.resources();
  for (std::size_t a = 0; a < world_.area_count(); ++a) {
    for (std::size_t k = 0; k < world_.slot_count(a); ++k) {
      const auto& stack = world_.stack({a, static_cast<int>(k)});
      if (stack.size() > static_cast<std::size_t>(sc_.deploy_areas[a].stack)) {
        throw InvariantViolation(fmt::format("{}[{}] holds {} objects, more than its stack {}",
                                             sc_.deploy_areas[a].id, k, stack.size(),
                                             sc_.deploy_areas[a].stack));
      }
      if (physics_) continue;
      for (std::size_t i = 1; i < stack.size(); ++i) {
        // Without physics, each object rests on the one below.
        const double top =
            ShapeZRange(Shape::Box(res[stack[i - 1]].size_m), res[stack[i - 1]].pose).second;
        const double bottom =
            ShapeZRange(Shape::Box(res[stack[i]].size_m), res[stack[i]].pose).first;
        if (std::abs(top - bottom) > 1e-9) {
          throw InvariantViolation(fmt::format("{} does not rest on {} in {}[{}]", res[stack[i]].id,
                                               res[stack[i - 1]].id, sc_.deploy_areas[a].id, k));
        }
      }
    }
  }
}

void InvariantChecker::CheckProcesses(ProcessId active, bool running) const {
  for (const auto& p : kernel_.processes()) {
    const ProcessContext& c = contexts_.at(static_cast<std::size_t>(p.id));
    if (p.status == ProcessStatus::kTerminated && (world_.deposit(p.id) || c.grasp_back()))
      throw InvariantViolation(p.name + " terminated with an object to grasp again");
    if (metrics_.of(p.id).failed != p.failed)
      throw InvariantViolation(p.name + " failed flag differs between kernel and metrics");
    if (p.id != active && p.status != ProcessStatus::kTerminated && c.HasUnstable())
      throw InvariantViolation(p.name + " has an unstable placement nobody acted on");
    // preempt_at segment_end: a process is only ever suspended between its actions.
    if (sc_.preempt_at == PreemptAt::kSegmentEnd && p.id != active &&
        p.status != ProcessStatus::kTerminated && c.path && c.progress > 0)
      throw InvariantViolation(p.name + " was suspended inside a segment under segment_end");
  }
  int actives = 0;
  for (const auto& p : kernel_.processes()) actives += p.status == ProcessStatus::kActive ? 1 : 0;
  if (actives > 1) throw InvariantViolation("more than one active process");
  if (active != kNoProcess && running) {
    const Process& p = kernel_.process(active);
    const auto& conds = kernel_.behavior_of(active).transitions()[*p.current_transition].conditions;
    for (const auto& c : conds) {
      auto r = kernel_.Bound(active, c.ref);
      if (!r || kernel_.owner(*r) != active)
        throw InvariantViolation(fmt::format("{} runs without holding {}", p.name, Describe(c)));
    }
  }
}

}  // namespace robosched::engine
