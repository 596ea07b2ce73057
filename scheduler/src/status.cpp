#include "robosched/scheduler/status.hpp"

#include <algorithm>
#include <limits>
#include <utility>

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

// The applied-behavior counts of Match: all an exact pool's member still has to satisfy.
bool AppliedHolds(const Condition& c, const Resource& r) {
  const bool never_applied = r.applied.empty();  // every count is 0: no lookup by name
  for (const auto& a : c.applied) {
    const int n = never_applied ? 0 : r.AppliedCount(a.behavior);
    if (n < a.at_least || (a.at_most && n > *a.at_most)) return false;
  }
  return true;
}

}  // namespace

namespace {

bool TypesDiffer(const std::string& a, const std::string& b) {
  // Most types differ in length or first letter: no call to compare them.
  return a.size() != b.size() || (!a.empty() && a[0] != b[0]) || a != b;
}

// The structure is trivial (see BoundResources): each condition is a group of its own and no
// resource is a candidate of two of them.
bool Trivial(std::span<const Condition> conditions, BoundResources bound) {
  const std::size_t n = conditions.size();
  for (std::size_t c = 0; c + 1 < n; ++c) {
    for (std::size_t d = c + 1; d < n; ++d) {
      if (TypesDiffer(conditions[c].type, conditions[d].type)) continue;
      if (bound[c] != kUnassigned && bound[d] != kUnassigned && bound[c] != bound[d]) continue;
      return false;
    }
  }
  return true;
}

// Calls f(r, availability) for each resource that may serve condition `c` (it matches and is
// held, free or withdrawable), in increasing index order, until f returns false.
template <class F>
void ForEachCandidate(const Condition& cond, ResourceIndex bound, const ConditionPool* pool,
                      ProcessId self, const ResourceView& view, F&& f) {
  const std::size_t nr = view.resources.size();
  const CandidatePool* members = pool != nullptr ? pool->pool : nullptr;
  const bool exact = members != nullptr && pool->exact;
  if (bound != kUnassigned) {
    const bool matches =
        bound < nr && (exact ? std::binary_search(members->begin(), members->end(), bound) &&
                                   AppliedHolds(cond, view.resources[bound])
                             : Match(cond, view.resources[bound]));
    const Avail a = matches ? Availability(view, bound, self) : Avail::kNone;
    if (a != Avail::kNone) f(bound, a);
    return;
  }
  auto consider = [&](ResourceIndex r) {
    const Avail a = Availability(view, r, self);
    if (a == Avail::kNone) return true;
    if (exact ? !AppliedHolds(cond, view.resources[r]) : !Match(cond, view.resources[r])) {
      return true;
    }
    return f(r, a);
  };
  if (members != nullptr) {
    for (ResourceIndex r : *members) {
      if (!consider(r)) return;
    }
  } else {
    for (ResourceIndex r = 0; r < nr; ++r) {
      if (!consider(r)) return;
    }
  }
}

// The first candidate of condition `c` in preference order (held, free, withdrawable; then
// index) and its availability; kUnassigned and kNone when nothing may serve it. ForEachCandidate
// keeping the best, written out: a candidate no more available than the best so far is not
// matched at all, and a held one ends the scan (nothing comes before it).
[[gnu::always_inline]] inline std::pair<ResourceIndex, Avail> BestCandidate(
    const Condition& cond, ResourceIndex bound, const ConditionPool* pool, ProcessId self,
    const ResourceView& view) {
  const CandidatePool* members = pool != nullptr ? pool->pool : nullptr;
  const bool exact = members != nullptr && pool->exact;
  auto matches = [&](ResourceIndex r) {
    return exact ? AppliedHolds(cond, view.resources[r]) : Match(cond, view.resources[r]);
  };
  if (bound != kUnassigned) {
    if (bound >= view.resources.size()) return {kUnassigned, Avail::kNone};
    const Avail a = Availability(view, bound, self);
    if (a == Avail::kNone || !matches(bound) ||
        (exact && !std::binary_search(members->begin(), members->end(), bound))) {
      return {kUnassigned, Avail::kNone};
    }
    return {bound, a};
  }
  ResourceIndex best = kUnassigned;
  Avail best_avail = Avail::kNone;
  auto consider = [&](ResourceIndex r) {  // true: stop
    const Avail a = Availability(view, r, self);
    if (a >= best_avail || !matches(r)) return false;
    best = r;
    best_avail = a;
    return a == Avail::kHeld;
  };
  if (members != nullptr) {
    for (ResourceIndex r : *members) {
      if (consider(r)) break;
    }
  } else {
    for (ResourceIndex r = 0; r < view.resources.size(); ++r) {
      if (consider(r)) break;
    }
  }
  return {best, best_avail};
}

// The trivial structure's answer: each condition's first candidate into `best`; returns the
// least availability among them (kNone when one has no candidate at all).
[[gnu::always_inline]] inline Avail TrivialAssign(std::span<const Condition> conditions,
                                                  BoundResources bound,
                                                  std::span<const ConditionPool> pools,
                                                  ProcessId self, const ResourceView& view,
                                                  std::vector<ResourceIndex>& best) {
  best.resize(conditions.size());
  Avail worst = Avail::kHeld;
  for (std::size_t c = 0; c < conditions.size(); ++c) {
    const auto [r, a] =
        BestCandidate(conditions[c], bound[c], c < pools.size() ? &pools[c] : nullptr, self, view);
    best[c] = r;
    worst = std::max(worst, a);
  }
  return worst;
}

// The candidates and groups of one check, built once in the workspace; Evaluate then decides
// Equation (1) (max_avail = kFree) or (2) (kWithdrawable) on them.
class Check {
 public:
  Check(std::span<const Condition> conditions, BoundResources bound, ProcessId self,
        const ResourceView& view, StatusWorkspace& ws, std::span<const ConditionPool> pools)
      : self_(self), view_(view), ws_(ws), n_(conditions.size()) {
    const std::size_t nr = view.resources.size();
    auto pool_of = [&](std::size_t c) { return c < pools.size() ? &pools[c] : nullptr; };
    if (!ws.general_path_only && Trivial(conditions, bound)) {
      // Each condition alone: all that counts is its first candidate in preference order.
      trivial_ = true;
      ++ws.fast_checks;
      TrivialAssign(conditions, bound, pools, self, view, ws.best);
      return;
    }
    if (ws.candidates.size() < n_) ws.candidates.resize(n_);
    if (ws.match_of_resource.size() < nr) {
      ws.match_of_resource.resize(nr, -1);
      ws.visit_mark.resize(nr, 0);
      ws.claimed_by_group.resize(nr, -1);
    }
    // Candidates per condition, in preference order: held, free, withdrawable; then index.
    for (std::size_t c = 0; c < n_; ++c) {
      auto& cand = ws.candidates[c];
      cand.clear();
      bool sorted = true;  // already in preference order (then index)
      Avail last = Avail::kHeld;
      ForEachCandidate(conditions[c], bound[c], pool_of(c), self, view,
                       [&](ResourceIndex r, Avail a) {
                         sorted = sorted && a >= last;
                         last = a;
                         cand.push_back(r);
                         return true;
                       });
      if (!sorted) {
        std::stable_sort(cand.begin(), cand.end(), [&](ResourceIndex a, ResourceIndex b) {
          return Availability(view, a, self) < Availability(view, b, self);
        });
      }
    }

    // Groups G_g of identical conditions (unbound ones with the same requirements).
    ws.group_of_condition.assign(n_, -1);
    for (std::size_t c = 0; c < n_; ++c) {
      if (ws.group_of_condition[c] >= 0) continue;
      ws.group_of_condition[c] = groups_;
      if (bound[c] == kUnassigned) {
        for (std::size_t d = c + 1; d < n_; ++d) {
          if (bound[d] == kUnassigned && ws.group_of_condition[d] < 0 &&
              conditions[c].SameRequirements(conditions[d])) {
            ws.group_of_condition[d] = groups_;
          }
        }
      }
      ++groups_;
    }
    // Fast path: if no resource is a candidate of two groups, counting per group is exact.
    for (std::size_t c = 0; c < n_ && disjoint_; ++c) {
      for (ResourceIndex r : ws.candidates[c]) {
        int& g = ws.claimed_by_group[r];
        if (g < 0) {
          g = ws.group_of_condition[c];
        } else if (g != ws.group_of_condition[c]) {
          disjoint_ = false;
          break;
        }
      }
    }
    for (std::size_t c = 0; c < n_; ++c) {
      for (ResourceIndex r : ws.candidates[c]) ws.claimed_by_group[r] = -1;
    }
  }

