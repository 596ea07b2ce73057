#include "robosched/scheduler/kernel.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <variant>

namespace robosched {

namespace {
void Demand(bool ok) {
  if (!ok) std::abort();
}
}  // namespace

Bindings::Bindings(std::span<const std::string* const> refs)
    : refs_(refs.data()), slots_(refs.size()) {
  if (slots_ > kInline) {
    heap_ = std::make_unique<ResourceIndex[]>(slots_);
    std::fill(heap_.get(), heap_.get() + slots_, kUnassigned);
  }
}

Bindings::Bindings(const Bindings& o) : refs_(o.refs_), slots_(o.slots_) {
  std::copy(o.inline_, o.inline_ + kInline, inline_);
  if (o.heap_) {
    heap_ = std::make_unique<ResourceIndex[]>(slots_);
    std::copy(o.heap_.get(), o.heap_.get() + slots_, heap_.get());
  }
}

Bindings::Bindings(Bindings&& o) noexcept
    : refs_(o.refs_), slots_(o.slots_), heap_(std::move(o.heap_)) {
  std::copy(o.inline_, o.inline_ + kInline, inline_);
  o.refs_ = nullptr;
  o.slots_ = 0;
}

Bindings& Bindings::operator=(const Bindings& o) {
  if (this != &o) *this = Bindings(o);
  return *this;
}

Bindings& Bindings::operator=(Bindings&& o) noexcept {
  if (this == &o) return *this;
  refs_ = o.refs_;
  slots_ = o.slots_;
  std::copy(o.inline_, o.inline_ + kInline, inline_);
  heap_ = std::move(o.heap_);
  o.refs_ = nullptr;
  o.slots_ = 0;
  return *this;
}

std::size_t Bindings::SlotOf(const std::string& ref) const {
  const std::string* const* end = refs_ + slots_;
  const auto it = std::lower_bound(
      refs_, end, ref, [](const std::string* a, const std::string& b) { return *a < b; });
  return it != end && **it == ref ? static_cast<std::size_t>(it - refs_) : slots_;
}

Bindings::const_iterator Bindings::find(const std::string& ref) const {
  const std::size_t s = SlotOf(ref);
  return {this, s < slots_ && data()[s] != kUnassigned ? s : slots_};
}

ResourceIndex Bindings::at(const std::string& ref) const {
  const auto it = find(ref);
  if (it == end()) throw std::out_of_range("Bindings::at: unbound ref " + ref);
  return it->second;
}

std::size_t Bindings::size() const {
  return static_cast<std::size_t>(
      std::count_if(data(), data() + slots_, [](ResourceIndex r) { return r != kUnassigned; }));
}

bool operator==(const Bindings& a, const Bindings& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                    [](const Bindings::value_type& x, const Bindings::value_type& y) {
                      return x.first == y.first && x.second == y.second;
                    });
}

namespace {

// Pool keys: a type, or a type with one feature value. Each string is written with its length
// first, so that distinct (type, name, value) never make one key (a pool member then surely has
// the key's type and value: see ConditionPool::exact). The length is a varint (7 bits a byte,
// the high bit set on all but the last) and a number is its 8 bytes: a job's key ("job", "id",
// a short id) stays within std::string's inline buffer.
//
// The keys are written over `key`, so that a caller can reuse one buffer: it is sized
// for the longest the key can be, written through a pointer, then cut to what was written.
//
// PutPart writes `prefix` (if not 0), the varint length of `part` and `part` at `o`; returns
// the end. It needs 1 + 10 + part.size() bytes at most.
char* PutPart(char* o, char prefix, const std::string& part) {
  if (prefix != 0) *o++ = prefix;
  std::size_t n = part.size();
  while (n >= 0x80) {
    *o++ = static_cast<char>(0x80 | (n & 0x7f));
    n >>= 7;
  }
  *o++ = static_cast<char>(n);
  std::copy(part.begin(), part.end(), o);
  return o + part.size();
}

constexpr std::size_t kPartHead = 1 + 10;  // a prefix and a varint length at most

void TypeKey(const std::string& type, std::string& key) {
  key.resize(kPartHead + type.size());
  char* const first = key.data();
  key.resize(static_cast<std::size_t>(PutPart(first, 't', type) - first));
}

void FeatureKey(const std::string& type, const std::string& name, const FeatureValue& v,
                std::string& key) {
  const std::string* text = std::get_if<std::string>(&v);
  key.resize(2 * kPartHead + type.size() + name.size() + 1 + (text ? text->size() : 8));
  char* const first = key.data();
  char* o = PutPart(first, 'f', type);
  o = PutPart(o, 0, name);
  if (text != nullptr) {
    *o++ = 's';
    o = std::copy(text->begin(), text->end(), o);
  } else {
    // Exact: the bits of the number (-0 as +0, since they compare equal).
    const double d = std::get<double>(v);
    const double x = d == 0.0 ? 0.0 : d;
    const auto bits = std::bit_cast<std::uint64_t>(x);
    *o++ = 'd';
    for (int byte = 0; byte < 8; ++byte) *o++ = static_cast<char>((bits >> (8 * byte)) & 0xff);
  }
  key.resize(static_cast<std::size_t>(o - first));
}

}  // namespace

