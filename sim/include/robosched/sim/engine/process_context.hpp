#pragma once
/// @file process_context.hpp
/// A process's execution context, kept apart from its immutable behavior: the action being
/// executed as a timed path in world coordinates, the progress into it, the saved pose and
/// what a retry after an unstable placement needs. Part of the simulator engine
/// (docs/architecture.md).

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "robosched/behaviors/behavior.hpp"
#include "robosched/scheduler/kernel.hpp"
#include "robosched/sim/motion_model.hpp"
#include "robosched/sim/robot_interface.hpp"
#include "robosched/sim/sim_time.hpp"

namespace robosched::engine {

/// An optional value kept on the heap: one pointer in its owner, allocated when set (for the
/// parts of a process context most processes never use, or use only for a while). Reads like
/// std::optional. Copyable value (a deep copy).
template <class T>
class Boxed {
 public:
  Boxed() = default;
  Boxed(const Boxed& o) : p_(o.p_ ? std::make_unique<T>(*o.p_) : nullptr) {}
  Boxed(Boxed&&) noexcept = default;
  Boxed& operator=(const Boxed& o) {
    if (this != &o) p_ = o.p_ ? std::make_unique<T>(*o.p_) : nullptr;
    return *this;
  }
  Boxed& operator=(Boxed&&) noexcept = default;
  /// Sets the value (in place when there is one already).
  Boxed& operator=(T value) {
    if (p_) {
      *p_ = std::move(value);
    } else {
      p_ = std::make_unique<T>(std::move(value));
    }
    return *this;
  }
  explicit operator bool() const { return p_ != nullptr; }
  bool has_value() const { return p_ != nullptr; }
  T& operator*() { return *p_; }
  const T& operator*() const { return *p_; }
  T* operator->() { return p_.get(); }
  const T* operator->() const { return p_.get(); }
  /// The value, default-constructed first if there is none.
  T& get_or_create() {
    if (!p_) p_ = std::make_unique<T>();
    return *p_;
  }
  void reset() { p_.reset(); }

 private:
  std::unique_ptr<T> p_;
};

/// The pose of each ref a process has bound, by ref: a flat map sorted by ref (a process binds
/// a few refs; lookups are exact). Copyable value.
class FramePoses {
 public:
  const Pose* Find(std::string_view ref) const;
  Pose* Find(std::string_view ref) {
    return const_cast<Pose*>(static_cast<const FramePoses&>(*this).Find(ref));
  }
  bool Contains(std::string_view ref) const { return Find(ref) != nullptr; }
  /// Sets the pose of `ref`, adding it if it is not there.
  void Set(std::string_view ref, const Pose& pose);
  void Reserve(std::size_t n) { entries_.reserve(n); }
  std::size_t size() const { return entries_.size(); }
  /// Forgets every ref and frees the storage.
  void Release() { Storage().swap(entries_); }

  /// The storage of the refs (for reuse by another FramePoses).
  using Storage = std::vector<std::pair<std::string, Pose>>;
  /// Forgets every ref and hands over the storage, its room kept (this one has none after).
  Storage TakeStorage() {
    entries_.clear();
    Storage out;
    out.swap(entries_);
    return out;
  }
  /// Forgets every ref and uses `storage` (emptied, its room kept) from now on.
  void Adopt(Storage storage) {
    storage.clear();
    entries_.swap(storage);
  }

 private:
  Storage entries_;  ///< Sorted by ref.
};

/// A task action realised in world coordinates and timed by the motion model. Copyable value.
struct TimedPath {
  bool abstract = false;             ///< An abstract job: a fixed duration, no motion.
  std::vector<Pose> poses;           ///< TCP samples, world frame.
  std::vector<std::int64_t> arrive;  ///< ns from the action start when sample k is reached
  std::vector<std::int64_t> depart;  ///< ns when the robot leaves sample k (after tool dwell)
  struct Tool {
    std::int64_t at = 0;     ///< Effect time (end of the dwell).
    std::size_t sample = 0;  ///< The sample the TCP rests at meanwhile.
    ToolCommand::Kind kind = ToolCommand::Kind::kOpen;
    std::optional<ResourceIndex> object;
  };
  std::vector<Tool> tools;
  std::int64_t duration = 0;  ///< ns.

  /// With TCP acceleration limits (RobotLimits::accelerated): the time law the arrive, depart
  /// and tool times above come from. The constant-speed timeline (each step at the motion
  /// model's step time, as without the limits) is cut into pieces at the rests: the start, each
  /// sample with a tool command (the TCP holds still through it) and the end. Each piece is
  /// played as a rest-to-rest trapezoid in that timeline (RestToRestLaw with rate 1 and ramp
  /// time R, R the longest RampSeconds of its steps): it takes D + R when its constant-speed
  /// time D >= R, else 2 sqrt(D R). A halted action resumed mid-piece (RestartFromRest) starts
  /// a new piece from rest there: it pays the acceleration again.
  struct Law {
    std::vector<std::int64_t> arrive, depart;  ///< Constant-speed timeline of each sample, ns.
    std::vector<std::int64_t> tool_at;         ///< ... and of each tool's effect.
    std::vector<double> ramp_s;                ///< Ramp time of the step into sample k, s.
    std::vector<bool> rest;                    ///< A tool command at sample k.
    /// Resumes from rest: (ns on the actual timeline, ns on the constant-speed one).
    std::vector<std::pair<std::int64_t, std::int64_t>> restarts;
  };
  Boxed<Law> law;  ///< Out of line: only with acceleration limits.

