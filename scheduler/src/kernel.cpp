#include "robosched/scheduler/kernel.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <limits>

namespace robosched {

namespace {
void Demand(bool ok) {
  if (!ok) std::abort();
}
}  // namespace

Kernel::Kernel(std::vector<BehaviorEntry> behaviors, std::vector<Resource> resources)
    : behaviors_(std::move(behaviors)),
      resources_(std::move(resources)),
      owners_(resources_.size(), kNoProcess),
      instances_created_(behaviors_.size(), 0) {}

ResourceIndex Kernel::AddResource(Resource r) {
  resources_.push_back(std::move(r));
  owners_.push_back(kNoProcess);
  return resources_.size() - 1;
}

void Kernel::SetResourcePose(ResourceIndex r, const Pose& pose) { resources_.at(r).pose = pose; }

int Kernel::LiveInstances(std::size_t behavior) const {
  int n = 0;
  for (const auto& p : processes_) {
    if (p.behavior == behavior && p.status != ProcessStatus::kTerminated) ++n;
  }
  return n;
}

std::vector<ProcessId> Kernel::SpawnProcesses() {
  std::vector<ProcessId> created;
  static const std::map<std::string, ResourceIndex> kNoBindings;
  for (std::size_t b = 0; b < behaviors_.size(); ++b) {
    const Behavior& beh = *behaviors_[b].behavior;
    const auto& start = beh.StartConditions();
    // Objects a process of this behavior failed on look taken to it (a process id no live
    // process has), so it is not started on them again.
    constexpr ProcessId kMask = std::numeric_limits<ProcessId>::max();
    std::vector<ResourceIndex> masked;
    if (b < failed_on_.size()) {
      for (ResourceIndex r = 0; r < failed_on_[b].size() && r < owners_.size(); ++r) {
        if (failed_on_[b][r] && owners_[r] == kNoProcess) {
          owners_[r] = kMask;
          masked.push_back(r);
        }
      }
    }
    while (behaviors_[b].instance_limit < 0 || LiveInstances(b) < behaviors_[b].instance_limit) {
      const ConditionCheck check = CheckConditions(start, kNoBindings, kNoProcess, View(), ws_);
      if (!check.ready) break;
      // A process needs at least one free non-preemptive resource to bind; otherwise a
      // behavior that needs only robot components would spawn without end.
      bool binds_object = false;
      for (std::size_t c = 0; c < start.size(); ++c) {
        binds_object = binds_object || !resources_[check.assignment[c]].preemptive;
      }
      if (!binds_object && instances_created_[b] > 0) break;
      Process p;
      p.id = static_cast<ProcessId>(processes_.size());
      p.behavior = b;
      p.instance = ++instances_created_[b];
      p.name = fmt::format("{}#{}", beh.name(), p.instance);
      p.state = beh.initial_state();
      p.status = ProcessStatus::kReady;
      for (std::size_t c = 0; c < start.size(); ++c) {
        const ResourceIndex r = check.assignment[c];
        if (resources_[r].preemptive) continue;
        owners_[r] = p.id;
        if (!start[c].ref.empty()) p.bindings[start[c].ref] = r;
      }
      processes_.push_back(std::move(p));
      created.push_back(processes_.back().id);
    }
    for (ResourceIndex r : masked) owners_[r] = kNoProcess;
  }
  return created;
}

Kernel::NextTransition Kernel::Next(ProcessId id) const {
  const Process& p = process(id);
  const Behavior& beh = *behaviors_[p.behavior].behavior;
  NextTransition out;
  if (p.current_transition) {
    out.transition = *p.current_transition;
    out.check =
        CheckConditions(beh.transitions()[out.transition].conditions, p.bindings, id, View(), ws_);
    return out;
  }
  const auto outgoing = beh.Outgoing(p.state);
  Demand(!outgoing.empty());
  std::optional<NextTransition> first_ready;
  std::optional<NextTransition> first;
  for (std::size_t t : outgoing) {
    NextTransition nt{
        t, CheckConditions(beh.transitions()[t].conditions, p.bindings, id, View(), ws_)};
    if (nt.check.can_run) return nt;
    if (nt.check.ready && !first_ready) first_ready = nt;
    if (!first) first = nt;
  }
  return first_ready ? *first_ready : *first;
}

ProcessStatus Kernel::EvaluateStatus(ProcessId id) const {
  const Process& p = process(id);
  if (p.status == ProcessStatus::kTerminated) return p.status;
  return Next(id).check.ready ? ProcessStatus::kReady : ProcessStatus::kBlocked;
}

void Kernel::SetStatus(ProcessId id, ProcessStatus status) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  Demand(p.status != ProcessStatus::kTerminated && status != ProcessStatus::kTerminated);
  if (status == ProcessStatus::kActive) {
    for (const auto& q : processes_) Demand(q.id == id || q.status != ProcessStatus::kActive);
  }
  p.status = status;
}