namespace {

// Kernel's members are not inlined into one another (the library is position-independent, so
// each could be interposed): the per-switch paths use these file-local bodies instead.
constexpr std::uint32_t kNoSlotHere = std::numeric_limits<std::uint32_t>::max();

// Kernel::BoundOf: per condition (`n` of them, their ref slots `slots`), the resource its slot
// is bound to in `bound`, kUnassigned for a condition without a ref; into `out`.
[[gnu::always_inline]] inline BoundResources FillBound(const std::uint32_t* slots, std::size_t n,
                                                       const ResourceIndex* bound,
                                                       std::vector<ResourceIndex>& out) {
  if (out.size() < n) out.resize(n);  // only grows: the span says how much is meant
  ResourceIndex* o = out.data();
  for (std::size_t c = 0; c < n; ++c)
    o[c] = slots[c] == kNoSlotHere ? kUnassigned : bound[slots[c]];
  return {o, n};
}

// Kernel::Acquire's bookkeeping: `r` into the increasing list `held` (it is not there yet),
// from the back: a process holds a few resources, and the arm (index 0 in most workcells)
// comes before its objects.
[[gnu::always_inline]] inline void InsertHeld(std::vector<ResourceIndex>& held, ResourceIndex r) {
  held.push_back(r);
  std::size_t i = held.size() - 1;
  for (; i > 0 && held[i - 1] > r; --i) held[i] = held[i - 1];
  held[i] = r;
}

// The first candidate AssignConditions would give one condition alone whose exact pool
// `pool` is its whole match (no applied-count requirement), for a process `self` that must be
// able to run it: the first member `self` holds, else the first free one; kUnassigned when
// there is neither (a member held by another is at best withdrawable).
[[gnu::always_inline]] inline ResourceIndex FirstHeldOrFree(const CandidatePool& pool,
                                                            const std::vector<ProcessId>& owners,
                                                            ProcessId self) {
  ResourceIndex first_free = kUnassigned;
  for (ResourceIndex r : pool) {
    const ProcessId o = owners[r];
    if (o == self) return r;
    if (o == kNoProcess && first_free == kUnassigned) first_free = r;
  }
  return first_free;
}

// Kernel::KeyTable: the slot where `key` (hash `h`) is, or the empty slot where it would go.
template <class Table>
[[gnu::always_inline]] inline std::size_t KeySlot(const Table& t, std::string_view key,
                                                  std::size_t h) {
  const std::size_t mask = t.slots.size() - 1;
  for (std::size_t i = h & mask;; i = (i + 1) & mask) {
    const std::uint32_t e = t.slots[i];
    if (e == 0) return i;
    const std::size_t k = e - 1;
    if (std::string_view(t.text).substr(t.at[k], t.at[k + 1] - t.at[k]) == key) return i;
  }
}

// The number of `key`, or kNoKey when it was never interned.
constexpr std::size_t kNoKey = std::numeric_limits<std::size_t>::max();
template <class Table>
[[gnu::always_inline]] inline std::size_t FindKey(const Table& t, std::string_view key) {
  if (t.slots.empty()) return kNoKey;
  const std::uint32_t e = t.slots[KeySlot(t, key, std::hash<std::string_view>{}(key))];
  return e == 0 ? kNoKey : e - 1;
}

// The number of `key`, interned as the next number if it is new.
template <class Table>
std::size_t InternKey(Table& t, std::string_view key) {
  const std::size_t h = std::hash<std::string_view>{}(key);
  if (!t.slots.empty()) {
    const std::uint32_t e = t.slots[KeySlot(t, key, h)];
    if (e != 0) return e - 1;
  }
  const std::size_t k = t.size();
  if (2 * (k + 1) > t.slots.size()) {
    // At most half full: double (or start at 16) and enter every key again.
    std::vector<std::uint32_t> old(std::max<std::size_t>(16, 2 * t.slots.size()), 0);
    old.swap(t.slots);
    for (std::size_t j = 0; j < k; ++j) {
      const std::string_view kj = std::string_view(t.text).substr(t.at[j], t.at[j + 1] - t.at[j]);
      t.slots[KeySlot(t, kj, std::hash<std::string_view>{}(kj))] =
          static_cast<std::uint32_t>(j + 1);
    }
  }
  const std::size_t slot = KeySlot(t, key, h);
  t.text.append(key);
  t.at.push_back(t.text.size());
  t.slots[slot] = static_cast<std::uint32_t>(k + 1);
  return k;
}

}  // namespace

