#pragma once
/// @file reference_kernel.hpp
/// The scheduler kernel as first written, evaluated from scratch at every call: every
/// behavior and every resource is scanned, conditions are matched by string comparison.
/// The differential tests run it beside the incremental robosched::Kernel and demand the
/// same answers; it is kept here, in the tests, as the executable specification.
///
/// Parts of it read like scheduler/src/status.cpp and kernel.cpp, and stay so on purpose:
/// the condition check (ReferenceCheckConditions: Eq. 1 and 2 per resource group, the matching
/// otherwise) is the logic the differential test cross-checks, so it must not be the
/// scheduler's own code; DescribeWait's text is compared line for line with the kernel's, so
/// the reference derives it from its own Next() and bindings; and the class mirrors Kernel's
/// interface, which the test drives on both. What it builds on is shared: the types, Match
/// and Describe from the library's headers.

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "robosched/scheduler/kernel.hpp"

namespace robosched::reference {

namespace detail {

enum class Avail { kHeld = 0, kFree = 1, kWithdrawable = 2, kNone = 3 };

inline Avail Availability(const ResourceView& v, ResourceIndex r, ProcessId self) {
  const ProcessId o = v.owners[r];
  if (o == self && self != kNoProcess) return Avail::kHeld;
  if (o == kNoProcess) return Avail::kFree;
  return v.resources[r].preemptive ? Avail::kWithdrawable : Avail::kNone;
}

// Kuhn's augmenting path from condition c; resources limited to availability <= max_avail.
inline bool Augment(std::size_t c, const ResourceView& v, ProcessId self, Avail max_avail,
                    StatusWorkspace& ws, std::vector<ResourceIndex>& assign) {
  for (ResourceIndex r : ws.candidates[c]) {
    if (Availability(v, r, self) > max_avail) continue;
    if (ws.visit_mark[r] == ws.visit_epoch) continue;
    ws.visit_mark[r] = ws.visit_epoch;
    const int other = ws.match_of_resource[r];
    if (other < 0 || Augment(static_cast<std::size_t>(other), v, self, max_avail, ws, assign)) {
      ws.match_of_resource[r] = static_cast<int>(c);
      assign[c] = r;
      return true;
    }
  }
  return false;
}

// Maximum matching of conditions to resources of availability <= max_avail. Returns the
// number of matched conditions; `assign` receives the matching.
inline std::size_t MaxMatching(std::size_t n, const ResourceView& v, ProcessId self,
                               Avail max_avail, StatusWorkspace& ws,
                               std::vector<ResourceIndex>& assign) {
  std::fill(ws.match_of_resource.begin(), ws.match_of_resource.end(), -1);
  assign.assign(n, kUnassigned);
  std::size_t matched = 0;
  for (std::size_t c = 0; c < n; ++c) {
    ++ws.visit_epoch;
    if (Augment(c, v, self, max_avail, ws, assign)) ++matched;
  }
  return matched;
}

}  // namespace detail

using namespace detail;

// Re-implements CheckConditions (scheduler/src/status.cpp) from the paper's equations: the
// logic under test, deliberately not shared.
inline ConditionCheck ReferenceCheckConditions(std::span<const Condition> conditions,
                                               const std::map<std::string, ResourceIndex>& bindings,
                                               ProcessId self, const ResourceView& view,
                                               StatusWorkspace& ws) {
  const std::size_t n = conditions.size();
  const std::size_t nr = view.resources.size();
  ConditionCheck out;
  if (ws.candidates.size() < n) ws.candidates.resize(n);
  if (ws.match_of_resource.size() < nr) {
    ws.match_of_resource.resize(nr);
    ws.visit_mark.assign(nr, 0);
    ws.claimed_by_group.resize(nr);
  }
  if (ws.visit_mark.size() < nr) ws.visit_mark.resize(nr, 0);

  // Candidates per condition, in preference order: held, free, withdrawable; then index.
  for (std::size_t c = 0; c < n; ++c) {
    auto& cand = ws.candidates[c];
    cand.clear();
    const Condition& cond = conditions[c];
    auto bound = cond.ref.empty() ? bindings.end() : bindings.find(cond.ref);
    if (bound != bindings.end()) {
      const ResourceIndex r = bound->second;
      if (r < nr && Match(cond, view.resources[r]) && Availability(view, r, self) != Avail::kNone) {
        cand.push_back(r);
      }
      continue;
    }
    for (ResourceIndex r = 0; r < nr; ++r) {
      if (Availability(view, r, self) == Avail::kNone) continue;
      if (Match(cond, view.resources[r])) cand.push_back(r);
    }
    std::stable_sort(cand.begin(), cand.end(), [&](ResourceIndex a, ResourceIndex b) {
      return Availability(view, a, self) < Availability(view, b, self);
    });
  }

  // Groups G_g of identical conditions (unbound ones with the same requirements).
  ws.group_of_condition.assign(n, -1);
  int groups = 0;
  for (std::size_t c = 0; c < n; ++c) {
    if (ws.group_of_condition[c] >= 0) continue;
    ws.group_of_condition[c] = groups;
    const bool bound_c = !conditions[c].ref.empty() && bindings.count(conditions[c].ref);
    if (!bound_c) {
      for (std::size_t d = c + 1; d < n; ++d) {
        const bool bound_d = !conditions[d].ref.empty() && bindings.count(conditions[d].ref);
        if (!bound_d && ws.group_of_condition[d] < 0 &&
            conditions[c].SameRequirements(conditions[d])) {
          ws.group_of_condition[d] = groups;
        }
      }
    }
    ++groups;
  }
  // Fast path: if no resource is a candidate of two groups, counting per group is exact.
  std::fill(ws.claimed_by_group.begin(), ws.claimed_by_group.begin() + static_cast<long>(nr), -1);
  bool disjoint = true;
  for (std::size_t c = 0; c < n && disjoint; ++c) {
    for (ResourceIndex r : ws.candidates[c]) {
      int& g = ws.claimed_by_group[r];
      if (g < 0) {
        g = ws.group_of_condition[c];
      } else if (g != ws.group_of_condition[c]) {
        disjoint = false;
        break;
      }
    }
  }

  auto evaluate = [&](Avail max_avail, std::vector<ResourceIndex>& assign) -> bool {
    if (!disjoint) {
      out.used_matching = true;
      return MaxMatching(n, view, self, max_avail, ws, assign) == n;
    }
    // Equation (1)/(2) per group: m_g <= |H_g| + |V_g| (+ |W_g|); members take the
    // group's candidates in preference order.
    assign.assign(n, kUnassigned);
    bool ok = true;
    for (int g = 0; g < groups; ++g) {
      std::size_t next = 0;
      const std::vector<ResourceIndex>* cand = nullptr;
      for (std::size_t c = 0; c < n; ++c) {
        if (ws.group_of_condition[c] != g) continue;
        cand = &ws.candidates[c];
        while (next < cand->size() && Availability(view, (*cand)[next], self) > max_avail) ++next;
        if (next < cand->size()) {
          assign[c] = (*cand)[next++];
        } else {
          ok = false;
        }
      }
    }
    return ok;
  };

  std::vector<ResourceIndex> assign;
  out.can_run = evaluate(Avail::kFree, assign);
  if (out.can_run) {
    out.ready = true;
    out.assignment = std::move(assign);
    return out;
  }
  out.ready = evaluate(Avail::kWithdrawable, assign);
  out.assignment = std::move(assign);
  for (std::size_t c = 0; c < n; ++c) {
    if (out.assignment[c] == kUnassigned) out.unmatched.push_back(c);
  }
  return out;
}

/// A process as the reference keeps it: robosched::Process with its bindings as a plain map.
struct Process {
  ProcessId id = kNoProcess;
  std::size_t behavior = 0;
  int instance = 0;
  std::string name;
  std::size_t state = 0;
  ProcessStatus status = ProcessStatus::kBlocked;
  std::optional<std::size_t> current_transition;
  std::map<std::string, ResourceIndex> bindings;  ///< Condition ref -> resource.
  bool failed = false;
};

/// The process table and resource ownership. Not copyable (behaviors are referenced).
class ReferenceKernel {
 public:
  ReferenceKernel(std::vector<BehaviorEntry> behaviors, std::vector<Resource> resources);
  ReferenceKernel(const ReferenceKernel&) = delete;
  ReferenceKernel& operator=(const ReferenceKernel&) = delete;