std::size_t Kernel::BeginTransition(ProcessId id) {
  const NextTransition nt = Next(id);
  Demand(nt.check.can_run);
  Process& p = processes_.at(static_cast<std::size_t>(id));
  const auto& conds = behaviors_[p.behavior].behavior->transitions()[nt.transition].conditions;
  for (std::size_t c = 0; c < conds.size(); ++c) {
    const ResourceIndex r = nt.check.assignment[c];
    Demand(owners_[r] == kNoProcess || owners_[r] == id);
    owners_[r] = id;
    if (!conds[c].ref.empty()) p.bindings[conds[c].ref] = r;
  }
  p.current_transition = nt.transition;
  return nt.transition;
}

bool Kernel::CompleteTransition(ProcessId id) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  Demand(p.current_transition.has_value());
  const Behavior& beh = *behaviors_[p.behavior].behavior;
  p.state = beh.transitions()[*p.current_transition].to;
  p.current_transition.reset();
  if (!beh.IsFinal(p.state)) return false;
  for (ResourceIndex r = 0; r < resources_.size(); ++r) {
    if (owners_[r] != id) continue;
    if (!resources_[r].preemptive) ++resources_[r].applied[beh.name()];
    owners_[r] = kNoProcess;
  }
  p.status = ProcessStatus::kTerminated;
  return true;
}

void Kernel::AbortTransition(ProcessId id) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  Demand(p.status != ProcessStatus::kTerminated && p.current_transition.has_value());
  p.current_transition.reset();
}

void Kernel::FailProcess(ProcessId id, const std::vector<ResourceIndex>& not_again) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  Demand(p.status != ProcessStatus::kTerminated);
  if (failed_on_.size() < behaviors_.size()) failed_on_.resize(behaviors_.size());
  auto& failed = failed_on_[p.behavior];
  if (failed.size() < resources_.size()) failed.resize(resources_.size(), false);
  for (ResourceIndex r : not_again) {
    if (r < resources_.size() && !resources_[r].preemptive) failed[r] = true;
  }
  for (ResourceIndex r = 0; r < resources_.size(); ++r) {
    if (owners_[r] == id) owners_[r] = kNoProcess;
  }
  p.current_transition.reset();
  p.status = ProcessStatus::kTerminated;
  p.failed = true;
}

void Kernel::WithdrawPreemptive(ProcessId id) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  for (ResourceIndex r = 0; r < resources_.size(); ++r) {
    if (owners_[r] == id && resources_[r].preemptive) owners_[r] = kNoProcess;
  }
  // Preemptive refs are re-bound on the next acquisition.
  for (auto it = p.bindings.begin(); it != p.bindings.end();) {
    it = resources_[it->second].preemptive ? p.bindings.erase(it) : std::next(it);
  }
}

std::vector<ResourceIndex> Kernel::Held(ProcessId id) const {
  std::vector<ResourceIndex> out;
  for (ResourceIndex r = 0; r < resources_.size(); ++r) {
    if (owners_[r] == id) out.push_back(r);
  }
  return out;
}

std::optional<ResourceIndex> Kernel::Bound(ProcessId id, const std::string& ref) const {
  const auto& b = process(id).bindings;
  auto it = b.find(ref);
  if (it == b.end()) return std::nullopt;
  return it->second;
}

bool Kernel::AllTerminated() const {
  for (const auto& p : processes_) {
    if (p.status != ProcessStatus::kTerminated) return false;
  }
  return true;
}

std::vector<std::string> Kernel::DescribeWait(ProcessId id) const {
  std::vector<std::string> out;
  const Process& p = process(id);
  if (p.status == ProcessStatus::kTerminated) return out;
  const NextTransition nt = Next(id);
  const Behavior& beh = *behaviors_[p.behavior].behavior;
  const auto& conds = beh.transitions()[nt.transition].conditions;
  for (std::size_t c : nt.check.unmatched) {
    const Condition& cond = conds[c];
    std::vector<std::string> holders;
    bool any = false;
    for (ResourceIndex r = 0; r < resources_.size(); ++r) {
      if (!cond.ref.empty() && p.bindings.count(cond.ref) && p.bindings.at(cond.ref) != r) continue;
      if (!Match(cond, resources_[r])) continue;
      any = true;
      if (owners_[r] != kNoProcess && owners_[r] != id) {
        holders.push_back(
            fmt::format("{} (held by {})", resources_[r].id, process(owners_[r]).name));
      }
    }
    if (!any) {
      out.push_back(fmt::format("{} waits in state '{}' for {}: no resource matches", p.name,
                                beh.states()[p.state], Describe(cond)));
    } else {
      out.push_back(fmt::format("{} waits in state '{}' for {}: candidates {}", p.name,
                                beh.states()[p.state], Describe(cond), fmt::join(holders, ", ")));
    }
  }
  if (out.empty()) {
    out.push_back(
        fmt::format("{} in state '{}' cannot be assigned the resources of its next transition",
                    p.name, beh.states()[p.state]));
  }
  return out;
}

}  // namespace robosched