Kernel::PoolKey Kernel::KeyOf(const Condition& c, bool& exact) {
  // The narrowest index a condition can use: a required feature value, else its type. Its
  // members satisfy the whole feature part of the condition when that value is all it
  // requires (and the value equals itself: not NaN).
  std::string& key = key_scratch_;
  exact = c.features.empty();
  const auto eq = std::find_if(c.features.begin(), c.features.end(), [](const auto& f) {
    return f.op == FeatureRequirement::Op::kEquals;
  });
  if (eq == c.features.end()) {
    TypeKey(c.type, key);
  } else {
    FeatureKey(c.type, eq->name, eq->value, key);
    const double* d = std::get_if<double>(&eq->value);
    exact = c.features.size() == 1 && (d == nullptr || *d == *d);
  }
  return InternKey(keys_, key);
}

Kernel::Kernel(std::vector<BehaviorEntry> behaviors, std::vector<Resource> resources)
    : behaviors_(std::move(behaviors)),
      instances_created_(behaviors_.size(), 0),
      live_(behaviors_.size(), 0),
      failed_on_(behaviors_.size()),
      start_transition_(behaviors_.size()),
      dirty_(behaviors_.size(), 1) {
  const std::size_t nb = behaviors_.size();
  // Most workloads create about one process per behavior (an abstract job is one behavior):
  // the per-process tables then grow without moving.
  processes_.reserve(nb);
  // A key or more per behavior (its own object), the arm's: the key table's slots for as many
  // (at most half full) are made once.
  keys_.slots.assign(std::bit_ceil(std::max<std::size_t>(16, 2 * (nb + 2))), 0);
  keys_.at.reserve(nb + 3);
  held_.reserve(nb);
  generation_.reserve(nb);
  changed_.reserve(nb);
  // Likewise about one object per behavior arrives (a job's token): the resource table grows
  // without moving its entries.
  const std::size_t nr = resources.size() + nb;
  resources_.reserve(nr);
  owners_.reserve(nr);
  preemptive_.reserve(nr);
  resource_watchers_.reserve(nr);
  state_base_.reserve(nb + 1);
  transition_base_.reserve(nb + 1);
  ref_at_.reserve(nb + 1);
  ref_at_.push_back(0);
  // Intern every condition's key first: pools_ must not move once pointers into it exist.
  outgoing_at_.push_back(0);
  condition_at_.push_back(0);
  for (std::size_t b = 0; b < nb; ++b) {
    const Behavior& beh = *behaviors_[b].behavior;
    state_base_.push_back(outgoing_at_.size() - 1);
    transition_base_.push_back(condition_at_.size() - 1);
    const auto& ts = beh.transitions();
    for (std::size_t st = 0; st < beh.states().size(); ++st) {
      for (std::size_t t = 0; t < ts.size(); ++t) {
        if (ts[t].from == st) outgoing_.push_back(t);
      }
      outgoing_at_.push_back(outgoing_.size());
    }
    // The ref slots: the distinct non-empty refs in string order.
    const std::size_t first_ref = ref_names_.size();
    for (const Transition& t : ts) {
      for (const Condition& c : t.conditions) {
        if (!c.ref.empty()) ref_names_.push_back(&c.ref);
      }
    }
    const auto refs = ref_names_.begin() + static_cast<std::ptrdiff_t>(first_ref);
    std::sort(refs, ref_names_.end(),
              [](const std::string* a, const std::string* b) { return *a < *b; });
    ref_names_.erase(
        std::unique(refs, ref_names_.end(),
                    [](const std::string* a, const std::string* b) { return *a == *b; }),
        ref_names_.end());
    ref_at_.push_back(ref_names_.size());
    for (std::size_t t = 0; t < ts.size(); ++t) {
      for (const Condition& c : ts[t].conditions) {
        if (c.ref.empty()) {
          condition_slots_.push_back(kNoSlot);
        } else {
          const auto it =
              std::lower_bound(refs, ref_names_.end(), c.ref,
                               [](const std::string* a, const std::string& b) { return *a < b; });
          condition_slots_.push_back(static_cast<std::uint32_t>(it - refs));
        }
        bool exact = false;
        condition_keys_.push_back(KeyOf(c, exact));
        condition_exact_.push_back(exact ? 1 : 0);
      }
      condition_at_.push_back(condition_keys_.size());
      distinct_types_.push_back(DistinctTypes(ts[t].conditions) ? 1 : 0);
      // No two of its conditions share a ref (so a slot binds one condition only).
      {
        const auto first =
            condition_slots_.end() - static_cast<std::ptrdiff_t>(ts[t].conditions.size());
        bool distinct = true;
        for (auto a = first; a != condition_slots_.end() && distinct; ++a) {
          if (*a == kNoSlot) continue;
          distinct = std::find(a + 1, condition_slots_.end(), *a) == condition_slots_.end();
        }
        distinct_slots_.push_back(distinct ? 1 : 0);
      }
      if (!start_transition_[b] && ts[t].from == beh.initial_state()) start_transition_[b] = t;
    }
  }
  state_base_.push_back(outgoing_at_.size() - 1);
  transition_base_.push_back(condition_at_.size() - 1);
  const std::size_t nk = keys_.size();
  pools_.resize(nk);
  key_watchers_.resize(nk);
  condition_pools_.reserve(condition_keys_.size());
  for (std::size_t i = 0; i < condition_keys_.size(); ++i)
    condition_pools_.push_back({&pools_[condition_keys_[i]], condition_exact_[i] != 0});
  condition_exact_ = {};
  // Per key, the conditions that use it and the behaviors whose start conditions do: counted
  // first, then filled in (behavior, transition, condition) order.
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> conditions_at(nk + 1, 0), spawners_at(nk + 1, 0), last(nk, kNone);
  auto each_start_key = [&](std::size_t b, auto&& f) {
    if (!start_transition_[b]) return;
    const std::size_t row = transition_base_[b] + *start_transition_[b];
    for (std::size_t i = condition_at_[row]; i < condition_at_[row + 1]; ++i) {
      const PoolKey k = condition_keys_[i];
      if (last[k] == b) continue;  // once per behavior
      last[k] = b;
      f(k);
    }
  };
  for (PoolKey k : condition_keys_) ++conditions_at[k + 1];
  for (std::size_t b = 0; b < nb; ++b) each_start_key(b, [&](PoolKey k) { ++spawners_at[k + 1]; });
  for (std::size_t k = 0; k < nk; ++k) {
    conditions_at[k + 1] += conditions_at[k];
    spawners_at[k + 1] += spawners_at[k];
  }
  conditions_of_key_.items.resize(conditions_at[nk]);
  spawners_of_key_.items.resize(spawners_at[nk]);
  conditions_of_key_.at = conditions_at;
  spawners_of_key_.at = spawners_at;
  std::fill(last.begin(), last.end(), kNone);
  for (std::size_t b = 0; b < nb; ++b) {
    const auto& ts = behaviors_[b].behavior->transitions();
    for (std::size_t t = 0; t < ts.size(); ++t) {
      const std::size_t first = condition_at_[transition_base_[b] + t];
      for (std::size_t c = 0; c < ts[t].conditions.size(); ++c) {
        conditions_of_key_.items[conditions_at[condition_keys_[first + c]]++] =
            &ts[t].conditions[c];
      }
    }
    each_start_key(b, [&](PoolKey k) { spawners_of_key_.items[spawners_at[k]++] = b; });
    dirty_list_.push_back(b);
  }
  for (Resource& r : resources) AddResource(std::move(r));
}

