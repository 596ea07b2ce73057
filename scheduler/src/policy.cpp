#include "robosched/scheduler/policy.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace robosched {
namespace {

// Picks the minimum of key(c), with the documented tie rule.
template <typename Key>
ProcessId Best(const SchedulingInput& in, Key key) {
  const Candidate* best = nullptr;
  auto rank = [&](const Candidate& c) {
    return std::make_tuple(key(c), c.id == in.active ? 0 : 1, c.queue_stamp, c.id);
  };
  for (const Candidate& c : in.runnable) {
    if (best == nullptr || rank(c) < rank(*best)) best = &c;
  }
  return best == nullptr ? kNoProcess : best->id;
}

bool ActiveRunnable(const SchedulingInput& in) {
  if (in.active == kNoProcess) return false;
  for (const Candidate& c : in.runnable) {
    if (c.id == in.active) return true;
  }
  return false;
}

// The runnable process of least key(c) (ties as in Best); a non-preemptive policy keeps the
// active process while it is runnable. Key: a stateless callable, so Best inlines it.
template <typename Key>
class LeastKeyPolicy final : public SchedulingPolicy {
 public:
  LeastKeyPolicy(std::string name, bool preemptive)
      : name_(std::move(name)), preemptive_(preemptive) {}
  bool preemptive() const override { return preemptive_; }
  std::string name() const override { return name_; }

 protected:
  ProcessId DoSelect(const SchedulingInput& in) const override {
    if (!preemptive_ && ActiveRunnable(in)) return in.active;
    return Best(in, Key{});
  }

 private:
  std::string name_;
  bool preemptive_;
};

struct ByPriority {
  auto operator()(const Candidate& c) const { return c.priority; }
};
struct ByRemaining {
  auto operator()(const Candidate& c) const { return c.remaining_ns; }
};
struct ByArrival {  // Every key equal: the tie rule alone (queue order).
  int operator()(const Candidate&) const { return 0; }
};

class RoundRobinPolicy final : public SchedulingPolicy {
 public:
  RoundRobinPolicy(std::int64_t quantum_ns, double quantum_s)
      : quantum_ns_(quantum_ns), quantum_s_(quantum_s) {}
  bool preemptive() const override { return true; }
  std::optional<std::int64_t> quantum_ns() const override { return quantum_ns_; }
  std::string name() const override { return fmt::format("RR({})", quantum_s_); }

 protected:
  ProcessId DoSelect(const SchedulingInput& in) const override {
    if (!in.slice_expired && ActiveRunnable(in)) return in.active;
    // Head of the FIFO queue; the caller re-stamps an expired process to the tail first.
    const Candidate* best = nullptr;
    for (const Candidate& c : in.runnable) {
      if (best == nullptr || std::tie(c.queue_stamp, c.id) < std::tie(best->queue_stamp, best->id))
        best = &c;
    }
    return best == nullptr ? kNoProcess : best->id;
  }

 private:
  std::int64_t quantum_ns_;
  double quantum_s_;
};

}  // namespace

ProcessId SchedulingPolicy::Select(const SchedulingInput& in) const {
  const ProcessId chosen = DoSelect(in);
  if (chosen == kNoProcess) {
    if (!in.runnable.empty()) std::abort();  // a policy must pick someone when it can
    return chosen;
  }
  for (const Candidate& c : in.runnable) {
    if (c.id == chosen) return chosen;
  }
  std::abort();  // broken invariant: the policy chose a process that cannot run
}

std::unique_ptr<SchedulingPolicy> MakePolicy(const std::string& name, double quantum_s) {
  if (name == "ps") return std::make_unique<LeastKeyPolicy<ByPriority>>("PS", true);
  if (name == "ps-np") return std::make_unique<LeastKeyPolicy<ByPriority>>("PS-NP", false);
  if (name == "sjf") return std::make_unique<LeastKeyPolicy<ByRemaining>>("SJF", false);
  if (name == "srtf") return std::make_unique<LeastKeyPolicy<ByRemaining>>("SRTF", true);
  if (name == "fcfs") return std::make_unique<LeastKeyPolicy<ByArrival>>("FCFS", false);
  if (name == "rr") {
    if (!std::isfinite(quantum_s) || !(quantum_s > 0.0)) {
      throw std::invalid_argument(
          fmt::format("round robin needs a quantum > 0 seconds, got {}", quantum_s));
    }
    return std::make_unique<RoundRobinPolicy>(std::llround(quantum_s * 1e9), quantum_s);
  }
  throw std::invalid_argument(fmt::format("unknown scheduler '{}'; expected one of {}", name,
                                          fmt::join(kPolicyNames, ", ")));
}

}  // namespace robosched
