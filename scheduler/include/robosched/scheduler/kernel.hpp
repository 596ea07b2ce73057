#pragma once
/// @file kernel.hpp
/// The scheduler kernel: the process table, resource ownership and process status. Only the
/// kernel changes them; the simulator and executors ask, the kernel decides.

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "robosched/behaviors/behavior.hpp"
#include "robosched/scheduler/status.hpp"

namespace robosched {

/// A behavior as the kernel runs it: the machine plus its scheduling parameters.
struct BehaviorEntry {
  const Behavior* behavior = nullptr;  ///< Not owned; outlives the kernel.
  int priority = 0;                    ///< Lower number = higher priority.
  int instance_limit = -1;             ///< Live processes at once; -1 = unlimited.
};

/// A process's condition refs and the resources they are bound to. The kernel numbers the
/// distinct non-empty condition refs of each behavior in string order (the slots); each slot is
/// bound to a resource or not. Reads like a std::map<std::string, ResourceIndex> of the bound
/// refs (iteration as (ref, resource) pairs in ref order, find, count, at); binding and
/// unbinding a slot never allocate. The table of ref names is its kernel's: a Bindings is read
/// while that kernel lives.
class Bindings {
 public:
  using value_type = std::pair<const std::string&, ResourceIndex>;
  class const_iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = Bindings::value_type;
    using difference_type = std::ptrdiff_t;
    using reference = value_type;
    struct pointer {
      value_type entry;
      const value_type* operator->() const { return &entry; }
    };
    const_iterator() = default;
    value_type operator*() const { return {b_->ref(s_), b_->slot(s_)}; }
    pointer operator->() const { return {**this}; }
    const_iterator& operator++() {
      s_ = b_->NextBound(s_ + 1);
      return *this;
    }
    const_iterator operator++(int) {
      const_iterator was = *this;
      ++*this;
      return was;
    }
    bool operator==(const const_iterator& o) const { return s_ == o.s_; }

   private:
    friend class Bindings;
    const_iterator(const Bindings* b, std::size_t s) : b_(b), s_(s) {}
    const Bindings* b_ = nullptr;
    std::size_t s_ = 0;
  };
  using iterator = const_iterator;

  Bindings() = default;
  /// Every slot of `refs` (distinct, in increasing order; outlives this) unbound.
  explicit Bindings(std::span<const std::string* const> refs);
  Bindings(const Bindings& o);
  Bindings(Bindings&& o) noexcept;  ///< Leaves `o` without slots.
  Bindings& operator=(const Bindings& o);
  Bindings& operator=(Bindings&& o) noexcept;

  // ---- slots ----
  std::size_t slots() const { return slots_; }
  const std::string& ref(std::size_t slot) const { return *refs_[slot]; }
  /// The resource of a slot; kUnassigned where it is unbound.
  ResourceIndex slot(std::size_t slot) const { return data()[slot]; }
  void Bind(std::size_t slot, ResourceIndex r) { data()[slot] = r; }
  void Unbind(std::size_t slot) { data()[slot] = kUnassigned; }
  /// The slot of `ref`, or slots() when it is none of them.
  std::size_t SlotOf(const std::string& ref) const;

  // ---- the bound refs, as a map ----
  const_iterator begin() const { return {this, NextBound(0)}; }
  const_iterator end() const { return {this, slots_}; }
  const_iterator find(const std::string& ref) const;
  std::size_t count(const std::string& ref) const { return find(ref) == end() ? 0 : 1; }
  /// The resource bound to `ref`; throws std::out_of_range when it is unbound.
  ResourceIndex at(const std::string& ref) const;
  std::size_t size() const;
  bool empty() const { return begin() == end(); }
  std::map<std::string, ResourceIndex> ToMap() const { return {begin(), end()}; }
  /// The same bound refs to the same resources.
  friend bool operator==(const Bindings& a, const Bindings& b);