void Kernel::IndexResource(ResourceIndex r) {
  const Resource& res = resources_[r];
  auto enter = [&](const std::string& key) {
    const std::size_t k = FindKey(keys_, key);
    if (k == kNoKey) return;  // no condition asks for it
    pools_[k].push_back(r);
    keys_of_resource_.items.push_back(k);
  };
  // One buffer for the keys of every resource (an arrival then allocates no key).
  std::string& key = key_scratch_;
  TypeKey(res.type, key);
  enter(key);
  for (const auto& [name, value] : res.features) {
    FeatureKey(res.type, name, value, key);
    enter(key);
  }
  keys_of_resource_.at.push_back(keys_of_resource_.items.size());
}

void Kernel::PruneDead(ResourceIndex r) {
  const Resource& res = resources_[r];
  auto never = [&](const Condition* c) {
    return std::any_of(c->applied.begin(), c->applied.end(), [&](const auto& a) {
      return a.at_most && res.AppliedCount(a.behavior) > *a.at_most;
    });
  };
  for (PoolKey k : keys_of_resource_[r]) {
    const auto conditions = conditions_of_key_[k];
    if (!std::all_of(conditions.begin(), conditions.end(), never)) continue;
    auto& pool = pools_[k];
    const auto it = std::lower_bound(pool.begin(), pool.end(), r);
    if (it != pool.end() && *it == r) pool.erase(it);
  }
}

void Kernel::MarkDirty(std::size_t behavior) {
  if (!dirty_[behavior]) {
    dirty_[behavior] = 1;
    dirty_list_.push_back(behavior);
  }
}

void Kernel::WakeSpawners(ResourceIndex r) {
  for (PoolKey k : keys_of_resource_[r]) {
    const auto spawners = spawners_of_key_[k];
    if (spawners.empty()) continue;
    // Out of the pool (PruneDead): no condition of this key can use it again.
    const CandidatePool& pool = pools_[k];
    if (!std::binary_search(pool.begin(), pool.end(), r)) continue;
    for (std::size_t b : spawners) MarkDirty(b);
  }
}

// Acquire, Free and MarkChanged are on the per-slice paths (the arm taken again at each resume,
// withdrawn at each suspension): defined inline here, where all their callers are (the library
// is position-independent, so GCC would not inline an external member into another).
[[gnu::always_inline]] inline void Kernel::MarkChanged(ProcessId id) {
  char& c = changed_[static_cast<std::size_t>(id)];
  if (!c) {
    c = 1;
    changed_list_.push_back(id);
  }
}