  // ---- resources -------------------------------------------------------------------------
  /// An observer reports a new resource; returns its index.
  ResourceIndex AddResource(Resource r);
  const std::vector<Resource>& resources() const { return resources_; }
  ProcessId owner(ResourceIndex r) const { return owners_[r]; }
  /// Updates where an object is (after it was moved by the robot).
  void SetResourcePose(ResourceIndex r, const Pose& pose);

  // ---- processes -------------------------------------------------------------------------
  const std::vector<BehaviorEntry>& behaviors() const { return behaviors_; }
  const std::vector<Process>& processes() const { return processes_; }
  const Process& process(ProcessId id) const { return processes_.at(static_cast<std::size_t>(id)); }
  const Behavior& behavior_of(ProcessId id) const {
    return *behaviors_[process(id).behavior].behavior;
  }
  /// Creates every process whose start conditions free resources can satisfy now, behaviors in
  /// declared order, each up to its instance limit. The non-preemptive resources matched are
  /// bound to (locked by) the new process at once. Returns the new ids in creation order.
  std::vector<ProcessId> SpawnProcesses();

  /// The transition the process would run next and how its conditions stand: the interrupted
  /// transition if one is in progress, else the first outgoing transition that can run
  /// (Eq. 1), else the first that is ready (Eq. 2), else the first (blocked).
  using NextTransition = Kernel::NextTransition;
  NextTransition Next(ProcessId id) const;
  /// Status from Next(): kReady if Eq. (2) holds, kBlocked otherwise (for a live process).
  ProcessStatus EvaluateStatus(ProcessId id) const;
  /// Sets a live process's list (ready/blocked) or makes it the active process.
  void SetStatus(ProcessId id, ProcessStatus status);