 private:
  friend class Kernel;  // reads the slots in one pass (Kernel::BoundOf)
  static constexpr std::size_t kInline = 2;
  std::size_t NextBound(std::size_t s) const {
    while (s < slots_ && data()[s] == kUnassigned) ++s;
    return s;
  }
  ResourceIndex* data() { return heap_ ? heap_.get() : inline_; }
  const ResourceIndex* data() const { return heap_ ? heap_.get() : inline_; }

  const std::string* const* refs_ = nullptr;
  std::size_t slots_ = 0;
  ResourceIndex inline_[kInline] = {kUnassigned, kUnassigned};  ///< The slots, when they fit.
  std::unique_ptr<ResourceIndex[]> heap_;                       ///< The slots, otherwise.
};

/// A process: an instance of a behavior with its own logical state. Copyable value.
struct Process {
  ProcessId id = kNoProcess;
  std::size_t behavior = 0;  ///< Index into the kernel's behaviors.
  int instance = 0;          ///< 1-based count of processes of this behavior.
  std::string name;          ///< "<behavior>#<instance>".
  std::size_t state = 0;
  ProcessStatus status = ProcessStatus::kBlocked;
  /// The transition whose action has begun and is not complete (running or interrupted).
  std::optional<std::size_t> current_transition;
  Bindings bindings;    ///< Condition ref -> resource.
  bool failed = false;  ///< Terminated by FailProcess, not by reaching a final state.
};

/// The process table and resource ownership. Not copyable (behaviors are referenced).
///
/// Incremental: conditions find their candidates through an index from resource type (and the
/// feature value a condition requires) to resources, built once per kernel; a behavior is
/// checked for new processes only after something it depends on changed (a matching resource
/// arrived or was released, or one of its processes ended); every process keeps the list of
/// what it holds. So an operation costs what it touches, not the size of the tables; the
/// answers are those of evaluating Equations (1) and (2) from scratch (the differential tests
/// hold the kernel to a from-scratch reference).
class Kernel {
 public:
  Kernel(std::vector<BehaviorEntry> behaviors, std::vector<Resource> resources);
  Kernel(const Kernel&) = delete;
  Kernel& operator=(const Kernel&) = delete;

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
  struct NextTransition {
    std::size_t transition = 0;
    ConditionCheck check;
  };
  NextTransition Next(ProcessId id) const;
  /// Status from Next(): kReady if Eq. (2) holds, kBlocked otherwise (for a live process).
  ProcessStatus EvaluateStatus(ProcessId id) const;
  /// Next(id).check.can_run, without building the check: Eq. (1) holds for the interrupted
  /// transition, or for one of the state's outgoing transitions.
  bool CanRun(ProcessId id) const;
  /// Appends to `out`, each once and in no particular order, the live processes whose
  /// EvaluateStatus may have changed since the last call (those created since among them; a
  /// SetStatus changes nothing there). A live process not reported has the EvaluateStatus it
  /// had then:
  /// whether Eq. (2) holds depends only on the process itself and on the non-preemptive
  /// resources its next transitions could use (who holds the arm or the gripper never changes
  /// it), and each of those changes reports the processes that watch it.
  void TakeStatusChanges(std::vector<ProcessId>& out);
  /// The outgoing transitions of `state` of behavior `behavior`, in declared order.
  std::span<const std::size_t> Outgoing(std::size_t behavior, std::size_t state) const {
    const std::size_t s = state_base_[behavior] + state;
    return {outgoing_.data() + outgoing_at_[s], outgoing_at_[s + 1] - outgoing_at_[s]};
  }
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
  /// The processes not terminated, in increasing id (creation) order.
  const std::vector<ProcessId>& live() const { return live_ids_; }
  /// True when every process is terminated.
  bool AllTerminated() const;
  /// One line per blocked condition of a process: what it waits for and who holds it.
  std::vector<std::string> DescribeWait(ProcessId id) const;