[[gnu::always_inline]] inline void Kernel::Acquire(ResourceIndex r, ProcessId id) {
  owners_[r] = id;
  InsertHeld(held_[static_cast<std::size_t>(id)], r);
  if (!preemptive_[r]) Notify(r);
}

[[gnu::always_inline]] inline void Kernel::Free(ResourceIndex r) {
  owners_[r] = kNoProcess;
  // A freed object may let a behavior start; the arm and gripper count as available to a
  // new process whoever holds them (Eq. 2), so freeing them changes nothing there.
  if (!preemptive_[r]) {
    WakeSpawners(r);
    Notify(r);
  }
}

bool Kernel::Current(const Watch& w) const {
  return generation_[static_cast<std::size_t>(w.process)] == w.generation;
}

void Kernel::AddWatch(std::vector<Watch>& list, ProcessId id) {
  if (list.size() == list.capacity() && list.size() >= 16) {
    // Drop the stale watches before growing; keep room for as many again, so that the
    // next sweep is as far away as this list is long (amortized constant per watch).
    std::erase_if(list, [&](const Watch& w) { return !Current(w); });
    if (list.size() > list.capacity() / 2) list.reserve(2 * list.capacity());
  }
  list.push_back({id, generation_[static_cast<std::size_t>(id)]});
}

void Kernel::Rewatch(ProcessId id) {
  // Called when the process enters a state: it watches every outgoing transition (the one it
  // begins later is among them), a condition bound to an object through that object, any other
  // (unbound, or bound to the arm or gripper) through its candidate pool. Beginning, aborting or
  // withdrawing within the state keep that set a superset of what the status depends on: a ref
  // bound later is bound to a member of the pool already watched; an unbound arm is watched.
  const auto i = static_cast<std::size_t>(id);
  ++generation_[i];
  MarkChanged(id);
  const Process& p = processes_[i];
  if (p.status == ProcessStatus::kTerminated) return;
  for (std::size_t t : Outgoing(p.behavior, p.state)) {
    const std::size_t row = transition_base_[p.behavior] + t;
    const std::uint32_t* slots = SlotsOf(row);
    for (std::size_t c = 0; c < condition_at_[row + 1] - condition_at_[row]; ++c) {
      const ResourceIndex bound = slots[c] == kNoSlot ? kUnassigned : p.bindings.slot(slots[c]);
      if (bound < resources_.size() && !preemptive_[bound]) {
        AddWatch(resource_watchers_[bound], id);
      } else {
        AddWatch(key_watchers_[condition_keys_[condition_at_[row] + c]], id);
      }
    }
  }
}

void Kernel::NotifyList(std::vector<Watch>& list) {
  std::size_t keep = 0;
  for (const Watch& w : list) {
    if (!Current(w)) continue;
    MarkChanged(w.process);
    list[keep++] = w;
  }
  list.resize(keep);
}

void Kernel::Notify(ResourceIndex r) {
  NotifyList(resource_watchers_[r]);
  for (PoolKey k : keys_of_resource_[r]) NotifyList(key_watchers_[k]);
}

void Kernel::TakeStatusChanges(std::vector<ProcessId>& out) {
  for (ProcessId id : changed_list_) {
    changed_[static_cast<std::size_t>(id)] = 0;
    if (processes_[static_cast<std::size_t>(id)].status != ProcessStatus::kTerminated)
      out.push_back(id);
  }
  changed_list_.clear();
}

void Kernel::Terminate(Process& p) {
  ++generation_[static_cast<std::size_t>(p.id)];  // its watches are stale
  p.current_transition.reset();
  p.status = ProcessStatus::kTerminated;
  --live_[p.behavior];
  live_ids_.erase(std::lower_bound(live_ids_.begin(), live_ids_.end(), p.id));
  if (active_ == p.id) active_ = kNoProcess;
  // Below its instance limit again; without a limit the live count decides nothing (what the
  // process frees wakes the behaviors that may use it).
  if (behaviors_[p.behavior].instance_limit >= 0) MarkDirty(p.behavior);
}

ResourceIndex Kernel::AddResource(Resource r) {
  preemptive_.push_back(r.preemptive ? 1 : 0);
  resources_.push_back(std::move(r));
  owners_.push_back(kNoProcess);
  resource_watchers_.emplace_back();
  const ResourceIndex idx = resources_.size() - 1;
  IndexResource(idx);
  WakeSpawners(idx);
  Notify(idx);
  return idx;
}

void Kernel::SetResourcePose(ResourceIndex r, const Pose& pose) { resources_.at(r).pose = pose; }

int Kernel::LiveInstances(std::size_t behavior) const { return live_.at(behavior); }

BoundResources Kernel::BoundOf(const Process& p, std::size_t row) const {
  static_assert(kNoSlot == kNoSlotHere);
  return FillBound(SlotsOf(row), condition_at_[row + 1] - condition_at_[row], p.bindings.data(),
                   bound_);
}