  bool disjoint() const { return disjoint_; }

  // Equation (1) or (2); `assign` receives the resource of each condition (kUnassigned where
  // none is left).
  bool Evaluate(Avail max_avail, std::vector<ResourceIndex>& assign) {
    if (!disjoint_) return MaxMatching(n_, view_, self_, max_avail, ws_, assign) == n_;
    assign.assign(n_, kUnassigned);
    bool ok = true;
    if (trivial_) {
      // One group per condition: it takes its first candidate if that is available enough (a
      // later one is no more available).
      for (std::size_t c = 0; c < n_; ++c) {
        const ResourceIndex r = ws_.best[c];
        if (r != kUnassigned && Availability(view_, r, self_) <= max_avail) {
          assign[c] = r;
        } else {
          ok = false;
        }
      }
      return ok;
    }
    // Equation (1)/(2) per group: m_g <= |H_g| + |V_g| (+ |W_g|); members take the
    // group's candidates in preference order.
    for (int g = 0; g < groups_; ++g) {
      std::size_t next = 0;
      for (std::size_t c = 0; c < n_; ++c) {
        if (ws_.group_of_condition[c] != g) continue;
        const std::vector<ResourceIndex>& cand = ws_.candidates[c];
        while (next < cand.size() && Availability(view_, cand[next], self_) > max_avail) ++next;
        if (next < cand.size()) {
          assign[c] = cand[next++];
        } else {
          ok = false;
        }
      }
    }
    return ok;
  }