 private:
  /// Index of a candidate pool: a resource type, or a type with one required feature value.
  using PoolKey = std::size_t;
  ResourceView View() const { return {resources_, owners_}; }
  /// The pool key of `c`; `exact` tells whether its pool is exact for it (ConditionPool).
  PoolKey KeyOf(const Condition& c, bool& exact);
  void IndexResource(ResourceIndex r);
  void Acquire(ResourceIndex r, ProcessId id);
  /// Marks `r` free and reports the change; the caller keeps the held lists.
  void Free(ResourceIndex r);
  /// Takes `r` out of the pools whose conditions can never match it again (an applied count
  /// above every such condition's upper limit: counts only grow), so that pools hold what can
  /// still be used, not every object that ever arrived.
  void PruneDead(ResourceIndex r);
  /// Marks the behaviors whose start conditions may match `r` for the next SpawnProcesses.
  void WakeSpawners(ResourceIndex r);
  void MarkDirty(std::size_t behavior);
  void Terminate(Process& p);
  /// The bound resource of each condition of transition row `row` of `p`, in bound_ (until
  /// the next call).
  BoundResources BoundOf(const Process& p, std::size_t row) const;
  /// The slot of each condition of transition row `row` (kNoSlot: an empty ref).
  const std::uint32_t* SlotsOf(std::size_t row) const {
    return condition_slots_.data() + condition_at_[row];
  }
  ConditionCheck Check(const Process& p, std::size_t transition) const;
  bool Holds(const Process& p, std::size_t transition, bool counting_withdrawable) const;

  // Status-change reports. A watch is a process waiting on a resource (a bound ref) or on a
  // candidate pool (an unbound condition); it is stale once the process's generation moved on
  // (its next transitions changed, or it terminated) and is dropped when met.
  struct Watch {
    ProcessId process;
    std::uint32_t generation;
  };
  bool Current(const Watch& w) const;
  void AddWatch(std::vector<Watch>& list, ProcessId id);
  /// Registers a process's watches as it enters a state (for every outgoing transition);
  /// reports it.
  void Rewatch(ProcessId id);
  /// A non-preemptive resource changed (arrived, owner, applied counts): reports its watchers.
  void Notify(ResourceIndex r);
  void NotifyList(std::vector<Watch>& list);
  void MarkChanged(ProcessId id);

  std::vector<BehaviorEntry> behaviors_;
  std::vector<Resource> resources_;
  std::vector<ProcessId> owners_;
  /// Per resource, Resource::preemptive (fixed at arrival): the per-slice paths read it here,
  /// not from the resource table's wide entries.
  std::vector<char> preemptive_;
  std::vector<Process> processes_;
  std::vector<int> instances_created_;
  std::vector<int> live_;            ///< Live processes per behavior.
  std::vector<ProcessId> live_ids_;  ///< Increasing.
  ProcessId active_ = kNoProcess;
  /// Per process, the resources it holds in increasing index order.
  std::vector<std::vector<ResourceIndex>> held_;
  /// The emptied held lists of ended processes, for new processes to take over.
  std::vector<std::vector<ResourceIndex>> spare_held_;
  /// Per behavior, the objects a process of it failed on, increasing (never started again).
  std::vector<std::vector<ResourceIndex>> failed_on_;