ConditionCheck Kernel::Check(const Process& p, std::size_t transition) const {
  const Behavior& beh = *behaviors_[p.behavior].behavior;
  const std::size_t row = transition_base_[p.behavior] + transition;
  return CheckConditions(beh.transitions()[transition].conditions, BoundOf(p, row), p.id, View(),
                         ws_, PoolsAt(row));
}

bool Kernel::Holds(const Process& p, std::size_t transition, bool counting_withdrawable) const {
  const Behavior& beh = *behaviors_[p.behavior].behavior;
  const std::size_t row = transition_base_[p.behavior] + transition;
  const auto& conditions = beh.transitions()[transition].conditions;
  const BoundResources bound =
      FillBound(SlotsOf(row), conditions.size(), p.bindings.data(), bound_);
  return ConditionsHold(conditions, bound, p.id, View(), ws_, PoolsAt(row), counting_withdrawable,
                        distinct_types_[row] != 0);
}

std::vector<ProcessId> Kernel::SpawnProcesses() {
  std::vector<ProcessId> created;
  if (dirty_list_.empty()) return created;
  // Only behaviors something changed for since their last check: for the others the check
  // would fail again (nothing they can match became free, and creating processes only takes
  // resources). Declared order, as a full scan would visit them.
  std::vector<std::size_t>& todo = todo_;
  todo.swap(dirty_list_);
  dirty_list_.clear();
  std::sort(todo.begin(), todo.end());
  for (std::size_t b : todo) dirty_[b] = 0;
  static const std::vector<Condition> kNoConditions;
  for (std::size_t b : todo) {
    const Behavior& beh = *behaviors_[b].behavior;
    const std::optional<std::size_t> st = start_transition_[b];
    const auto& start = st ? beh.transitions()[*st].conditions : kNoConditions;
    const auto pools = st ? Pools(b, *st) : std::span<const ConditionPool>{};
    const std::uint32_t* slots = st ? SlotsOf(transition_base_[b] + *st) : nullptr;
    const bool distinct = st && distinct_types_[transition_base_[b] + *st] != 0;
    bound_.assign(start.size(), kUnassigned);  // a new process has no bindings
    const BoundResources unbound(bound_.data(), start.size());
    // Objects a process of this behavior failed on look taken to it (a process id no live
    // process has), so it is not started on them again.
    constexpr ProcessId kMask = std::numeric_limits<ProcessId>::max();
    std::vector<ResourceIndex> masked;
    for (ResourceIndex r : failed_on_[b]) {
      if (owners_[r] == kNoProcess) {
        owners_[r] = kMask;
        masked.push_back(r);
      }
    }
    while (behaviors_[b].instance_limit < 0 || live_[b] < behaviors_[b].instance_limit) {
      if (AssignConditions(start, unbound, kNoProcess, View(), ws_, pools, distinct) ==
          Verdict::kNeither) {
        break;
      }
      const std::vector<ResourceIndex>& assignment = assign_ = ws_.assign;
      // A process needs at least one free non-preemptive resource to bind; otherwise a
      // behavior that needs only robot components would spawn without end.
      bool binds_object = false;
      for (std::size_t c = 0; c < start.size(); ++c) {
        binds_object = binds_object || !preemptive_[assignment[c]];
      }
      if (!binds_object && instances_created_[b] > 0) break;
      Process p;
      p.id = static_cast<ProcessId>(processes_.size());
      p.behavior = b;
      p.instance = ++instances_created_[b];
      // "<behavior>#<instance>", as fmt::format("{}#{}") writes it, in one allocation at most.
      const fmt::format_int instance(p.instance);
      p.name.reserve(beh.name().size() + 1 + instance.size());
      p.name.append(beh.name()).append(1, '#').append(instance.data(), instance.size());
      p.state = beh.initial_state();
      p.status = ProcessStatus::kReady;
      p.bindings = Bindings(RefsOf(b));
      // Room for one resource per start condition (an object and the arm, say): the first
      // transitions' acquisitions then do not grow the list step by step.
      // A list an ended process left (cleared) serves first: no allocation per process.
      if (!spare_held_.empty()) {
        held_.push_back(std::move(spare_held_.back()));
        spare_held_.pop_back();
      } else {
        held_.emplace_back();
      }
      held_.back().reserve(start.size());
      generation_.push_back(0);
      changed_.push_back(0);
      for (std::size_t c = 0; c < start.size(); ++c) {
        const ResourceIndex r = assignment[c];
        if (preemptive_[r]) continue;
        Acquire(r, p.id);
        if (slots[c] != kNoSlot) p.bindings.Bind(slots[c], r);
      }
      ++live_[b];
      live_ids_.push_back(p.id);
      processes_.push_back(std::move(p));
      created.push_back(processes_.back().id);
      Rewatch(created.back());
    }
    for (ResourceIndex r : masked) owners_[r] = kNoProcess;
  }
  return created;
}