 private:
  ProcessId self_;
  const ResourceView& view_;
  StatusWorkspace& ws_;
  std::size_t n_;
  int groups_ = 0;
  bool disjoint_ = true;
  bool trivial_ = false;
};

// The bound resource of each condition from a map of bindings, in the workspace.
BoundResources BoundOf(std::span<const Condition> conditions,
                       const std::map<std::string, ResourceIndex>& bindings, StatusWorkspace& ws) {
  ws.bound_of_condition.assign(conditions.size(), kUnassigned);
  if (bindings.empty()) return ws.bound_of_condition;
  for (std::size_t c = 0; c < conditions.size(); ++c) {
    if (conditions[c].ref.empty()) continue;
    const auto it = bindings.find(conditions[c].ref);
    if (it == bindings.end()) continue;
    // A binding to kUnassigned is still a binding (to no resource of the table).
    ws.bound_of_condition[c] = it->second == kUnassigned ? kUnassigned - 1 : it->second;
  }
  return ws.bound_of_condition;
}

}  // namespace

ConditionCheck CheckConditions(std::span<const Condition> conditions, BoundResources bound,
                               ProcessId self, const ResourceView& view, StatusWorkspace& ws,
                               std::span<const ConditionPool> pools) {
  Check check(conditions, bound, self, view, ws, pools);
  ConditionCheck out;
  out.used_matching = !check.disjoint();
  out.can_run = check.Evaluate(Avail::kFree, out.assignment);
  if (out.can_run) {
    out.ready = true;
    return out;
  }
  out.ready = check.Evaluate(Avail::kWithdrawable, out.assignment);
  for (std::size_t c = 0; c < conditions.size(); ++c) {
    if (out.assignment[c] == kUnassigned) out.unmatched.push_back(c);
  }
  return out;
}

