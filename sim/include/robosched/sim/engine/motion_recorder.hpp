#pragma once
/// @file motion_recorder.hpp
/// Records every robot motion of the schedule with the world it moves through
/// (SimOptions::record_motions, for validation). Part of the simulator engine
/// (docs/architecture.md).

#include <vector>

#include "robosched/sim/engine/observer.hpp"
#include "robosched/sim/engine/workcell_state.hpp"

namespace robosched::engine {

/// Not copyable (it reads the kernel and the workcell it was made for).
class MotionRecorder final : public EngineObserver {
 public:
  MotionRecorder(const Kernel& kernel, const WorkcellState& world)
      : kernel_(kernel), world_(world) {}
  MotionRecorder(const MotionRecorder&) = delete;
  MotionRecorder& operator=(const MotionRecorder&) = delete;

  void OnMove(const PlannedMove& move, SimTime plan_start) override;
  void OnTaskBegin(ProcessId p, std::int64_t from_ns, SimTime start) override;
  void OnTool(std::int64_t at_ns, bool close, const std::string& object) override;
  void OnTaskEnd(ProcessId p, const TimedPath& path, std::int64_t to_ns, const Pose& tcp) override;

  std::vector<MotionRecord> Take() { return std::move(motions_); }

 private:
  /// A new record of `kind` for `p` with what the gripper holds and the world as they are now.
  MotionRecord& Start(ProcessId p, MotionKind kind);

  const Kernel& kernel_;
  const WorkcellState& world_;
  std::vector<MotionRecord> motions_;
  SimTime piece_start_;          ///< When the recorded task piece began.
  std::int64_t piece_from_ = 0;  ///< Path progress (ns) where it began.
  bool piece_open_ = false;
};

}  // namespace robosched::engine