Kernel::NextTransition Kernel::Next(ProcessId id) const {
  const Process& p = process(id);
  NextTransition out;
  if (p.current_transition) {
    out.transition = *p.current_transition;
    out.check = Check(p, out.transition);
    return out;
  }
  const auto& outgoing = Outgoing(p.behavior, p.state);
  Demand(!outgoing.empty());
  std::optional<NextTransition> first_ready;
  std::optional<NextTransition> first;
  for (std::size_t t : outgoing) {
    NextTransition nt{t, Check(p, t)};
    if (nt.check.can_run) return nt;
    if (nt.check.ready && !first_ready) first_ready = nt;
    if (!first) first = nt;
  }
  return first_ready ? *first_ready : *first;
}

ProcessStatus Kernel::EvaluateStatus(ProcessId id) const {
  const Process& p = process(id);
  if (p.status == ProcessStatus::kTerminated) return p.status;
  // Next(id).check.ready: the transition Next picks is ready exactly when one of the
  // candidates is (it prefers one that can run, then one that is ready).
  if (p.current_transition) {
    // Begun: BeginTransition gave each condition its own resource and bound it (one condition
    // per ref: distinct slots, as BehaviorBuilder demands; the flag guards any other machine). The
    // process keeps the non-preemptive ones until it ends (only its own completion counts as
    // applied to them, and only it could free them); a preemptive one, withdrawn and unbound or
    // not, is available to Eq. (2) whoever holds it, and its applied counts never change. So that
    // assignment still satisfies Eq. (2).
    if (distinct_slots_[transition_base_[p.behavior] + *p.current_transition] != 0) {
      return ProcessStatus::kReady;
    }
    return Holds(p, *p.current_transition, true) ? ProcessStatus::kReady : ProcessStatus::kBlocked;
  }
  const auto& outgoing = Outgoing(p.behavior, p.state);
  Demand(!outgoing.empty());
  for (std::size_t t : outgoing) {
    if (Holds(p, t, true)) return ProcessStatus::kReady;
  }
  return ProcessStatus::kBlocked;
}

bool Kernel::CanRun(ProcessId id) const {
  const Process& p = process(id);
  if (p.current_transition) return Holds(p, *p.current_transition, false);
  const auto& outgoing = Outgoing(p.behavior, p.state);
  Demand(!outgoing.empty());
  for (std::size_t t : outgoing) {
    if (Holds(p, t, false)) return true;
  }
  return false;
}

void Kernel::SetStatus(ProcessId id, ProcessStatus status) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  Demand(p.status != ProcessStatus::kTerminated && status != ProcessStatus::kTerminated);
  if (status == ProcessStatus::kActive) {
    Demand(active_ == kNoProcess || active_ == id);  // one arm: one active process
    active_ = id;
  } else if (active_ == id) {
    active_ = kNoProcess;
  }
  p.status = status;
}

std::size_t Kernel::BeginTransition(ProcessId id) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  const Behavior& beh = *behaviors_[p.behavior].behavior;
  // The transition Next chooses: the interrupted one, else the first that can run.
  auto can_run = [&](std::size_t t) {
    const std::size_t row = transition_base_[p.behavior] + t;
    const auto& conditions = beh.transitions()[t].conditions;
    const BoundResources bound =
        FillBound(SlotsOf(row), conditions.size(), p.bindings.data(), bound_);
    return AssignConditions(conditions, bound, p.id, View(), ws_, PoolsAt(row),
                            distinct_types_[row] != 0) == Verdict::kCanRun;
  };
  std::optional<std::size_t> chosen;
  if (p.current_transition) {
    const std::size_t t = *p.current_transition;
    const std::size_t row = transition_base_[p.behavior] + t;
    if (distinct_types_[row] != 0 && distinct_slots_[row] != 0) {
      // Resumed. Each condition stands alone (distinct types: the trivial structure) and one
      // whose ref is still bound is bound to what the process holds (see EvaluateStatus: its
      // non-preemptive resources stay; a preemptive one is unbound when withdrawn): it takes
      // that resource again, as the full check would. Only the others (the withdrawn arm) look
      // for their first candidate, each alone.
      const auto& conditions = beh.transitions()[t].conditions;
      const std::uint32_t* slots = SlotsOf(row);
      const auto pools = PoolsAt(row);
      const std::size_t n = conditions.size();
      if (assign_.size() < n) assign_.resize(n);
      for (std::size_t c = 0; c < n; ++c) {
        const ResourceIndex bound = slots[c] == kNoSlot ? kUnassigned : p.bindings.slot(slots[c]);
        if (bound != kUnassigned) {
          assign_[c] = bound;
          continue;
        }
        const ConditionPool& pool = pools[c];
        if (pool.pool != nullptr && pool.exact && conditions[c].applied.empty()) {
          // Pool membership is the whole match: its first candidate, written out.
          assign_[c] = FirstHeldOrFree(*pool.pool, owners_, id);
          Demand(assign_[c] != kUnassigned);
          continue;
        }
        const ResourceIndex unbound = kUnassigned;
        Demand(AssignConditions({&conditions[c], 1}, {&unbound, 1}, p.id, View(), ws_,
                                pools.subspan(c, 1), true) == Verdict::kCanRun);
        assign_[c] = ws_.assign[0];
      }
      for (std::size_t c = 0; c < n; ++c) {
        const ResourceIndex r = assign_[c];
        if (owners_[r] == id) continue;  // held, and bound where it has a ref
        Demand(owners_[r] == kNoProcess);
        Acquire(r, id);
        if (slots[c] != kNoSlot) p.bindings.Bind(slots[c], r);
      }
      MarkChanged(id);  // its watches stay (see Rewatch)
      return t;
    }
    if (can_run(*p.current_transition)) chosen = p.current_transition;
  } else {
    for (std::size_t t : Outgoing(p.behavior, p.state)) {
      if (can_run(t)) {
        chosen = t;
        break;
      }
    }
  }
  Demand(chosen.has_value());
  // Acquire leaves the workspace alone: the assignment is read where it was made.
  const ResourceIndex* assignment = ws_.assign.data();
  const auto& conds = beh.transitions()[*chosen].conditions;
  const std::uint32_t* slots = SlotsOf(transition_base_[p.behavior] + *chosen);
  for (std::size_t c = 0; c < conds.size(); ++c) {
    const ResourceIndex r = assignment[c];
    Demand(owners_[r] == kNoProcess || owners_[r] == id);
    if (owners_[r] != id) Acquire(r, id);
    if (slots[c] != kNoSlot) p.bindings.Bind(slots[c], r);
  }
  p.current_transition = chosen;
  MarkChanged(id);  // its watches stay (see Rewatch)
  return *chosen;
}