  // The candidate index. Keys are interned once at construction from the behaviors'
  // conditions; a resource is entered in the pools of every key it can satisfy.
  /// The interned keys, numbered in order of interning, without a node or a string per key
  /// (a workload of many jobs has a key per job): key k is text[at[k]] up to text[at[k + 1]];
  /// slots is an open-addressing table (a power of two long, at most half full) of key + 1,
  /// 0 where empty.
  struct KeyTable {
    std::string text;
    std::vector<std::size_t> at{0};
    std::vector<std::uint32_t> slots;
    std::size_t size() const { return at.size() - 1; }
  };
  KeyTable keys_;
  std::string key_scratch_;  ///< The key being looked up (KeyOf, IndexResource).
  std::vector<CandidatePool> pools_;
  /// Rows of values in one array: row i is items[at[i]] up to items[at[i + 1]]; rows are
  /// appended (a new row is closed by pushing items.size() onto at).
  template <class T>
  struct Rows {
    std::vector<std::size_t> at{0};
    std::vector<T> items;
    std::span<const T> operator[](std::size_t i) const {
      return {items.data() + at[i], at[i + 1] - at[i]};
    }
  };
  Rows<PoolKey> keys_of_resource_;  ///< Per resource, the pools it was entered in.
  // The behaviors' tables, flat (a workload of many one-transition behaviors would otherwise
  // be mostly small allocations): behavior b's state s is row state_base_[b] + s, its
  // transition t row transition_base_[b] + t.
  std::vector<std::size_t> state_base_;       ///< Per behavior, its first state row.
  std::vector<std::size_t> transition_base_;  ///< Per behavior, its first transition row.
  /// Per state row, its outgoing transitions in declared order: outgoing_[outgoing_at_[row]]
  /// up to outgoing_[outgoing_at_[row + 1]].
  std::vector<std::size_t> outgoing_;
  std::vector<std::size_t> outgoing_at_;
  /// Per transition row, its conditions' entries in condition_pools_ and condition_keys_
  /// (parallel to its conditions): from condition_at_[row] up to condition_at_[row + 1].
  std::vector<std::size_t> condition_at_;
  std::vector<ConditionPool> condition_pools_;  ///< The pool of each condition.
  std::vector<PoolKey> condition_keys_;         ///< The pool key of each condition.
  static constexpr std::uint32_t kNoSlot = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> condition_slots_;  ///< The ref slot of each condition.
  /// Per transition row, DistinctTypes of its conditions (the checks skip the structure test).
  std::vector<char> distinct_types_;
  /// Per transition row, whether no two of its conditions share a ref slot (EvaluateStatus
  /// then knows a begun transition ready without a check).
  std::vector<char> distinct_slots_;
  /// Per behavior, its refs (the slots of its processes' bindings) in increasing order:
  /// ref_names_[ref_at_[b]] up to ref_names_[ref_at_[b + 1]], pointing into its conditions.
  std::vector<std::size_t> ref_at_;
  std::vector<const std::string*> ref_names_;
  std::span<const std::string* const> RefsOf(std::size_t behavior) const {
    return {ref_names_.data() + ref_at_[behavior], ref_at_[behavior + 1] - ref_at_[behavior]};
  }
  std::vector<char> condition_exact_;  ///< Construction's scratch: exact per condition.
  std::span<const ConditionPool> PoolsAt(std::size_t row) const {
    return {condition_pools_.data() + condition_at_[row],
            condition_at_[row + 1] - condition_at_[row]};
  }
  std::span<const ConditionPool> Pools(std::size_t behavior, std::size_t transition) const {
    return PoolsAt(transition_base_[behavior] + transition);
  }
  /// Per behavior, the transition its processes start with (its conditions are the start
  /// conditions), or none.
  std::vector<std::optional<std::size_t>> start_transition_;
  /// Per pool key, the behaviors whose start conditions use it, increasing.
  Rows<std::size_t> spawners_of_key_;
  /// Per pool key, the conditions that use it.
  Rows<const Condition*> conditions_of_key_;
  /// Behaviors to check at the next SpawnProcesses.
  std::vector<char> dirty_;
  std::vector<std::size_t> dirty_list_;
  std::vector<std::size_t> todo_;                      ///< SpawnProcesses' scratch.
  std::vector<ResourceIndex> assign_;                  ///< The assignment being applied (scratch).
  std::vector<std::vector<Watch>> key_watchers_;       ///< Per pool key.
  std::vector<std::vector<Watch>> resource_watchers_;  ///< Per resource.
  std::vector<std::uint32_t> generation_;              ///< Per process.
  std::vector<char> changed_;                          ///< Per process.
  std::vector<ProcessId> changed_list_;
  mutable StatusWorkspace ws_;
  mutable std::vector<ResourceIndex> bound_;  ///< BoundOf's result.
};

}  // namespace robosched
