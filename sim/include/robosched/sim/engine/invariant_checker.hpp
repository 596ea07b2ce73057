#pragma once
/// @file invariant_checker.hpp
/// Checks the engine's invariants after every instant (SimOptions::check_invariants) and throws
/// InvariantViolation when one breaks: resource ownership, the gripper, deploy-slot bookkeeping
/// and stacks, one active process that holds what its running transition needs. Part of the
/// simulator engine (docs/architecture.md).

#include <vector>

#include "robosched/sim/engine/observer.hpp"
#include "robosched/sim/engine/workcell_state.hpp"

namespace robosched::engine {

/// Not copyable (it reads the state it was made for).
class InvariantChecker final : public EngineObserver {
 public:
  /// `physics`: a placement model settles objects (stacked objects need not touch exactly).
  InvariantChecker(const Scenario& scenario, const Kernel& kernel, const WorkcellState& world,
                   const std::vector<ProcessContext>& contexts, const MetricsRecorder& metrics,
                   bool physics)
      : sc_(scenario),
        kernel_(kernel),
        world_(world),
        contexts_(contexts),
        metrics_(metrics),
        physics_(physics) {}
  InvariantChecker(const InvariantChecker&) = delete;
  InvariantChecker& operator=(const InvariantChecker&) = delete;

  void OnInstantEnd(ProcessId active, bool running) override;

 private:
  void CheckObjects(ProcessId active) const;
  void CheckStacks() const;
  void CheckProcesses(ProcessId active, bool running) const;

  const Scenario& sc_;
  const Kernel& kernel_;
  const WorkcellState& world_;
  const std::vector<ProcessContext>& contexts_;
  const MetricsRecorder& metrics_;
  bool physics_;
};

}  // namespace robosched::engine