ConditionCheck CheckConditions(std::span<const Condition> conditions,
                               const std::map<std::string, ResourceIndex>& bindings, ProcessId self,
                               const ResourceView& view, StatusWorkspace& ws,
                               std::span<const ConditionPool> pools) {
  return CheckConditions(conditions, BoundOf(conditions, bindings, ws), self, view, ws, pools);
}

bool DistinctTypes(std::span<const Condition> conditions) {
  for (std::size_t c = 0; c + 1 < conditions.size(); ++c) {
    for (std::size_t d = c + 1; d < conditions.size(); ++d) {
      if (!TypesDiffer(conditions[c].type, conditions[d].type)) return false;
    }
  }
  return true;
}

Verdict AssignConditions(std::span<const Condition> conditions, BoundResources bound,
                         ProcessId self, const ResourceView& view, StatusWorkspace& ws,
                         std::span<const ConditionPool> pools, bool distinct_types) {
  if (!ws.general_path_only && (distinct_types || Trivial(conditions, bound))) {
    // Check's trivial path in one pass: each condition takes its first candidate; the least
    // available of them decides Eq. (1) and (2), and the assignment of either is the same
    // (Eq. 2's leaves unassigned only the conditions without any candidate).
    ++ws.fast_checks;
    const Avail worst = TrivialAssign(conditions, bound, pools, self, view, ws.assign);
    return worst <= Avail::kFree           ? Verdict::kCanRun
           : worst <= Avail::kWithdrawable ? Verdict::kReady
                                           : Verdict::kNeither;
  }
  Check check(conditions, bound, self, view, ws, pools);
  if (check.Evaluate(Avail::kFree, ws.assign)) return Verdict::kCanRun;
  return check.Evaluate(Avail::kWithdrawable, ws.assign) ? Verdict::kReady : Verdict::kNeither;
}

Verdict AssignConditions(std::span<const Condition> conditions,
                         const std::map<std::string, ResourceIndex>& bindings, ProcessId self,
                         const ResourceView& view, StatusWorkspace& ws,
                         std::span<const ConditionPool> pools) {
  return AssignConditions(conditions, BoundOf(conditions, bindings, ws), self, view, ws, pools);
}

bool ConditionsHold(std::span<const Condition> conditions, BoundResources bound, ProcessId self,
                    const ResourceView& view, StatusWorkspace& ws,
                    std::span<const ConditionPool> pools, bool counting_withdrawable,
                    bool distinct_types) {
  const Avail max_avail = counting_withdrawable ? Avail::kWithdrawable : Avail::kFree;
  if (!ws.general_path_only && (distinct_types || Trivial(conditions, bound))) {
    // Check's trivial path, stopping at the first condition whose first candidate is not
    // available enough.
    ++ws.fast_checks;
    for (std::size_t c = 0; c < conditions.size(); ++c) {
      const Avail a =
          BestCandidate(conditions[c], bound[c], c < pools.size() ? &pools[c] : nullptr, self, view)
              .second;
      if (a > max_avail) return false;
    }
    return true;
  }
  Check check(conditions, bound, self, view, ws, pools);
  // Equation (1) implies (2): one evaluation decides either.
  return check.Evaluate(max_avail, ws.assign);
}

bool ConditionsHold(std::span<const Condition> conditions,
                    const std::map<std::string, ResourceIndex>& bindings, ProcessId self,
                    const ResourceView& view, StatusWorkspace& ws,
                    std::span<const ConditionPool> pools, bool counting_withdrawable) {
  return ConditionsHold(conditions, BoundOf(conditions, bindings, ws), self, view, ws, pools,
                        counting_withdrawable);
}

}  // namespace robosched
