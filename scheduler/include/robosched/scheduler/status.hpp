#pragma once
/// @file status.hpp
/// Process status from Equations (1) and (2) of the paper, with grouped identical conditions
/// and a bipartite assignment when groups can match the same resource.

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "robosched/behaviors/condition.hpp"

namespace robosched {

/// Index of a process in the process table.
using ProcessId = int;
/// Index of a resource in the resource table.
using ResourceIndex = std::size_t;
/// No owner / no process.
inline constexpr ProcessId kNoProcess = -1;
/// Marks a condition left without a resource in an assignment.
inline constexpr ResourceIndex kUnassigned = static_cast<ResourceIndex>(-1);

/// The four process lists of Sec. 2.2.
enum class ProcessStatus { kReady, kBlocked, kActive, kTerminated };
const char* ToString(ProcessStatus s);

/// What a process may use: the resource table and who holds each resource.
struct ResourceView {
  std::span<const Resource> resources;
  std::span<const ProcessId> owners;  ///< kNoProcess where free.
};

/// The result of checking one transition's conditions for one process.
struct ConditionCheck {
  bool can_run = false;  ///< Equation (1): held + free resources satisfy every condition.
  bool ready = false;    ///< Equation (2): also counting preemptive resources held by others.
  /// Per condition, the resource chosen (held first, then free, then withdrawable);
  /// kUnassigned where nothing is available. From Eq. (1) if it holds, else from Eq. (2).
  std::vector<ResourceIndex> assignment;
  /// Conditions that could not be satisfied even by Eq. (2), for reports.
  std::vector<std::size_t> unmatched;
  bool used_matching = false;  ///< True when groups overlapped and bipartite matching decided.
};

/// Scratch buffers reused across evaluations (keeps the hot path allocation-free). A check
/// touches and resets only the entries of its candidate resources, so it costs what its
/// candidates cost, not the size of the resource table.
struct StatusWorkspace {
  std::vector<std::vector<ResourceIndex>> candidates;
  std::vector<int> match_of_resource;  ///< Reset for the candidates at each matching.
  std::vector<int> visit_mark;
  std::vector<int> group_of_condition;
  std::vector<int> claimed_by_group;  ///< -1 everywhere between checks.
  /// Per condition, its bound resource, for the overloads that take a map of bindings.
  std::vector<ResourceIndex> bound_of_condition;
  std::vector<ResourceIndex> assign;  ///< The assignment of a check that returns none.
  std::vector<ResourceIndex> best;    ///< The fast path's first candidate per condition.
  int visit_epoch = 0;
  /// For tests: never take the trivial-structure fast path (see BoundResources).
  bool general_path_only = false;
  std::size_t fast_checks = 0;  ///< Checks that took the fast path (counts up; for tests).
};

/// Per condition, the resource its ref is bound to; kUnassigned where the condition is unbound
/// (an empty ref, or a ref without a binding). A bound index outside the resource table matches
/// nothing. A bound condition is a group of its own.
///
/// When the structure is trivial, a check builds no candidate lists, no groups and makes no
/// disjointness pass: every two conditions have different types, or are both bound to different
/// resources. Then no two unbound conditions have the same requirements (each is a group of its
/// own), and no resource is a candidate of two conditions (a candidate has its condition's
/// type), so each condition takes its own first candidate in preference order if that one is
/// available enough; the answers are those of the general path.
using BoundResources = std::span<const ResourceIndex>;

/// True when no two of `conditions` have the same type: then the structure is trivial whatever
/// the bindings (see BoundResources). A caller that checks the same conditions many times (the
/// kernel, once per transition) computes it once and passes it as `distinct_types` to
/// AssignConditions and ConditionsHold, which then do not test the structure per check.
bool DistinctTypes(std::span<const Condition> conditions);

/// The resources that may match one condition, in increasing index order: every resource of
/// the condition's type, or of its type with the feature value it requires. A superset of the
/// matches (each candidate is still checked with Match).
using CandidatePool = std::vector<ResourceIndex>;

/// One condition's candidate pool as an index keeps it. With `exact` set, every member has the
/// condition's type and satisfies its feature requirements (the pool is keyed by its one
/// equality requirement, or by its type when it has none), and a resource of that type left
/// out of the pool cannot match the condition: membership stands for the type and feature part
/// of Match, and only the applied-behavior counts are checked.
struct ConditionPool {
  const CandidatePool* pool = nullptr;  ///< nullptr: scan every resource.
  bool exact = false;
};

/// Checks `conditions` for process `self` (which holds the resources whose owner is `self`).
/// `bindings` restrict conditions with a bound ref to that resource. A check for creating a
/// process passes kNoProcess as `self` and no bindings.
///
/// `pools`, when given, has one entry per condition: the candidate pool of that condition
/// (a null pool: scan every resource). Without pools every resource is scanned.
ConditionCheck CheckConditions(std::span<const Condition> conditions,
                               const std::map<std::string, ResourceIndex>& bindings, ProcessId self,
                               const ResourceView& view, StatusWorkspace& ws,
                               std::span<const ConditionPool> pools = {});
/// The same with the bound resource of each condition (`bound` has one entry per condition).
ConditionCheck CheckConditions(std::span<const Condition> conditions, BoundResources bound,
                               ProcessId self, const ResourceView& view, StatusWorkspace& ws,
                               std::span<const ConditionPool> pools = {});

/// What CheckConditions decides, without building its result.
enum class Verdict { kNeither, kReady, kCanRun };
/// CheckConditions' can_run and ready as one verdict, and its assignment in `ws.assign` (valid
/// until the workspace's next use). Allocates nothing once the workspace has grown.
Verdict AssignConditions(std::span<const Condition> conditions,
                         const std::map<std::string, ResourceIndex>& bindings, ProcessId self,
                         const ResourceView& view, StatusWorkspace& ws,
                         std::span<const ConditionPool> pools);
/// `distinct_types`: DistinctTypes(conditions) is known to hold (false: not known).
Verdict AssignConditions(std::span<const Condition> conditions, BoundResources bound,
                         ProcessId self, const ResourceView& view, StatusWorkspace& ws,
                         std::span<const ConditionPool> pools, bool distinct_types = false);

/// The verdict of CheckConditions alone, without the assignment: Equation (2) (ready) with
/// `counting_withdrawable`, else Equation (1) (can run). Allocates nothing once the workspace
/// has grown.
bool ConditionsHold(std::span<const Condition> conditions,
                    const std::map<std::string, ResourceIndex>& bindings, ProcessId self,
                    const ResourceView& view, StatusWorkspace& ws,
                    std::span<const ConditionPool> pools, bool counting_withdrawable);
/// `distinct_types`: as for AssignConditions.
bool ConditionsHold(std::span<const Condition> conditions, BoundResources bound, ProcessId self,
                    const ResourceView& view, StatusWorkspace& ws,
                    std::span<const ConditionPool> pools, bool counting_withdrawable,
                    bool distinct_types = false);

}  // namespace robosched