  /// The TCP pose `t` ns into the action (linear between samples, still during a dwell).
  Pose PoseAt(std::int64_t t) const;
};

/// Realises `transition`'s action: `resolve` gives the world pose of each frame ref; `refs`
/// (optional) names the object each tool command acts on.
TimedPath BuildTimedPath(const Transition& transition,
                         const std::function<Pose(const std::string&)>& resolve,
                         const Bindings* refs, const MotionModel& motion,
                         const RobotLimits& limits);

/// A halted action is resumed at `progress` ns: with a time law, the rest of the path is timed
/// again from rest there (a sample is inserted at the halted pose); the times before `progress`
/// are unchanged. Without one (or at a rest), nothing changes.
void RestartFromRest(TimedPath& path, std::int64_t progress);

/// Fills `cmd` with the rest of a task action from `from` ns as a trajectory: the TCP's
/// samples (holding still through each tool dwell) and the tool commands from `next_tool` on.
/// `holding` is the object in the gripper for this process when the command starts.
void FillTaskCommand(RobotCommand& cmd, const TimedPath& path, std::int64_t from,
                     std::size_t next_tool, const Pose& tcp, std::optional<ResourceIndex> holding,
                     const std::vector<Resource>& resources);

/// What the engine keeps per process besides the kernel's process table. Copyable value.
/// Kept small (a process waits far longer than it runs): the current path and the rollback
/// data are out of line, allocated when used.
struct ProcessContext {
  /// An object and its grasp offset (object pose relative to the TCP).
  using Grasp = std::pair<ResourceIndex, Pose>;
  /// What unstable placements and their rollback need (out of line: most processes never do).
  struct Rollback {
    /// Releases of the current transition that did not come to rest stably (object, reason).
    std::vector<std::pair<ResourceIndex, std::string>> unstable;
    /// The object this process held when its current transition started, and its grasp offset.
    std::optional<Grasp> held_at_start;
    /// After a rollback: grasp this object again (at its settled pose) before the action.
    std::optional<Grasp> grasp_back;
    int retries = 0;  ///< Rollbacks of the current transition.
  };

  // (In the order that packs them.)
  std::optional<Pose> saved_pose;     ///< TCP pose at suspension (restored when resumed).
  Boxed<TimedPath> path;              ///< The current action, realised when it began.
  std::int64_t progress = 0;          ///< ns into the current action.
  std::size_t next_tool = 0;          ///< First tool command of the path not yet applied.
  Boxed<Rollback> rollback;           ///< Allocated on first use.
  FramePoses frame_poses;             ///< Pose of each bound ref when it was first bound.
  std::vector<std::int64_t> nominal;  ///< Nominal duration of each transition (ns); at creation
                                      ///< only for a policy that reads remaining_ns.
  std::uint64_t stamp = 0;            ///< Ready-queue position (FIFO order).
  std::uint64_t queue_token = 0;      ///< In the coordinator's ready queue: nonzero.
  SimTime since;                      ///< When last_status began.
  ProcessStatus last_status = ProcessStatus::kReady;
  bool buried_noted = false;  ///< The "buried" trace event was written for the deposit.
  bool arm_anchored = false;  ///< connect_from current: the arm refs are in frame_poses.
  bool restamped = false;     ///< Re-stamped at a slice expiry in this instant.

  /// Releases of the current transition that did not come to rest stably.
  bool HasUnstable() const { return rollback && !rollback->unstable.empty(); }
  /// The object to grasp again after a rollback, if any.
  const std::optional<Grasp>& grasp_back() const { return rollback ? rollback->grasp_back : kNone; }
  /// The object held when the current transition started, if any.
  const std::optional<Grasp>& held_at_start() const {
    return rollback ? rollback->held_at_start : kNone;
  }

  /// Forgets the current action (done, rolled back or failed).
  void ClearAction() {
    path.reset();
    progress = 0;
    next_tool = 0;
    saved_pose.reset();
  }
  /// Frees what only a live process needs (its frame poses, nominal durations).
  void ReleaseLive() {
    frame_poses.Release();
    std::vector<std::int64_t>().swap(nominal);
  }

 private:
  static inline const std::optional<Grasp> kNone;
};

/// The world pose of `ref` for process `p`: the pose when it was first bound (objects), the
/// resource's current pose (robot components), identity when unbound.
Pose RefPose(const Kernel& kernel, ProcessId p, ProcessContext& ctx, const std::string& ref);

/// connect_from current: every arm ref of `p`'s behavior resolves to `tcp` (the TCP pose where
/// its first transition begins) from now on, instead of the arm resource's pose (home).
void AnchorArm(const Kernel& kernel, ProcessId p, ProcessContext& ctx, const Pose& tcp);

/// Nominal durations of every transition of process `p` (SJF/SRTF job length), with unbound
/// refs resolved to the first matching resource (the arm: `home`), into `out` (emptied first;
/// its storage is reused).
void NominalDurations(const Kernel& kernel, ProcessId p, ProcessContext& ctx,
                      const MotionModel& motion, const RobotLimits& limits, const Pose& home,
                      std::vector<std::int64_t>& out);

/// Remaining nominal time of `p`: the rest of the current action (`running_ns` of it done
/// since `ctx.progress` was saved) plus the first-outgoing chain to a final state.
std::int64_t RemainingNominal(const Kernel& kernel, ProcessId p, const ProcessContext& ctx,
                              std::int64_t running_ns);

}  // namespace robosched::engine
