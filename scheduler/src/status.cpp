#include "robosched/scheduler/status.hpp"

#include <algorithm>
#include <limits>

namespace robosched {

const char* ToString(ProcessStatus s) {
  switch (s) {
    case ProcessStatus::kReady:
      return "ready";
    case ProcessStatus::kBlocked:
      return "blocked";
    case ProcessStatus::kActive:
      return "active";
    case ProcessStatus::kTerminated:
      return "terminated";
  }
  return "?";
}

namespace {

enum class Avail { kHeld = 0, kFree = 1, kWithdrawable = 2, kNone = 3 };

Avail Availability(const ResourceView& v, ResourceIndex r, ProcessId self) {
  const ProcessId o = v.owners[r];
  if (o == self && self != kNoProcess) return Avail::kHeld;
  if (o == kNoProcess) return Avail::kFree;
  return v.resources[r].preemptive ? Avail::kWithdrawable : Avail::kNone;
}

// Kuhn's augmenting path from condition c; resources limited to availability <= max_avail.
bool Augment(std::size_t c, const ResourceView& v, ProcessId self, Avail max_avail,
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
std::size_t MaxMatching(std::size_t n, const ResourceView& v, ProcessId self, Avail max_avail,
                        StatusWorkspace& ws, std::vector<ResourceIndex>& assign) {
  // Augment only touches the candidates' entries: reset those (they are -1 between checks).
  for (std::size_t c = 0; c < n; ++c) {
    for (ResourceIndex r : ws.candidates[c]) ws.match_of_resource[r] = -1;
  }
  assign.assign(n, kUnassigned);
  std::size_t matched = 0;
  for (std::size_t c = 0; c < n; ++c) {
    if (ws.visit_epoch == std::numeric_limits<int>::max()) {
      std::fill(ws.visit_mark.begin(), ws.visit_mark.end(), 0);
      ws.visit_epoch = 0;
    }
    ++ws.visit_epoch;
    if (Augment(c, v, self, max_avail, ws, assign)) ++matched;
  }
  return matched;
}

}  // namespace

ConditionCheck CheckConditions(std::span<const Condition> conditions,
                               const std::map<std::string, ResourceIndex>& bindings, ProcessId self,
                               const ResourceView& view, StatusWorkspace& ws,
                               std::span<const CandidatePool* const> pools) {
  const std::size_t n = conditions.size();
  const std::size_t nr = view.resources.size();
  ConditionCheck out;
  if (ws.candidates.size() < n) ws.candidates.resize(n);
  if (ws.match_of_resource.size() < nr) {
    ws.match_of_resource.resize(nr, -1);
    ws.visit_mark.resize(nr, 0);
    ws.claimed_by_group.resize(nr, -1);
  }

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
    const CandidatePool* pool = c < pools.size() ? pools[c] : nullptr;
    if (pool != nullptr) {
      for (ResourceIndex r : *pool) {
        if (Availability(view, r, self) == Avail::kNone) continue;
        if (Match(cond, view.resources[r])) cand.push_back(r);
      }
    } else {
      for (ResourceIndex r = 0; r < nr; ++r) {
        if (Availability(view, r, self) == Avail::kNone) continue;
        if (Match(cond, view.resources[r])) cand.push_back(r);
      }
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
  for (std::size_t c = 0; c < n; ++c) {
    for (ResourceIndex r : ws.candidates[c]) ws.claimed_by_group[r] = -1;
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

}  // namespace robosched