  /// Acquires what the next transition needs (Eq. 1 must hold) and marks it begun. Preemptive
  /// resources held by others must have been withdrawn first. Returns the transition index.
  std::size_t BeginTransition(ProcessId id);
  /// Completes the current transition; on a final state the process terminates, releases all
  /// it holds and the applied-behavior count of its objects is incremented. Returns true when
  /// the process terminated.
  bool CompleteTransition(ProcessId id);
  /// Rolls the current transition back: the process stays in its state with no transition
  /// begun and keeps what it holds, so that the next BeginTransition starts an action afresh.
  void AbortTransition(ProcessId id);
  /// Ends a live process as failed: it releases everything it holds without counting its
  /// behavior as applied to its objects. Its behavior is not started again on the objects in
  /// `not_again` (SpawnProcesses skips them for that behavior; other behaviors may use them),
  /// so a failure that would repeat does not restart without end.
  void FailProcess(ProcessId id, const std::vector<ResourceIndex>& not_again = {});
  /// Withdraws the preemptive resources (arm, gripper) of a process.
  void WithdrawPreemptive(ProcessId id);
  /// Resources a process holds, in index order.
  std::vector<ResourceIndex> Held(ProcessId id) const;
  /// The resource a condition ref of the process is bound to, if any.
  std::optional<ResourceIndex> Bound(ProcessId id, const std::string& ref) const;

  /// Live processes of a behavior.
  int LiveInstances(std::size_t behavior) const;
  /// True when every process is terminated.
  bool AllTerminated() const;
  /// One line per blocked condition of a process: what it waits for and who holds it.
  std::vector<std::string> DescribeWait(ProcessId id) const;