bool Kernel::CompleteTransition(ProcessId id) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  Demand(p.current_transition.has_value());
  const Behavior& beh = *behaviors_[p.behavior].behavior;
  p.state = beh.transitions()[*p.current_transition].to;
  p.current_transition.reset();
  if (!beh.IsFinal(p.state)) {
    Rewatch(id);
    return false;
  }
  std::vector<ResourceIndex> held = std::move(held_[static_cast<std::size_t>(id)]);
  held_[static_cast<std::size_t>(id)].clear();
  for (ResourceIndex r : held) {
    if (!preemptive_[r]) {
      ++resources_[r].applied[beh.name()];
      PruneDead(r);
    }
    Free(r);
  }
  Terminate(p);
  held.clear();
  spare_held_.push_back(std::move(held));
  return true;
}

void Kernel::AbortTransition(ProcessId id) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  Demand(p.status != ProcessStatus::kTerminated && p.current_transition.has_value());
  p.current_transition.reset();
  MarkChanged(id);  // its watches stay (see Rewatch)
}

void Kernel::FailProcess(ProcessId id, const std::vector<ResourceIndex>& not_again) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  Demand(p.status != ProcessStatus::kTerminated);
  auto& failed = failed_on_[p.behavior];
  for (ResourceIndex r : not_again) {
    if (r >= resources_.size() || preemptive_[r]) continue;
    auto it = std::lower_bound(failed.begin(), failed.end(), r);
    if (it == failed.end() || *it != r) failed.insert(it, r);
  }
  std::vector<ResourceIndex> held = std::move(held_[static_cast<std::size_t>(id)]);
  held_[static_cast<std::size_t>(id)].clear();
  for (ResourceIndex r : held) Free(r);
  Terminate(p);
  p.failed = true;
  held.clear();
  spare_held_.push_back(std::move(held));
}

void Kernel::WithdrawPreemptive(ProcessId id) {
  Process& p = processes_.at(static_cast<std::size_t>(id));
  auto& held = held_[static_cast<std::size_t>(id)];
  std::erase_if(held, [&](ResourceIndex r) {
    if (!preemptive_[r]) return false;
    Free(r);
    return true;
  });
  // Preemptive refs are re-bound on the next acquisition (their slots stay, unbound).
  for (std::size_t s = 0; s < p.bindings.slots(); ++s) {
    const ResourceIndex r = p.bindings.slot(s);
    if (r != kUnassigned && preemptive_[r]) p.bindings.Unbind(s);
  }
  MarkChanged(id);  // its watches stay (see Rewatch)
}

std::vector<ResourceIndex> Kernel::Held(ProcessId id) const {
  return held_.at(static_cast<std::size_t>(id));
}

std::optional<ResourceIndex> Kernel::Bound(ProcessId id, const std::string& ref) const {
  const auto& b = process(id).bindings;
  auto it = b.find(ref);
  if (it == b.end()) return std::nullopt;
  return it->second;
}

bool Kernel::AllTerminated() const { return live_ids_.empty(); }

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
      const auto bound = cond.ref.empty() ? p.bindings.end() : p.bindings.find(cond.ref);
      if (bound != p.bindings.end() && bound->second != r) continue;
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