 private:
  ResourceView View() const { return {resources_, owners_}; }
  std::vector<BehaviorEntry> behaviors_;
  std::vector<Resource> resources_;
  std::vector<ProcessId> owners_;
  std::vector<Process> processes_;
  std::vector<int> instances_created_;
  std::vector<std::vector<bool>> failed_on_;  ///< [behavior][resource]: a process of it failed.
  mutable StatusWorkspace ws_;
};

inline void Demand(bool ok) {
  if (!ok) std::abort();
}

inline ReferenceKernel::ReferenceKernel(std::vector<BehaviorEntry> behaviors,
                                        std::vector<Resource> resources)
    : behaviors_(std::move(behaviors)),
      resources_(std::move(resources)),
      owners_(resources_.size(), kNoProcess),
      instances_created_(behaviors_.size(), 0) {}

inline ResourceIndex ReferenceKernel::AddResource(Resource r) {
  resources_.push_back(std::move(r));
  owners_.push_back(kNoProcess);
  return resources_.size() - 1;
}

inline void ReferenceKernel::SetResourcePose(ResourceIndex r, const Pose& pose) {
  resources_.at(r).pose = pose;
}

inline int ReferenceKernel::LiveInstances(std::size_t behavior) const {
  int n = 0;
  for (const auto& p : processes_) {
    if (p.behavior == behavior && p.status != ProcessStatus::kTerminated) ++n;
  }
  return n;
}

inline std::vector<ProcessId> ReferenceKernel::SpawnProcesses() {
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
      const ConditionCheck check =
          ReferenceCheckConditions(start, kNoBindings, kNoProcess, View(), ws_);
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

inline ReferenceKernel::NextTransition ReferenceKernel::Next(ProcessId id) const {
  const Process& p = process(id);
  const Behavior& beh = *behaviors_[p.behavior].behavior;
  NextTransition out;
  if (p.current_transition) {
    out.transition = *p.current_transition;
    out.check = ReferenceCheckConditions(beh.transitions()[out.transition].conditions, p.bindings,
                                         id, View(), ws_);
    return out;
  }
  const auto outgoing = beh.Outgoing(p.state);
  Demand(!outgoing.empty());
  std::optional<NextTransition> first_ready;
  std::optional<NextTransition> first;
  for (std::size_t t : outgoing) {
    NextTransition nt{
        t, ReferenceCheckConditions(beh.transitions()[t].conditions, p.bindings, id, View(), ws_)};
    if (nt.check.can_run) return nt;
    if (nt.check.ready && !first_ready) first_ready = nt;
    if (!first) first = nt;
  }
  return first_ready ? *first_ready : *first;
}

inline ProcessStatus ReferenceKernel::EvaluateStatus(ProcessId id) const {
  const Process& p = process(id);
  if (p.status == ProcessStatus::kTerminated) return p.status;
  return Next(id).check.ready ? ProcessStatus::kReady : ProcessStatus::kBlocked;
}

inline void ReferenceKernel::SetStatus(ProcessId id, ProcessStatus status) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  Demand(p.status != ProcessStatus::kTerminated && status != ProcessStatus::kTerminated);
  if (status == ProcessStatus::kActive) {
    for (const auto& q : processes_) Demand(q.id == id || q.status != ProcessStatus::kActive);
  }
  p.status = status;
}

inline std::size_t ReferenceKernel::BeginTransition(ProcessId id) {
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

inline bool ReferenceKernel::CompleteTransition(ProcessId id) {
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

inline void ReferenceKernel::AbortTransition(ProcessId id) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  Demand(p.status != ProcessStatus::kTerminated && p.current_transition.has_value());
  p.current_transition.reset();
}

inline void ReferenceKernel::FailProcess(ProcessId id,
                                         const std::vector<ResourceIndex>& not_again) {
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

inline void ReferenceKernel::WithdrawPreemptive(ProcessId id) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  for (ResourceIndex r = 0; r < resources_.size(); ++r) {
    if (owners_[r] == id && resources_[r].preemptive) owners_[r] = kNoProcess;
  }
  // Preemptive refs are re-bound on the next acquisition.
  for (auto it = p.bindings.begin(); it != p.bindings.end();) {
    it = resources_[it->second].preemptive ? p.bindings.erase(it) : std::next(it);
  }
}

inline std::vector<ResourceIndex> ReferenceKernel::Held(ProcessId id) const {
  std::vector<ResourceIndex> out;
  for (ResourceIndex r = 0; r < resources_.size(); ++r) {
    if (owners_[r] == id) out.push_back(r);
  }
  return out;
}

inline std::optional<ResourceIndex> ReferenceKernel::Bound(ProcessId id,
                                                           const std::string& ref) const {
  const auto& b = process(id).bindings;
  auto it = b.find(ref);
  if (it == b.end()) return std::nullopt;
  return it->second;
}

inline bool ReferenceKernel::AllTerminated() const {
  for (const auto& p : processes_) {
    if (p.status != ProcessStatus::kTerminated) return false;
  }
  return true;
}

// The same wording as Kernel::DescribeWait, from this kernel's own state (compared line for
// line by the differential test).
inline std::vector<std::string> ReferenceKernel::DescribeWait(ProcessId id) const {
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

}  // namespace robosched::reference
