#include "robosched/sim/simulator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <map>
#include <tuple>

#include "robosched/scheduler/kernel.hpp"
#include "robosched/sim/event_queue.hpp"

namespace robosched {

double RunResult::mean_flow_s() const {
  if (processes.empty()) return 0.0;
  double s = 0.0;
  for (const auto& p : processes) s += p.flow().seconds();
  return s / static_cast<double>(processes.size());
}

int RunResult::failed_processes() const {
  int n = 0;
  for (const auto& p : processes) n += p.failed ? 1 : 0;
  return n;
}

int RunResult::unstable_placements() const {
  int n = 0;
  for (const auto& p : placements) n += p.stable ? 0 : 1;
  return n;
}

double RunResult::mean_wait_s() const {
  if (processes.empty()) return 0.0;
  double s = 0.0;
  for (const auto& p : processes) s += p.wait().seconds();
  return s / static_cast<double>(processes.size());
}

double RunResult::mean_ready_total_s() const {
  if (processes.empty()) return 0.0;
  double s = 0.0;
  for (const auto& p : processes) s += p.ready_total.seconds();
  return s / static_cast<double>(processes.size());
}

const char* ToString(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::kCompleted:
      return "completed";
    case RunOutcome::kStuck:
      return "stuck";
    case RunOutcome::kTimeLimit:
      return "time_limit";
    case RunOutcome::kFault:
      return "fault";
  }
  return "?";
}

const char* MotionKindName(MotionKind kind) {
  switch (kind) {
    case MotionKind::kTask:
      return "task";
    case MotionKind::kTransfer:
      return "transfer";
    case MotionKind::kConnect:
      return "connect";
    case MotionKind::kDeploy:
      return "deploy";
    case MotionKind::kRegrasp:
      return "regrasp";
    case MotionKind::kRestore:
      return "restore";
  }
  return "?";
}

std::string TraceToCsv(const std::vector<TraceEvent>& trace) {
  std::string out = "time_s,process,behavior,event,detail\n";
  for (const auto& e : trace) {
    std::string detail = e.detail;
    if (detail.find_first_of(",\"") != std::string::npos) {
      std::string q = "\"";
      for (char c : detail) q += c == '"' ? std::string("\"\"") : std::string(1, c);
      detail = q + "\"";
    }
    out += fmt::format("{},{},{},{},{}\n", FormatSeconds(e.time), e.process, e.behavior, e.event,
                       detail);
  }
  return out;
}

namespace {

void Demand(bool ok, const char* what) {
  if (!ok) {
    fmt::print(stderr, "robosched: broken invariant: {}\n", what);
    std::abort();
  }
}

/// A task action realised in world coordinates and timed by the motion model.
struct TimedPath {
  bool abstract = false;
  std::vector<Pose> poses;
  std::vector<std::int64_t> arrive;  ///< ns from the action start when sample k is reached
  std::vector<std::int64_t> depart;  ///< ns when the robot leaves sample k (after tool dwell)
  struct Tool {
    std::int64_t at = 0;     ///< Effect time (end of the dwell).
    std::size_t sample = 0;  ///< The sample the TCP rests at meanwhile.
    ToolCommand::Kind kind = ToolCommand::Kind::kOpen;
    std::optional<ResourceIndex> object;
  };
  std::vector<Tool> tools;
  std::int64_t duration = 0;

  Pose PoseAt(std::int64_t t) const {
    if (poses.empty()) return {};
    if (t <= arrive.front()) return poses.front();
    // Last sample whose arrival is <= t.
    auto it = std::upper_bound(arrive.begin(), arrive.end(), t);
    const std::size_t k = static_cast<std::size_t>(it - arrive.begin()) - 1;
    if (k + 1 >= poses.size() || t <= depart[k]) return poses[k];
    const double span = static_cast<double>(arrive[k + 1] - depart[k]);
    const double s = span > 0 ? static_cast<double>(t - depart[k]) / span : 1.0;
    return Interpolate(poses[k], poses[k + 1], s);
  }
};

enum class Place { kAbsent, kScene, kGripper, kDeployed, kUnknown };

struct ProcCtx {
  std::optional<TimedPath> path;
  std::int64_t progress = 0;  ///< ns into the current action.
  std::size_t next_tool = 0;
  std::optional<Pose> saved_pose;
  struct Deployed {
    ResourceIndex object = 0;
    std::size_t area = 0;
    int slot = 0;  ///< Slot of the area; the object's level is its index in the slot's stack.
    Pose offset;   ///< Object pose relative to the TCP while grasped.
  };
  std::optional<Deployed> deployed;
  bool buried_noted = false;  ///< The "buried" trace event was written for this deposit.
  /// Releases of the current transition that did not come to rest stably (object, reason).
  std::vector<std::pair<ResourceIndex, std::string>> unstable;
  /// The object this process held when its current transition started, and its grasp offset.
  std::optional<std::pair<ResourceIndex, Pose>> held_at_start;
  /// After a rollback: grasp this object again (at its settled pose) before the action.
  std::optional<std::pair<ResourceIndex, Pose>> grasp_back;
  int retries = 0;                          ///< Rollbacks of the current transition.
  std::map<std::string, Pose> frame_poses;  ///< Pose of each bound ref when it was first bound.
  std::vector<std::int64_t> nominal;        ///< Nominal duration of each transition (ns).
  std::uint64_t stamp = 0;
  bool restamped = false;
  ProcessStatus last_status = ProcessStatus::kReady;
  SimTime since;
  ProcessMetrics m;
};

enum class Mode { kIdle, kSwitching, kRunning };

/// Timers of the coordinator; robot events come from the RobotPort and are handled between
/// arrivals and slice expiries of the same instant.
enum class EventKind { kArrival = 0, kSliceExpiry = 2 };
struct SimEvent {
  EventKind kind = EventKind::kArrival;
  std::size_t object = 0;        ///< kArrival: index into scenario objects.
  std::uint64_t generation = 0;  ///< kSliceExpiry: stale if it differs.
};

/// A robot command being assembled: samples, gripper steps, and what each step leaves behind
/// if the robot does not get to it (for a fault report).
struct CommandParts {
  std::vector<CommandSample> samples;
  std::vector<GripperStep> steps;
  std::vector<std::pair<ResourceIndex, std::string>> notes;
};

class Engine {
 public:
  Engine(const Scenario& sc, const SchedulingPolicy& policy, RobotPort& robot,
         const SimOptions& opt)
      : sc_(sc),
        policy_(policy),
        opt_(opt),
        default_motion_(sc.limits),
        motion_(opt.motion ? opt.motion : &default_motion_),
        kernel_(MakeEntries(sc), RobotResources(sc)),
        robot_(robot),
        trajectories_(robot.wants_trajectories()) {
    result_.scheduler = policy.name();
    for (const auto& a : sc.deploy_areas) slots_.emplace_back(static_cast<std::size_t>(a.slots));
    tcp_ = sc.home;
    for (const auto& o : sc.objects) physics_[o.resource.id] = o.physics;
  }

  RunResult Run() {
    for (std::size_t i = 0; i < sc_.objects.size(); ++i) {
      queue_.Push(SimTime::Seconds(sc_.objects[i].arrival_s), SimEvent{EventKind::kArrival, i, 0});
    }
    const SimTime limit = SimTime::Seconds(sc_.max_time_s);
    constexpr std::size_t kMaxEvents = 50'000'000;
    std::vector<EventQueue<SimEvent>::Entry> batch;
    while (true) {
      std::optional<SimTime> timer;
      if (!queue_.empty()) timer = queue_.Top().time;
      // The robot's next event no later than the next timer (a real robot: wait for it).
      const std::optional<TimedRobotEvent> robot = robot_.Next(timer);
      if (!robot && !timer) break;
      const SimTime t = robot ? std::max(robot->time, now_) : *timer;
      if (t > limit || result_.events > kMaxEvents) {
        result_.outcome = RunOutcome::kTimeLimit;
        break;
      }
      now_ = t;
      batch.clear();
      while (!queue_.empty() && queue_.Top().time == now_) batch.push_back(queue_.Pop());
      std::stable_sort(batch.begin(), batch.end(), [](const auto& a, const auto& b) {
        return static_cast<int>(a.payload.kind) < static_cast<int>(b.payload.kind);
      });
      // Phase order: arrivals, the robot's event, slice expiries.
      std::size_t k = 0;
      for (; k < batch.size() && batch[k].payload.kind == EventKind::kArrival; ++k) {
        ++result_.events;
        Handle(batch[k].payload);
      }
      if (robot) HandleRobot(robot->event);
      for (; k < batch.size(); ++k) {
        ++result_.events;
        Handle(batch[k].payload);
      }
      if (stopped_) break;
      Dispatch();
      if (opt_.check_invariants) CheckInvariants();
    }
    Finish();
    return std::move(result_);
  }

 private:
  static std::vector<BehaviorEntry> MakeEntries(const Scenario& sc) {
    std::vector<BehaviorEntry> out;
    for (const auto& b : sc.behaviors)
      out.push_back({b.behavior.get(), b.priority, b.instance_limit});
    return out;
  }
  static std::vector<Resource> RobotResources(const Scenario& sc) {
    Resource arm;
    arm.id = "arm";
    arm.type = "arm";
    arm.kind = ResourceKind::kRobotComponent;
    arm.preemptive = true;
    arm.pose = sc.home;
    Resource gripper = arm;
    gripper.id = "gripper";
    gripper.type = "gripper";
    return {arm, gripper};
  }

  void Trace(ProcessId p, const char* event, std::string detail = {}) {
    if (!opt_.record_trace) return;
    TraceEvent e;
    e.time = trace_at_ ? *trace_at_ : now_;
    if (p != kNoProcess) {
      e.process = kernel_.process(p).name;
      e.behavior = kernel_.behavior_of(p).name();
    }
    e.event = event;
    e.detail = std::move(detail);
    result_.trace.push_back(std::move(e));
    if (opt_.on_trace) opt_.on_trace(result_.trace.back());
  }

  ProcCtx& Ctx(ProcessId p) { return ctx_.at(static_cast<std::size_t>(p)); }

  // ---- status bookkeeping -----------------------------------------------------------------
  void SetStatus(ProcessId p, ProcessStatus s) {
    ProcCtx& c = Ctx(p);
    const SimTime spent = now_ - c.since;
    switch (c.last_status) {
      case ProcessStatus::kReady:
        c.m.ready_total += spent;
        break;
      case ProcessStatus::kActive:
        c.m.active_total += spent;
        break;
      case ProcessStatus::kBlocked:
        c.m.blocked_total += spent;
        break;
      case ProcessStatus::kTerminated:
        break;
    }
    c.since = now_;
    if (s != c.last_status && s != ProcessStatus::kActive && s != ProcessStatus::kTerminated) {
      Trace(p, s == ProcessStatus::kReady ? "ready" : "blocked");
    }
    if (s == ProcessStatus::kReady && c.last_status != ProcessStatus::kReady && !c.restamped)
      Stamp(p);
    c.last_status = s;
    if (s != ProcessStatus::kTerminated) kernel_.SetStatus(p, s);
  }
  void Stamp(ProcessId p) { Ctx(p).stamp = next_stamp_++; }

  // ---- geometry -----------------------------------------------------------------------------
  Pose RefPose(ProcessId p, const std::string& ref) {
    ProcCtx& c = Ctx(p);
    auto it = c.frame_poses.find(ref);
    if (it != c.frame_poses.end()) return it->second;
    if (auto r = kernel_.Bound(p, ref)) {
      const Pose pose = kernel_.resources()[*r].pose;
      if (!kernel_.resources()[*r].preemptive) c.frame_poses[ref] = pose;
      return pose;
    }
    return Pose::Identity();
  }

  template <typename Resolve>
  TimedPath MakePath(const Transition& t, Resolve resolve,
                     const std::map<std::string, ResourceIndex>* refs) {
    TimedPath path;
    const Action& a = t.action;
    if (a.IsAbstract()) {
      path.abstract = true;
      path.duration = SimTime::Seconds(*a.fixed_duration_s).ns();
      return path;
    }
    const Frame frame = robosched::BuildFrame(a.frame, resolve);
    const auto& samples = a.segment.samples;
    path.poses.reserve(samples.size());
    for (const auto& s : samples) path.poses.push_back(frame.ToWorld(s.pose));
    std::int64_t t_ns = 0;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      if (k > 0) {
        t_ns += motion_
                    ->StepDuration(path.poses[k - 1], path.poses[k],
                                   samples[k].t_s - samples[k - 1].t_s)
                    .ns();
      }
      path.arrive.push_back(t_ns);
      for (const auto& tc : a.tools) {
        if (tc.sample != k) continue;
        t_ns += SimTime::Seconds(tc.kind == ToolCommand::Kind::kClose ? sc_.limits.grasp_s
                                                                      : sc_.limits.release_s)
                    .ns();
        TimedPath::Tool tool{t_ns, k, tc.kind, std::nullopt};
        if (refs && !tc.object.empty()) {
          auto it = refs->find(tc.object);
          if (it != refs->end()) tool.object = it->second;
        }
        path.tools.push_back(tool);
      }
      path.depart.push_back(t_ns);
    }
    path.duration = t_ns;
    return path;
  }

  /// Nominal durations of every transition of a new process (SJF/SRTF job length), with
  /// unbound refs resolved to the first matching resource.
  std::vector<std::int64_t> Nominal(ProcessId p) {
    const Behavior& beh = kernel_.behavior_of(p);
    std::vector<std::int64_t> out;
    for (const auto& t : beh.transitions()) {
      auto resolve = [&](const std::string& ref) -> Pose {
        if (kernel_.Bound(p, ref) || Ctx(p).frame_poses.count(ref)) return RefPose(p, ref);
        for (const auto& c : t.conditions) {
          if (c.ref != ref) continue;
          if (c.type == "arm") return sc_.home;
          for (const auto& r : kernel_.resources()) {
            if (Match(c, r)) return r.pose;
          }
        }
        return Pose::Identity();
      };
      out.push_back(MakePath(t, resolve, nullptr).duration);
    }
    return out;
  }

  /// Remaining nominal time: the rest of the current action plus the first-outgoing chain.
  std::int64_t Remaining(ProcessId p) {
    const Process& proc = kernel_.process(p);
    const Behavior& beh = kernel_.behavior_of(p);
    ProcCtx& c = Ctx(p);
    std::int64_t rem = 0;
    std::size_t state = proc.state;
    if (proc.current_transition && c.path) {
      std::int64_t progress = c.progress;
      if (p == active_ && mode_ == Mode::kRunning) progress += (now_ - action_start_).ns();
      rem += c.path->duration - progress;
      state = beh.transitions()[*proc.current_transition].to;
    }
    for (std::size_t guard = 0; guard < beh.transitions().size() && !beh.IsFinal(state); ++guard) {
      const auto out = beh.Outgoing(state);
      if (out.empty()) break;
      rem += c.nominal[out.front()];
      state = beh.transitions()[out.front()].to;
    }
    return rem;
  }

  // ---- event handlers ----------------------------------------------------------------------
  void Handle(const SimEvent& e) {
    switch (e.kind) {
      case EventKind::kArrival: {
        const ScenarioObject& o = sc_.objects[e.object];
        const ResourceIndex r = kernel_.AddResource(o.resource);
        if (place_.size() <= r) place_.resize(r + 1, Place::kAbsent);
        place_[r] = Place::kScene;
        if (opt_.record_trace) {
          TraceEvent t;
          t.time = now_;
          t.event = "arrival";
          t.detail = o.resource.id;
          result_.trace.push_back(t);
          if (opt_.on_trace) opt_.on_trace(result_.trace.back());
        }
        break;
      }
      case EventKind::kSliceExpiry:
        if (e.generation != slice_gen_ || active_ == kNoProcess) break;
        slice_expired_ = true;
        Trace(active_, "slice_expired");
        break;
    }
  }

  /// Applies the tool commands of the process's action that took effect by `upto` ns.
  void ApplyTools(ProcessId p, std::int64_t upto) {
    ProcCtx& c = Ctx(p);
    if (!c.path) return;
    while (c.next_tool < c.path->tools.size() && c.path->tools[c.next_tool].at <= upto) {
      ApplyTool(p);
    }
  }

  /// Applies the tool commands of the running command that the robot reports done.
  void ApplyToolSteps(ProcessId p, std::size_t done) {
    ProcCtx& c = Ctx(p);
    if (!c.path) return;
    while (c.next_tool < c.path->tools.size() && c.next_tool < cmd_first_tool_ + done) {
      ApplyTool(p);
    }
  }

  void ApplyTool(ProcessId p) {
    ProcCtx& c = Ctx(p);
    {
      const auto& tool = c.path->tools[c.next_tool++];
      const Pose tcp = c.path->PoseAt(tool.at);
      // Tool commands are applied lazily; their trace events and placements carry the time
      // the gripper really acted.
      const SimTime when = action_start_ + SimTime::Nanoseconds(tool.at - run_from_);
      trace_at_ = when;
      if (tool.kind == ToolCommand::Kind::kClose) {
        if (tool.object && !held_) {
          held_ = *tool.object;
          held_by_ = p;
          grasp_offset_ = tcp.Inverse() * kernel_.resources()[*tool.object].pose;
          place_[*tool.object] = Place::kGripper;
          Trace(p, "grasp", kernel_.resources()[*tool.object].id);
          NoteTool(tool.at, true, kernel_.resources()[*tool.object].id);
        }
      } else if (held_) {
        const ResourceIndex obj = *held_;
        NoteTool(tool.at, false, kernel_.resources()[obj].id);
        kernel_.SetResourcePose(obj,
                                Settle(p, obj, tcp * grasp_offset_, std::nullopt, false, when));
        place_[obj] = Place::kScene;
        held_.reset();
        held_by_ = kNoProcess;
        Trace(p, "release", kernel_.resources()[obj].id);
      }
      trace_at_.reset();
    }
  }

  // ---- the robot: commands and events -------------------------------------------------------
  RobotCommand NewCommand(std::int64_t duration_ns) {
    RobotCommand cmd;
    cmd.id = next_command_++;
    cmd.duration_ns = duration_ns;
    return cmd;
  }

  void BeginCommand(RobotCommand cmd,
                    std::vector<std::pair<ResourceIndex, std::string>> notes = {}) {
    robot_cmd_ = cmd.id;
    switch_notes_ = std::move(notes);
    robot_.Begin(cmd, now_);
  }

  /// The rest of a task action from `from` ns as a trajectory: the TCP's samples (holding
  /// still through each tool dwell) and the tool commands not yet applied.
  void FillTaskCommand(RobotCommand& cmd, const TimedPath& path, std::int64_t from,
                       std::size_t next_tool) {
    if (path.abstract) {
      cmd.samples = {{0, tcp_}, {cmd.duration_ns, tcp_}};
      return;
    }
    constexpr std::size_t kNone = static_cast<std::size_t>(-1);
    std::vector<std::size_t> index(path.poses.size(), kNone);
    cmd.samples.push_back({0, path.PoseAt(from)});
    for (std::size_t k = 0; k < path.poses.size(); ++k) {
      if (path.arrive[k] > from) {
        cmd.samples.push_back({path.arrive[k] - from, path.poses[k]});
        index[k] = cmd.samples.size() - 1;
      } else if (path.depart[k] > from) {
        index[k] = 0;  // resting at sample k when the command starts
      }
      if (index[k] != kNone && path.depart[k] > std::max(path.arrive[k], from))
        cmd.samples.push_back({path.depart[k] - from, path.poses[k]});
    }
    // The object each step grasps or lets go of (a release names the object then held).
    constexpr ResourceIndex kEmpty = static_cast<ResourceIndex>(-1);
    ResourceIndex holding = held_ && held_by_ == active_ ? *held_ : kEmpty;
    for (std::size_t t = next_tool; t < path.tools.size(); ++t) {
      const auto& tool = path.tools[t];
      GripperStep step;
      step.t_ns = std::max<std::int64_t>(0, tool.at - from);
      step.after_sample = index[tool.sample] == kNone ? 0 : index[tool.sample];
      step.close = tool.kind == ToolCommand::Kind::kClose;
      if (step.close) {
        if (tool.object && holding == kEmpty) holding = *tool.object;
        if (tool.object) step.object = kernel_.resources()[*tool.object].id;
      } else if (holding != kEmpty) {
        step.object = kernel_.resources()[holding].id;
        holding = kEmpty;
      }
      cmd.gripper.push_back(std::move(step));
    }
  }

  void HandleRobot(const RobotEvent& e) {
    ++result_.events;
    using K = RobotEvent::Kind;
    switch (e.kind) {
      case K::kDone:
        if (robot_cmd_ == 0 || e.command != robot_cmd_) break;  // stale
        robot_cmd_ = 0;
        if (mode_ == Mode::kSwitching) {
          StartAction();
        } else if (mode_ == Mode::kRunning) {
          FinishAction();
        }
        break;
      case K::kFailed:
      case K::kStopped:
        Fault(e);
        break;
      case K::kObjectSeen:
      case K::kObjectGone:
        Perceive(e);
        break;
      case K::kStarted:
      case K::kProgress:
        break;
    }
  }

  /// The robot failed or stopped on its own: the run stops at a consistent point and reports
  /// where every object is. A journal replay continues from here (RealTimeRobot).
  void Fault(const RobotEvent& e) {
    stopped_ = true;
    result_.outcome = RunOutcome::kFault;
    auto& rep = result_.report;
    const char* what = e.kind == RobotEvent::Kind::kStopped ? "stopped" : ToString(e.fault);
    rep.push_back(fmt::format("fault at {} s: {}: {} (robot command {}, after {} s of it)",
                              FormatSeconds(now_), what, e.reason.empty() ? "-" : e.reason,
                              e.command, FormatSeconds(SimTime::Nanoseconds(e.progress_ns))));
    std::map<ResourceIndex, std::string> override_line;
    if (active_ != kNoProcess && mode_ == Mode::kRunning) {
      ProcCtx& c = Ctx(active_);
      ApplyToolSteps(active_, e.gripper_done);
      if (e.fault == FaultKind::kGrasp && c.next_tool < c.path->tools.size() &&
          c.path->tools[c.next_tool].object) {
        const ResourceIndex obj = *c.path->tools[c.next_tool].object;
        if (place_[obj] == Place::kScene) place_[obj] = Place::kUnknown;
      }
      const std::int64_t at = std::min(c.path->duration, run_from_ + e.progress_ns);
      rep.push_back(
          fmt::format("{} suspended at {} s of transition {} ({} s long); the arm is stopped",
                      kernel_.process(active_).name, FormatSeconds(SimTime::Nanoseconds(at)),
                      *kernel_.process(active_).current_transition,
                      FormatSeconds(SimTime::Nanoseconds(c.path->duration))));
    } else if (active_ != kNoProcess) {
      rep.push_back(
          fmt::format("{}: robot moves before its next action were interrupted; the "
                      "arm is stopped",
                      kernel_.process(active_).name));
      for (std::size_t i = e.gripper_done; i < switch_notes_.size(); ++i)
        override_line[switch_notes_[i].first] = switch_notes_[i].second;
    }
    const auto& res = kernel_.resources();
    for (ResourceIndex r = 0; r < res.size(); ++r) {
      if (res[r].preemptive) continue;
      if (auto it = override_line.find(r); it != override_line.end()) {
        rep.push_back(it->second);
        continue;
      }
      rep.push_back(Whereabouts(r));
    }
    for (const auto& line : rep) Trace(kNoProcess, "fault", line);
  }

  /// Where object `r` is, as the world model knows it.
  std::string Whereabouts(ResourceIndex r) const {
    const Resource& o = kernel_.resources()[r];
    const Place place = r < place_.size() ? place_[r] : Place::kAbsent;
    switch (place) {
      case Place::kScene:
        return fmt::format("{}: in the scene at ({:.4f}, {:.4f}, {:.4f}) m", o.id,
                           o.pose.position.x(), o.pose.position.y(), o.pose.position.z());
      case Place::kGripper:
        return fmt::format("{}: in the gripper (held for {})", o.id,
                           held_by_ == kNoProcess ? "-" : kernel_.process(held_by_).name);
      case Place::kDeployed:
        for (const auto& c : ctx_) {
          if (c.deployed && c.deployed->object == r) {
            return fmt::format("{}: in deploy slot {}[{}] (for {})", o.id,
                               sc_.deploy_areas[c.deployed->area].id, c.deployed->slot,
                               c.m.process);
          }
        }
        return fmt::format("{}: in a deploy slot", o.id);
      case Place::kUnknown:
        return fmt::format(
            "{}: unknown, needs perception (last seen at ({:.4f}, {:.4f}, "
            "{:.4f}) m)",
            o.id, o.pose.position.x(), o.pose.position.y(), o.pose.position.z());
      case Place::kAbsent:
        break;
    }
    return fmt::format("{}: not in the world", o.id);
  }

  /// Perception: an object was seen (at a pose) or vanished from view.
  void Perceive(const RobotEvent& e) {
    const auto& res = kernel_.resources();
    for (ResourceIndex r = 0; r < res.size(); ++r) {
      if (res[r].preemptive || res[r].id != e.object || r >= place_.size()) continue;
      if (e.kind == RobotEvent::Kind::kObjectSeen &&
          (place_[r] == Place::kScene || place_[r] == Place::kUnknown)) {
        kernel_.SetResourcePose(r, e.pose);
        place_[r] = Place::kScene;
        Trace(kNoProcess, "seen", e.object);
      } else if (e.kind == RobotEvent::Kind::kObjectGone && place_[r] == Place::kScene) {
        place_[r] = Place::kUnknown;
        Trace(kNoProcess, "gone", e.object);
      }
      return;
    }
    Trace(kNoProcess, "perception", fmt::format("{}: not an object of the scenario", e.object));
  }

  void StartAction() {
    Demand(active_ != kNoProcess, "an action starts without an active process");
    ProcCtx& c = Ctx(active_);
    Demand(c.path.has_value(), "an action starts without a path");
    mode_ = Mode::kRunning;
    action_start_ = now_;
    run_from_ = c.progress;
    if (c.progress == 0) {
      c.held_at_start.reset();
      if (held_ && held_by_ == active_) c.held_at_start = std::make_pair(*held_, grasp_offset_);
    }
    if (opt_.record_motions) BeginPiece(active_);
    Trace(active_, c.progress > 0 ? "resume" : "transition_start",
          fmt::format("transition {} at {} s of {} s", *kernel_.process(active_).current_transition,
                      FormatSeconds(SimTime::Nanoseconds(c.progress)),
                      FormatSeconds(SimTime::Nanoseconds(c.path->duration))));
    cmd_first_tool_ = c.next_tool;
    RobotCommand cmd = NewCommand(c.path->duration - c.progress);
    if (trajectories_) {
      cmd.label = fmt::format("task {} transition {}", kernel_.process(active_).name,
                              *kernel_.process(active_).current_transition);
      FillTaskCommand(cmd, *c.path, c.progress, c.next_tool);
    }
    BeginCommand(std::move(cmd));
    if (auto q = policy_.quantum_ns(); q && !slice_running_) {
      slice_running_ = true;
      queue_.Push(now_ + SimTime::Nanoseconds(*q),
                  SimEvent{EventKind::kSliceExpiry, 0, ++slice_gen_});
    }
  }

  void FinishAction() {
    const ProcessId p = active_;
    ProcCtx& c = Ctx(p);
    ApplyTools(p, c.path->duration);
    if (opt_.record_motions) EndPiece(p, c.path->duration);
    if (!c.path->abstract) tcp_ = c.path->poses.back();
    result_.task_motion += now_ - action_start_;
    c.path.reset();
    c.progress = 0;
    c.next_tool = 0;
    c.saved_pose.reset();
    mode_ = Mode::kIdle;
    const std::size_t t = *kernel_.process(p).current_transition;
    // Unstable releases of this action are acted on now that it has ended.
    if (!c.unstable.empty()) {
      if (HandleUnstable(p)) return;                       // failed
      if (!kernel_.process(p).current_transition) return;  // rolled back: runs again
    }
    c.retries = 0;
    if (kernel_.CompleteTransition(p)) {
      SetStatus(p, ProcessStatus::kTerminated);
      c.m.terminated = now_;
      c.m.finished = true;
      Trace(p, "terminated");
      active_ = kNoProcess;
      slice_running_ = false;
      ++slice_gen_;
      if (held_ && held_by_ == p) {  // a behavior ended holding an object: it stays in the gripper
        Trace(p, "warning", "terminated holding an object");
      }
    } else {
      Trace(p, "transition_done", fmt::format("transition {}", t));
    }
  }

  // ---- unstable placements ----------------------------------------------------------------
  /// Acts on the unstable releases of p's current transition per its behavior's policy (the
  /// action has ended or p was just suspended). Returns true when p failed.
  bool HandleUnstable(ProcessId p) {
    ProcCtx& c = Ctx(p);
    const auto unstable = std::move(c.unstable);
    c.unstable.clear();
    if (unstable.empty()) return false;
    const PlacementPolicy& policy = kernel_.behavior_of(p).placement_policy();
    if (policy.on_unstable == UnstablePlacementPolicy::kContinue) return false;
    std::vector<std::string> what;
    std::vector<ResourceIndex> objects;
    for (const auto& [obj, reason] : unstable) {
      what.push_back(fmt::format("{}: {}", kernel_.resources()[obj].id, reason));
      objects.push_back(obj);
    }
    const std::size_t t = *kernel_.process(p).current_transition;
    std::string why =
        fmt::format("unstable placement in transition {}: {}", t, fmt::join(what, "; "));
    if (policy.on_unstable == UnstablePlacementPolicy::kRetry) {
      if (c.retries >= policy.max_retries) {
        why += fmt::format(" (after {} {})", c.retries, c.retries == 1 ? "retry" : "retries");
      } else if (const std::string blocker = RollBack(p); !blocker.empty()) {
        why += " (" + blocker + ")";
      } else {
        ++c.retries;
        ++c.m.retries;
        Trace(p, "retry",
              fmt::format("transition {} again ({} of {}): {}", t, c.retries, policy.max_retries,
                          fmt::join(what, "; ")));
        return false;
      }
    }
    FailProcess(p, why, objects);
    return true;
  }

  /// Rolls p's current transition back (retry): the process keeps its state, the frames of
  /// objects that moved are re-bound to where they are now, and the object it held when the
  /// transition started is grasped again before the action runs from its start. Returns why
  /// that is impossible (nothing is changed then), or an empty string.
  std::string RollBack(ProcessId p) {
    ProcCtx& c = Ctx(p);
    const bool holds = held_ && held_by_ == p;
    if (holds && (!c.held_at_start || c.held_at_start->first != *held_))
      return "the gripper holds an object grasped after the release: no rollback";
    kernel_.AbortTransition(p);
    c.path.reset();
    c.progress = 0;
    c.next_tool = 0;
    c.saved_pose.reset();
    for (const auto& [ref, r] : kernel_.process(p).bindings) {
      const auto it = c.frame_poses.find(ref);
      if (it != c.frame_poses.end() && !kernel_.resources()[r].preemptive)
        it->second = kernel_.resources()[r].pose;
    }
    if (c.held_at_start && !holds) c.grasp_back = c.held_at_start;
    return {};
  }

  /// Ends p as failed: an object still in the gripper for it is set down where the gripper is,
  /// everything it holds is released (not counted as applied) and its behavior will not start
  /// again on `objects` (the ones whose placement failed).
  void FailProcess(ProcessId p, const std::string& why, const std::vector<ResourceIndex>& objects) {
    ProcCtx& c = Ctx(p);
    Demand(!c.deployed, "a failing process has a deployed object");
    if (held_ && held_by_ == p) {
      const ResourceIndex obj = *held_;
      kernel_.SetResourcePose(obj, Settle(p, obj, tcp_ * grasp_offset_, std::nullopt, false));
      place_[obj] = Place::kScene;
      held_.reset();
      held_by_ = kNoProcess;
      Trace(p, "release", kernel_.resources()[obj].id);
      c.unstable.clear();
    }
    SetStatus(p, ProcessStatus::kTerminated);
    kernel_.FailProcess(p, objects);
    c.path.reset();
    c.progress = 0;
    c.next_tool = 0;
    c.saved_pose.reset();
    c.grasp_back.reset();
    c.m.terminated = now_;
    c.m.failed = true;
    c.m.failure = why;
    Trace(p, "failed", why);
    if (active_ == p) {
      active_ = kNoProcess;
      mode_ = Mode::kIdle;
      slice_running_ = false;
      ++slice_gen_;
    }
  }

  /// Moves from `tcp` to `obj` and grasps it with `offset` for q (a regrasp from a deploy slot
  /// or after a rollback), starting at `at`. Returns the time it takes; `tcp` ends at the grasp.
  SimTime GraspAgain(ProcessId q, ResourceIndex obj, const Pose& offset, Pose& tcp, SimTime at,
                     CommandParts* parts = nullptr, SimTime base = SimTime::Zero()) {
    const Pose grasp = kernel_.resources()[obj].pose * offset.Inverse();
    const SimTime move = motion_->MoveDuration(tcp, grasp);
    const SimTime total = move + SimTime::Seconds(sc_.limits.grasp_s);
    if (parts) {
      parts->samples.push_back({(base + move).ns(), grasp});
      parts->samples.push_back({(base + total).ns(), grasp});
      parts->steps.push_back(
          {(base + total).ns(), parts->samples.size() - 2, true, kernel_.resources()[obj].id});
    }
    if (opt_.record_motions) {
      const std::string& id = kernel_.resources()[obj].id;
      RecordMove(q, MotionKind::kRegrasp, tcp, grasp, at, move,
                 SimTime::Seconds(sc_.limits.grasp_s), {id});
      result_.motions.back().tools.push_back({at + total, 1, true, id, offset});
    }
    tcp = grasp;
    held_ = obj;
    held_by_ = q;
    grasp_offset_ = offset;
    place_[obj] = Place::kGripper;
    return total;
  }

  // ---- dispatch -----------------------------------------------------------------------------
  /// One decision per instant. The ready-queue stamp an expired process got for re-entering
  /// the queue (before or after the processes created now, per rr_arrival_order) is its place
  /// for the whole instant: its suspension below does not stamp it again.
  void Dispatch() {
    Decide();
    for (auto& c : ctx_) c.restamped = false;
  }

  void Decide() {
    const bool after = sc_.rr_arrival_order == RrArrivalOrder::kAfterPreempted;
    if (slice_expired_ && after) Restamp();
    for (ProcessId p : kernel_.SpawnProcesses()) {
      ctx_.emplace_back();
      ProcCtx& c = Ctx(p);
      c.since = now_;
      c.m.process = kernel_.process(p).name;
      c.m.behavior = kernel_.behavior_of(p).name();
      c.m.ready = now_;
      c.m.first_active = SimTime::Nanoseconds(-1);
      for (const auto& [ref, r] : kernel_.process(p).bindings)
        c.frame_poses[ref] = kernel_.resources()[r].pose;
      c.nominal = Nominal(p);
      Stamp(p);
      if (first_ready_ < SimTime::Zero()) first_ready_ = now_;
      std::vector<std::string> objs;
      for (const auto& [ref, r] : kernel_.process(p).bindings)
        objs.push_back(ref + "=" + kernel_.resources()[r].id);
      Trace(p, "created", fmt::format("{}", fmt::join(objs, " ")));
    }
    if (slice_expired_ && !after) Restamp();
    if (mode_ == Mode::kSwitching) return;

    // Refresh the lists of the processes that are not active.
    std::vector<Candidate> cands;
    for (const auto& proc : kernel_.processes()) {
      if (proc.status == ProcessStatus::kTerminated || proc.id == active_) continue;
      const ProcessStatus s = kernel_.EvaluateStatus(proc.id);
      if (s != Ctx(proc.id).last_status) SetStatus(proc.id, s);
      if (s != ProcessStatus::kReady) continue;
      if (Buried(proc.id)) {
        // Its deployed object has others on top: not dispatchable until it is on top again.
        if (!Ctx(proc.id).buried_noted) Trace(proc.id, "buried", DescribeBuried(proc.id));
        Ctx(proc.id).buried_noted = true;
        continue;
      }
      cands.push_back(MakeCandidate(proc.id));
    }
    bool active_can_continue = false;
    if (active_ != kNoProcess) {
      active_can_continue = mode_ == Mode::kRunning || kernel_.Next(active_).check.can_run;
      if (active_can_continue) cands.push_back(MakeCandidate(active_));
    }
    std::sort(cands.begin(), cands.end(),
              [](const Candidate& a, const Candidate& b) { return a.id < b.id; });
    SchedulingInput in{cands, active_can_continue ? active_ : kNoProcess, slice_expired_};
    ProcessId chosen = policy_.Select(in);
    const bool expired = slice_expired_;
    slice_expired_ = false;

    if (chosen != kNoProcess && chosen == active_) {
      if (expired) {  // alone in the queue: a fresh slice, no switch
        slice_running_ = false;
        ++slice_gen_;
        if (mode_ == Mode::kRunning) {
          slice_running_ = true;
          queue_.Push(now_ + SimTime::Nanoseconds(*policy_.quantum_ns()),
                      SimEvent{EventKind::kSliceExpiry, 0, ++slice_gen_});
        }
      }
      if (mode_ == Mode::kIdle) BeginNext(chosen);
      return;
    }
    // Tool commands of the running action take effect lazily; bring them up to now so that
    // an object grasped earlier in this action counts as held when deciding on a deploy slot.
    // A real robot lags the coordinator's clock: stop it first, and its report says what the
    // gripper really did.
    bool halted = false;
    if (chosen != kNoProcess && active_ != kNoProcess && mode_ == Mode::kRunning) {
      if (trajectories_) {
        HaltRunning(active_);
        halted = true;
      } else {
        ApplyTools(active_, Ctx(active_).progress + (now_ - action_start_).ns());
      }
    }
    if (chosen != kNoProcess && held_ && held_by_ != chosen && FreeSlot(chosen) == std::nullopt) {
      // Nowhere to set the held object down: only its holder may use the robot.
      const ProcessId holder = held_by_;
      const bool holder_runnable = std::any_of(cands.begin(), cands.end(),
                                               [&](const Candidate& c) { return c.id == holder; });
      if (holder_runnable && holder == active_) {
        Trace(active_, "no_deploy_slot", "preemption refused");
        if (halted) {
          StartAction();  // on from where the robot stopped
        } else if (mode_ == Mode::kIdle) {
          BeginNext(active_);
        }
        return;
      }
      if (!holder_runnable) {
        // The holder waits and the object blocks the gripper: nobody can run until the holder can.
        if (active_ != kNoProcess) {
          Trace(holder, "no_deploy_slot",
                fmt::format("{} stays in the gripper", kernel_.resources()[*held_].id));
          Suspend(active_, active_can_continue);
        }
        return;
      }
      chosen = holder;
    }
    if (active_ != kNoProcess) Suspend(active_, active_can_continue);
    if (chosen == kNoProcess) return;
    SwitchTo(chosen);
  }

  void Restamp() {
    if (active_ == kNoProcess) return;
    Stamp(active_);
    Ctx(active_).restamped = true;
  }

  Candidate MakeCandidate(ProcessId p) {
    Candidate c;
    c.id = p;
    c.priority = kernel_.behaviors()[kernel_.process(p).behavior].priority;
    c.remaining_ns = Remaining(p);
    c.queue_stamp = Ctx(p).stamp;
    return c;
  }

  /// The active process continues with its next transition (robot idle, no switch).
  void BeginNext(ProcessId p) {
    ProcCtx& c = Ctx(p);
    SimTime again = SimTime::Zero();
    CommandParts parts;
    if (trajectories_) parts.samples.push_back({0, tcp_});
    if (c.grasp_back) {
      // A rolled-back transition: first grasp the object again where it came to rest.
      const auto [obj, offset] = *c.grasp_back;
      c.grasp_back.reset();
      if (trajectories_) {
        parts.notes.emplace_back(obj,
                                 fmt::format("{}: in the scene where it came to rest (its "
                                             "grasp again for {} was not done)",
                                             kernel_.resources()[obj].id, kernel_.process(p).name));
      }
      again = GraspAgain(p, obj, offset, tcp_, now_, trajectories_ ? &parts : nullptr);
      Trace(p, "regrasp",
            fmt::format("{} where it came to rest ({} s)", kernel_.resources()[obj].id,
                        FormatSeconds(again)));
    }
    PreparePath(p);
    const Pose start = c.path->abstract ? tcp_ : c.path->poses.front();
    const SimTime connect = motion_->MoveDuration(tcp_, start);
    if (opt_.record_motions && connect > SimTime::Zero())
      RecordMove(p, MotionKind::kConnect, tcp_, start, now_ + again, connect, SimTime::Zero(), {});
    tcp_ = start;
    if (connect + again > SimTime::Zero()) {
      // A gap between consecutive segments (and a grasp after a rollback) is task motion.
      result_.task_motion += connect + again;
      mode_ = Mode::kSwitching;
      RobotCommand cmd = NewCommand((connect + again).ns());
      if (trajectories_) {
        cmd.label = fmt::format("connect {}", kernel_.process(p).name);
        parts.samples.push_back({(connect + again).ns(), start});
        cmd.samples = std::move(parts.samples);
        cmd.gripper = std::move(parts.steps);
      }
      BeginCommand(std::move(cmd), std::move(parts.notes));
      return;
    }
    StartAction();
  }

  /// Acquires the next transition's resources and realises its path in the world.
  void PreparePath(ProcessId p) {
    ProcCtx& c = Ctx(p);
    if (kernel_.process(p).current_transition && c.path) {
      // Interrupted: resume it, re-acquiring the preemptive resources withdrawn at suspension.
      kernel_.BeginTransition(p);
      return;
    }
    const std::size_t t = kernel_.BeginTransition(p);
    const auto& tr = kernel_.behavior_of(p).transitions()[t];
    const auto& bindings = kernel_.process(p).bindings;
    auto resolve = [&](const std::string& ref) { return RefPose(p, ref); };
    c.path = MakePath(tr, resolve, &bindings);
    c.progress = 0;
    c.next_tool = 0;
  }

  /// Stops the running action of `p` where the robot gets to; its progress and the tool
  /// commands done by then are applied. The process stays active.
  void HaltRunning(ProcessId p) {
    ProcCtx& c = Ctx(p);
    // Stop at the next safe point; the robot says how far it got.
    const TimedRobotEvent halted = robot_.Halt(now_);
    robot_cmd_ = 0;
    now_ = std::max(now_, halted.time);
    c.progress = halted.event.kind == RobotEvent::Kind::kDone
                     ? c.path->duration
                     : std::min(c.path->duration, run_from_ + halted.event.progress_ns);
    if (trajectories_ && halted.event.kind != RobotEvent::Kind::kDone) {
      ApplyToolSteps(p, halted.event.gripper_done);
    } else {
      ApplyTools(p, c.progress);
    }
    if (opt_.record_motions) EndPiece(p, c.progress);
    if (!c.path->abstract) tcp_ = c.path->PoseAt(c.progress);
    result_.task_motion += now_ - action_start_;
    mode_ = Mode::kIdle;
  }

  void Suspend(ProcessId p, bool could_continue) {
    ProcCtx& c = Ctx(p);
    if (mode_ == Mode::kRunning) HaltRunning(p);
    if (could_continue) {
      ++c.m.preemptions;
      Trace(p, "preempted",
            fmt::format("at {} s of the action", FormatSeconds(SimTime::Nanoseconds(c.progress))));
    }
    c.saved_pose = tcp_;
    kernel_.WithdrawPreemptive(p);
    slice_running_ = false;
    ++slice_gen_;
    active_ = kNoProcess;
    // An unstable release of the interrupted action is acted on at suspension.
    if (!c.unstable.empty() && HandleUnstable(p)) return;
    const ProcessStatus s = kernel_.EvaluateStatus(p);
    SetStatus(p, s);
  }

  /// Every deploy slot in the order deposits try them: empty slots first, then slots with room
  /// on top (stacking), then full ones, each group in area and slot order. The slot holding the
  /// deployed object of `for_process` (about to be regrasped) has no room for it.
  std::vector<std::pair<std::size_t, int>> SlotOrder(ProcessId for_process) const {
    std::array<std::vector<std::pair<std::size_t, int>>, 3> groups;
    std::optional<std::pair<std::size_t, int>> own;
    if (for_process != kNoProcess) {
      if (const auto& d = ctx_.at(static_cast<std::size_t>(for_process)).deployed)
        own = std::make_pair(d->area, d->slot);
    }
    for (std::size_t a = 0; a < slots_.size(); ++a) {
      const std::size_t cap = static_cast<std::size_t>(sc_.deploy_areas[a].stack);
      for (std::size_t k = 0; k < slots_[a].size(); ++k) {
        const auto key = std::make_pair(a, static_cast<int>(k));
        const std::size_t n = slots_[a][k].size();
        groups[n == 0 ? 0 : (n < cap && key != own) ? 1 : 2].push_back(key);
      }
    }
    std::vector<std::pair<std::size_t, int>> out = groups[0];
    out.insert(out.end(), groups[1].begin(), groups[1].end());
    out.insert(out.end(), groups[2].begin(), groups[2].end());
    return out;
  }
  bool HasRoom(std::pair<std::size_t, int> slot, ProcessId for_process) const {
    const auto& stack = slots_[slot.first][static_cast<std::size_t>(slot.second)];
    if (stack.empty()) return true;
    if (for_process != kNoProcess) {
      const auto& d = ctx_.at(static_cast<std::size_t>(for_process)).deployed;
      if (d && d->area == slot.first && d->slot == slot.second) return false;
    }
    return stack.size() < static_cast<std::size_t>(sc_.deploy_areas[slot.first].stack);
  }
  /// The slot a deposit for a switch to `for_process` goes to without physics: the first of
  /// SlotOrder with room.
  std::optional<std::pair<std::size_t, int>> FreeSlot(ProcessId for_process = kNoProcess) const {
    for (const auto& k : SlotOrder(for_process)) {
      if (HasRoom(k, for_process)) return k;
    }
    return std::nullopt;
  }
  /// True when p's deployed object has others on top of it (it cannot be regrasped yet).
  bool Buried(ProcessId p) const {
    const auto& d = ctx_.at(static_cast<std::size_t>(p)).deployed;
    if (!d) return false;
    const auto& stack = slots_[d->area][static_cast<std::size_t>(d->slot)];
    return !stack.empty() && stack.back() != d->object;
  }
  /// "X waits for its cube in deploy[0] under cube_b (deployed by Y)".
  std::string DescribeBuried(ProcessId p) const {
    const auto& d = *ctx_.at(static_cast<std::size_t>(p)).deployed;
    const auto& stack = slots_[d.area][static_cast<std::size_t>(d.slot)];
    std::vector<std::string> above;
    bool seen = false;
    for (ResourceIndex r : stack) {
      if (seen) {
        std::string owner = "nobody";
        for (std::size_t q = 0; q < ctx_.size(); ++q) {
          if (ctx_[q].deployed && ctx_[q].deployed->object == r)
            owner = kernel_.process(static_cast<ProcessId>(q)).name;
        }
        above.push_back(fmt::format("{} (deployed by {})", kernel_.resources()[r].id, owner));
      }
      seen = seen || r == d.object;
    }
    return fmt::format("{} waits for its {} in {}[{}] under {}", kernel_.process(p).name,
                       kernel_.resources()[d.object].id, sc_.deploy_areas[d.area].id, d.slot,
                       fmt::join(above, ", "));
  }
  /// Without physics: where an object deposited in `slot` rests. Empty slot: the slot pose, or
  /// with a surface the slot pose moved so that the object's lowest point is on it; stacked:
  /// the slot's x, y and orientation with the lowest point on the top occupant's highest point.
  Pose GeometricTarget(ResourceIndex obj, std::pair<std::size_t, int> slot) const {
    const DeployArea& area = sc_.deploy_areas[slot.first];
    Pose target = area.SlotPose(slot.second);
    const auto& stack = slots_[slot.first][static_cast<std::size_t>(slot.second)];
    const std::optional<double> surface = SurfaceOf(area);
    if (stack.empty() && !surface) return target;
    const double bottom = ShapeZRange(Shape::Box(kernel_.resources()[obj].size_m),
                                      Pose{Eigen::Vector3d::Zero(), target.orientation})
                              .first;
    if (!stack.empty()) {
      const Resource& top = kernel_.resources()[stack.back()];
      target.position.z() = ShapeZRange(Shape::Box(top.size_m), top.pose).second - bottom;
    } else {
      target.position.z() = *surface - bottom;
    }
    return target;
  }
  /// The deploy area's surface: its surface_z_m, else with a placement model the table top.
  std::optional<double> SurfaceOf(const DeployArea& area) const {
    if (area.surface_z_m) return area.surface_z_m;
    if (opt_.placement && sc_.workcell.table) return Table().top_z_m;
    return std::nullopt;
  }

  void SwitchTo(ProcessId q) {
    ContextSwitch sw;
    sw.time = now_;
    sw.from = last_dispatched_ == kNoProcess ? "" : kernel_.process(last_dispatched_).name;
    sw.to = kernel_.process(q).name;
    Pose tcp = tcp_;
    // The whole switch is one robot command: its samples, gripper steps, and what each step
    // leaves behind if the robot does not get to it (for a fault report).
    CommandParts parts;
    if (trajectories_) parts.samples.push_back({0, tcp_});
    // 1. Deposit an object held for another process in a deploy slot with room.
    if (held_ && held_by_ != q) {
      const auto slot = FreeSlot(q);
      Demand(slot.has_value(), "no free deploy slot");
      const ProcessId owner = held_by_;
      std::pair<std::size_t, int> chosen = *slot;
      Pose obj_pose = GeometricTarget(*held_, *slot);
      std::optional<PlacementResult> settled;
      if (opt_.placement) std::tie(chosen, obj_pose, settled) = ChooseSlot(*held_, *slot, q);
      const DeployArea& area = sc_.deploy_areas[chosen.first];
      auto& stack = slots_[chosen.first][static_cast<std::size_t>(chosen.second)];
      const Pose drop = obj_pose * grasp_offset_.Inverse();
      const SimTime move = motion_->MoveDuration(tcp, drop);
      sw.deploy = move + SimTime::Seconds(sc_.limits.release_s);
      if (opt_.record_motions) {
        // Stacked: the object is set down on the one below.
        std::vector<std::string> contacts;
        if (!stack.empty()) contacts.push_back(kernel_.resources()[stack.back()].id);
        RecordMove(owner, MotionKind::kDeploy, tcp, drop, now_, move,
                   SimTime::Seconds(sc_.limits.release_s), contacts);
        result_.motions.back().tools.push_back(
            {now_ + sw.deploy, 1, false, kernel_.resources()[*held_].id, grasp_offset_});
      }
      if (trajectories_) {
        const std::string& id = kernel_.resources()[*held_].id;
        parts.samples.push_back({move.ns(), drop});
        parts.samples.push_back({sw.deploy.ns(), drop});
        parts.steps.push_back({sw.deploy.ns(), parts.samples.size() - 2, false, id});
        parts.notes.emplace_back(
            *held_, fmt::format("{}: in the gripper (held for {}; its deposit in "
                                "{}[{}] was not done)",
                                id, kernel_.process(owner).name, area.id, chosen.second));
      }
      tcp = drop;
      kernel_.SetResourcePose(*held_,
                              Settle(owner, *held_, obj_pose, settled, true, now_ + sw.deploy));
      place_[*held_] = Place::kDeployed;
      stack.push_back(*held_);
      Ctx(owner).deployed = ProcCtx::Deployed{*held_, chosen.first, chosen.second, grasp_offset_};
      Ctx(owner).buried_noted = false;
      Trace(owner, "deploy",
            fmt::format("{} -> {}[{}]{} ({} s)", kernel_.resources()[*held_].id, area.id,
                        chosen.second,
                        stack.size() > 1 ? fmt::format(" level {}", stack.size() - 1) : "",
                        FormatSeconds(sw.deploy)));
      held_.reset();
      held_by_ = kNoProcess;
    }
    SetStatus(q, ProcessStatus::kActive);
    active_ = q;
    ProcCtx& c = Ctx(q);
    if (c.m.first_active < SimTime::Zero()) c.m.first_active = now_;
    Trace(q, "active");
    // 2. Regrasp its deployed object.
    if (c.deployed) {
      const auto d = *c.deployed;
      auto& stack = slots_[d.area][static_cast<std::size_t>(d.slot)];
      Demand(!stack.empty() && stack.back() == d.object, "regrasp of a buried object");
      stack.pop_back();
      if (trajectories_) {
        parts.notes.emplace_back(
            d.object, fmt::format("{}: in deploy slot {}[{}] (its regrasp for {} was not done)",
                                  kernel_.resources()[d.object].id, sc_.deploy_areas[d.area].id,
                                  d.slot, sw.to));
      }
      sw.regrasp = GraspAgain(q, d.object, d.offset, tcp, now_ + sw.deploy,
                              trajectories_ ? &parts : nullptr, sw.deploy);
      Trace(q, "regrasp",
            fmt::format("{} from {}[{}]{} ({} s)", kernel_.resources()[d.object].id,
                        sc_.deploy_areas[d.area].id, d.slot,
                        stack.empty() ? "" : fmt::format(" level {}", stack.size()),
                        FormatSeconds(sw.regrasp)));
      c.deployed.reset();
    } else if (c.grasp_back) {
      // Rolled back while suspended: grasp the object again where it came to rest.
      const auto [obj, offset] = *c.grasp_back;
      c.grasp_back.reset();
      if (trajectories_) {
        parts.notes.emplace_back(obj, fmt::format("{}: in the scene where it came to rest (its "
                                                  "grasp again for {} was not done)",
                                                  kernel_.resources()[obj].id, sw.to));
      }
      sw.regrasp = GraspAgain(q, obj, offset, tcp, now_ + sw.deploy,
                              trajectories_ ? &parts : nullptr, sw.deploy);
      Trace(q, "regrasp",
            fmt::format("{} where it came to rest ({} s)", kernel_.resources()[obj].id,
                        FormatSeconds(sw.regrasp)));
    }
    // 3. Restore the saved pose, or move to the first pose of the next action.
    PreparePath(q);
    Pose target = tcp;
    if (c.saved_pose) {
      target = *c.saved_pose;
    } else if (!c.path->abstract) {
      target = c.path->poses.front();
    }
    sw.restore = motion_->MoveDuration(tcp, target);
    if (opt_.record_motions && sw.restore > SimTime::Zero()) {
      RecordMove(q, MotionKind::kRestore, tcp, target, now_ + sw.deploy + sw.regrasp, sw.restore,
                 SimTime::Zero(), {});
    }
    tcp_ = target;
    if (sw.restore > SimTime::Zero())
      Trace(q, "restore", fmt::format("{} s", FormatSeconds(sw.restore)));
    c.saved_pose.reset();
    const SimTime total = sw.deploy + sw.regrasp + sw.restore;
    if (trajectories_) parts.samples.push_back({total.ns(), target});
    result_.switch_motion += total;
    if (last_dispatched_ != kNoProcess && last_dispatched_ != q) {
      Trace(q, "switch", fmt::format("from {} ({} s)", sw.from, FormatSeconds(total)));
      result_.switches.push_back(sw);
    }
    last_dispatched_ = q;
    slice_running_ = false;
    ++slice_gen_;
    if (total > SimTime::Zero()) {
      mode_ = Mode::kSwitching;
      RobotCommand cmd = NewCommand(total.ns());
      if (trajectories_) {
        cmd.label = fmt::format("switch {} -> {}", sw.from.empty() ? "(none)" : sw.from, sw.to);
        cmd.samples = std::move(parts.samples);
        cmd.gripper = std::move(parts.steps);
      }
      BeginCommand(std::move(cmd), std::move(parts.notes));
    } else {
      StartAction();
    }
  }

  // ---- placement (physics) ------------------------------------------------------------------
  const PhysicalProperties& PhysicsOf(const Resource& r) const {
    static const PhysicalProperties kDefault;
    const auto it = physics_.find(r.id);
    return it == physics_.end() ? kDefault : it->second;
  }
  Shape ShapeOf(const Resource& r) const {
    using K = PhysicalProperties::ShapeKind;
    const K k = PhysicsOf(r).shape;
    if (k == K::kSphere) return Shape::Sphere(r.size_m.minCoeff() / 2.0);
    if (k == K::kCylinder || (k == K::kAuto && r.type.find("cylinder") != std::string::npos))
      return Shape::Cylinder(std::min(r.size_m.x(), r.size_m.y()) / 2.0, r.size_m.z());
    return Shape::Box(r.size_m);
  }
  PhysicsBody BodyOf(const Resource& r, bool dynamic) const {
    PhysicsBody b;
    b.id = r.id;
    b.shape = ShapeOf(r);
    b.pose = r.pose;
    b.mass_kg = PhysicsOf(r).mass_kg;
    b.friction = PhysicsOf(r).friction;
    b.restitution = PhysicsOf(r).restitution;
    b.dynamic = dynamic;
    return b;
  }
  static bool HasShape(const Resource& r) { return (r.size_m.array() > 0.0).all(); }

  TableSpec Table() const {
    TableSpec t;
    if (!sc_.workcell.table) {
      t.present = false;
      return t;
    }
    const WorkcellBox& b = *sc_.workcell.table;
    t.top_z_m = b.pose.position.z() + b.size_m.z() / 2.0;
    t.center_xy_m = b.pose.position.head<2>();
    t.size_xy_m = b.size_m.head<2>();
    t.thickness_m = b.size_m.z();
    return t;
  }

  /// Every object lying in the world except `skip`, as static bodies.
  std::vector<PhysicsBody> WorldBodies(ResourceIndex skip, bool deployed = true) const {
    std::vector<PhysicsBody> out;
    const auto& res = kernel_.resources();
    for (ResourceIndex r = 0; r < res.size(); ++r) {
      if (r == skip || res[r].preemptive || r >= place_.size() || !HasShape(res[r])) continue;
      if (place_[r] != Place::kScene && (place_[r] != Place::kDeployed || !deployed)) continue;
      // An object that fell off the table lies on the floor, out of this world's reach.
      if (sc_.workcell.table && res[r].pose.position.z() < Table().top_z_m) continue;
      if (IsContainer(res[r])) {
        // An open box: a floor and four walls, 5 mm thick, within the bounding box.
        const Eigen::Vector3d e = res[r].size_m;
        constexpr double kWall = 0.005;
        const std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, 5> parts = {{
            {{e.x(), e.y(), kWall}, {0, 0, (kWall - e.z()) / 2}},
            {{kWall, e.y(), e.z()}, {(e.x() - kWall) / 2, 0, 0}},
            {{kWall, e.y(), e.z()}, {(kWall - e.x()) / 2, 0, 0}},
            {{e.x(), kWall, e.z()}, {0, (e.y() - kWall) / 2, 0}},
            {{e.x(), kWall, e.z()}, {0, (kWall - e.y()) / 2, 0}},
        }};
        for (std::size_t k = 0; k < parts.size(); ++k) {
          PhysicsBody b;
          b.id = fmt::format("{}/{}", res[r].id, k == 0 ? "floor" : "wall");
          b.shape = Shape::Box(parts[k].first);
          b.pose = res[r].pose;
          b.pose.position = res[r].pose.Apply(parts[k].second);
          out.push_back(std::move(b));
        }
        continue;
      }
      out.push_back(BodyOf(res[r], false));
    }
    return out;
  }

  /// The pose a released object is meant to rest in: straight below the release, on the top
  /// of the highest body under it (or the table).
  Pose RestingTarget(const Resource& obj, const Pose& released,
                     const std::vector<PhysicsBody>& world) const {
    double support = sc_.workcell.table ? Table().top_z_m : -1e9;
    const double bottom = released.position.z() - obj.size_m.z() / 2.0;
    for (const auto& b : world) {
      const Eigen::Vector3d half =
          b.shape.kind == ShapeKind::kBox
              ? Eigen::Vector3d(b.shape.box_extents_m / 2.0)
              : Eigen::Vector3d(b.shape.radius_m, b.shape.radius_m, b.shape.height_m / 2.0);
      const Eigen::Vector3d d =
          b.pose.orientation.inverse() * (released.position - b.pose.position);
      if (std::abs(d.x()) > half.x() || std::abs(d.y()) > half.y()) continue;
      const double top = ShapeZRange(b.shape, b.pose).second;
      if (top <= bottom + 1e-6) support = std::max(support, top);
    }
    Pose target = released;
    if (support > -1e8) target.position.z() = support + obj.size_m.z() / 2.0;
    return target;
  }

  /// Where a released object comes to rest; records the placement and reports instability.
  Pose Settle(ProcessId p, ResourceIndex obj, const Pose& released,
              std::optional<PlacementResult> known, bool deploy,
              std::optional<SimTime> at = std::nullopt) {
    const Resource& r = kernel_.resources()[obj];
    PlacementRecord rec;
    rec.process = p == kNoProcess ? "" : kernel_.process(p).name;
    rec.object = r.id;
    rec.time = at ? *at : now_;
    rec.deploy = deploy;
    rec.pose = released;
    if (opt_.placement && HasShape(r)) {
      PlacementResult res;
      if (known) {
        res = *known;
      } else {
        PlacementRequest req;
        req.object = BodyOf(r, true);
        req.object.pose = released;
        req.table = Table();
        req.world = WorldBodies(obj);
        req.target = RestingTarget(r, released, req.world);
        res = opt_.placement->Settle(req);
      }
      rec.pose = res.settled;
      rec.stable = res.stable();
      rec.reason = res.reason;
      if (!rec.stable && res.outcome != PlacementOutcome::kNotSettled) {
        // Parts dropped into a container (a bin) may tumble and pile up: inside its footprint
        // and above the table is where they belong, whatever their attitude.
        if (const auto bin = ContainerUnder(obj, res.settled.position)) {
          rec.stable = true;
          rec.reason.clear();
          Trace(p, "in_container", fmt::format("{} rests in {} ({})", r.id, *bin, res.reason));
        }
      }
      if (!rec.stable) {
        Trace(p, "unstable_placement", fmt::format("{}: {}", r.id, res.reason));
        if (!deploy && p != kNoProcess) Ctx(p).unstable.emplace_back(obj, res.reason);
      }
    }
    result_.placements.push_back(rec);
    return rec.pose;
  }

  /// Containers (type `bin`, or feature container: "true") are open boxes that parts are
  /// dropped into.
  static bool IsContainer(const Resource& r) {
    const auto f = r.features.find("container");
    return r.type == "bin" || (f != r.features.end() && ToString(f->second) == "true");
  }

  /// A container whose footprint holds `at`.
  std::optional<std::string> ContainerUnder(ResourceIndex skip, const Eigen::Vector3d& at) const {
    const auto& res = kernel_.resources();
    for (ResourceIndex r = 0; r < res.size(); ++r) {
      if (r == skip || res[r].preemptive || r >= place_.size() || place_[r] != Place::kScene)
        continue;
      const auto f = res[r].features.find("container");
      const bool container =
          res[r].type == "bin" || (f != res[r].features.end() && ToString(f->second) == "true");
      if (!container || !HasShape(res[r])) continue;
      const Eigen::Vector3d d = res[r].pose.orientation.inverse() * (at - res[r].pose.position);
      if (std::abs(d.x()) <= res[r].size_m.x() / 2 && std::abs(d.y()) <= res[r].size_m.y() / 2 &&
          at.z() > (sc_.workcell.table ? Table().top_z_m : -1e9)) {
        return res[r].id;
      }
    }
    return std::nullopt;
  }

  /// With physics: the first slot in SlotOrder (empty before stacking) with room where the
  /// object rests stably, else `first_free` with its geometric target. Returns the slot, the
  /// object's pose there and the settled result.
  std::tuple<std::pair<std::size_t, int>, Pose, std::optional<PlacementResult>> ChooseSlot(
      ResourceIndex obj, std::pair<std::size_t, int> first_free, ProcessId for_process) {
    const Resource& r = kernel_.resources()[obj];
    if (!HasShape(r)) return {first_free, GeometricTarget(obj, first_free), std::nullopt};
    DeployRequest req;
    const auto index = SlotOrder(for_process);
    for (const auto& [a, k] : index) {
      DeploySlot ds;
      ds.pose = sc_.deploy_areas[a].SlotPose(k);
      ds.surface_z_m = SurfaceOf(sc_.deploy_areas[a]);
      const auto& stack = slots_[a][static_cast<std::size_t>(k)];
      // No room (full, or the slot of the object about to be regrasped): offered as full.
      ds.max_stack = HasRoom({a, k}, for_process)
                         ? sc_.deploy_areas[a].stack
                         : std::max<int>(1, static_cast<int>(stack.size()));
      for (ResourceIndex o : stack) {
        if (HasShape(kernel_.resources()[o]))
          ds.occupants.push_back(BodyOf(kernel_.resources()[o], false));
      }
      req.slots.push_back(std::move(ds));
    }
    req.object = BodyOf(r, true);
    req.table = Table();
    req.world = WorldBodies(obj, /*deployed=*/false);  // occupants come with their slots
    const DeployChoice c = ChooseDeploySlot(*opt_.placement, req);
    if (c.found) return {index[static_cast<std::size_t>(c.slot)], c.target, c.placement};
    return {first_free, GeometricTarget(obj, first_free), std::nullopt};
  }

  // ---- motion records (validation) ----------------------------------------------------------
  std::vector<ObjectState> World() const {
    std::vector<ObjectState> out;
    const auto& res = kernel_.resources();
    for (ResourceIndex r = 0; r < res.size(); ++r) {
      if (res[r].preemptive || r >= place_.size()) continue;
      if (place_[r] != Place::kScene && place_[r] != Place::kDeployed) continue;
      out.push_back({res[r].id, res[r].type, res[r].size_m, res[r].pose});
    }
    return out;
  }

  void StartRecord(ProcessId p, MotionKind kind) {
    MotionRecord m;
    m.process = p == kNoProcess ? "" : kernel_.process(p).name;
    m.kind = kind;
    if (held_) {
      m.held = kernel_.resources()[*held_].id;
      m.held_offset = grasp_offset_;
    }
    m.world = World();
    result_.motions.push_back(std::move(m));
  }

  void RecordMove(ProcessId p, MotionKind kind, const Pose& from, const Pose& to, SimTime start,
                  SimTime move, SimTime dwell, std::vector<std::string> contacts) {
    StartRecord(p, kind);
    MotionRecord& m = result_.motions.back();
    m.start = start;
    m.end = start + move + dwell;
    m.times = {start, start + move};
    m.poses = {from, to};
    m.contacts = std::move(contacts);
  }

  /// A task action starts or resumes: remember the world it starts in.
  void BeginPiece(ProcessId p) {
    ProcCtx& c = Ctx(p);
    const auto& tr = kernel_.behavior_of(p).transitions()[*kernel_.process(p).current_transition];
    const bool transfer = tr.action.frame.kind == FrameSpec::Kind::kTransfer;
    StartRecord(p, transfer ? MotionKind::kTransfer : MotionKind::kTask);
    MotionRecord& m = result_.motions.back();
    for (const std::string* ref : {&tr.action.frame.from, &tr.action.frame.to}) {
      if (ref->empty()) continue;
      if (auto r = kernel_.Bound(p, *ref)) m.contacts.push_back(kernel_.resources()[*r].id);
    }
    piece_from_ = c.progress;
    piece_open_ = true;
  }

  void NoteTool(std::int64_t at, bool close, const std::string& object) {
    if (!opt_.record_motions || !piece_open_) return;
    MotionRecord& m = result_.motions.back();
    m.tools.push_back(
        {action_start_ + SimTime::Nanoseconds(at - piece_from_), 0, close, object, grasp_offset_});
  }

  /// The running task action stops at `to` ns of its path (done or preempted).
  void EndPiece(ProcessId p, std::int64_t to) {
    if (!piece_open_) return;
    piece_open_ = false;
    const TimedPath& path = *Ctx(p).path;
    MotionRecord& m = result_.motions.back();
    const SimTime base = action_start_ - SimTime::Nanoseconds(piece_from_);
    m.start = action_start_;
    m.end = base + SimTime::Nanoseconds(to);
    if (path.abstract) {
      m.times = {m.start, m.end};
      m.poses = {tcp_, tcp_};
    } else {
      m.times.push_back(m.start);
      m.poses.push_back(path.PoseAt(piece_from_));
      for (std::size_t k = 0; k < path.poses.size(); ++k) {
        if (path.arrive[k] <= piece_from_ || path.arrive[k] > to) continue;
        m.times.push_back(base + SimTime::Nanoseconds(path.arrive[k]));
        m.poses.push_back(path.poses[k]);
      }
      if (m.times.back() < m.end) {
        m.times.push_back(m.end);
        m.poses.push_back(path.PoseAt(to));
      }
      if (m.poses.size() < 2) {
        m.times.push_back(m.end);
        m.poses.push_back(m.poses.back());
      }
    }
    for (auto& t : m.tools) {
      const auto it = std::upper_bound(m.times.begin(), m.times.end(), t.time);
      t.after_pose = it == m.times.begin() ? 0 : static_cast<std::size_t>(it - m.times.begin()) - 1;
    }
  }

  // ---- invariants and the end ---------------------------------------------------------------
  void CheckInvariants() {
    const auto& res = kernel_.resources();
    int in_gripper = 0;
    for (ResourceIndex r = 0; r < res.size(); ++r) {
      const ProcessId o = kernel_.owner(r);
      if (o != kNoProcess && kernel_.process(o).status == ProcessStatus::kTerminated) {
        throw InvariantViolation(
            fmt::format("{} held by terminated {}", res[r].id, kernel_.process(o).name));
      }
      if (res[r].preemptive) {
        if (o != kNoProcess && o != active_) {
          throw InvariantViolation(
              fmt::format("{} held by non-active {}", res[r].id, kernel_.process(o).name));
        }
        continue;
      }
      if (r >= place_.size() || place_[r] == Place::kAbsent)
        throw InvariantViolation(res[r].id + " has no place");
      if (place_[r] == Place::kGripper) {
        ++in_gripper;
        if (!held_ || *held_ != r)
          throw InvariantViolation(res[r].id + " in gripper but robot holds other");
      }
      int slots_holding = 0;
      for (const auto& area : slots_) {
        for (const auto& stack : area) {
          slots_holding += static_cast<int>(std::count(stack.begin(), stack.end(), r));
        }
      }
      if ((place_[r] == Place::kDeployed) != (slots_holding == 1) || slots_holding > 1) {
        throw InvariantViolation(res[r].id + " deploy-slot bookkeeping is inconsistent");
      }
      if (place_[r] == Place::kDeployed) {
        // Exactly one live process has it deployed, in the slot that holds it.
        int owners = 0;
        for (std::size_t q = 0; q < ctx_.size(); ++q) {
          const auto& d = ctx_[q].deployed;
          if (!d || d->object != r) continue;
          ++owners;
          const auto& stack = slots_.at(d->area).at(static_cast<std::size_t>(d->slot));
          if (std::find(stack.begin(), stack.end(), r) == stack.end())
            throw InvariantViolation(res[r].id + " is not in the slot its process deployed it to");
          if (kernel_.process(static_cast<ProcessId>(q)).status == ProcessStatus::kTerminated)
            throw InvariantViolation(res[r].id + " deployed for a terminated process");
        }
        if (owners != 1)
          throw InvariantViolation(fmt::format("{} deployed for {} processes", res[r].id, owners));
      }
    }
    for (std::size_t a = 0; a < slots_.size(); ++a) {
      for (std::size_t k = 0; k < slots_[a].size(); ++k) {
        const auto& stack = slots_[a][k];
        if (stack.size() > static_cast<std::size_t>(sc_.deploy_areas[a].stack)) {
          throw InvariantViolation(fmt::format("{}[{}] holds {} objects, more than its stack {}",
                                               sc_.deploy_areas[a].id, k, stack.size(),
                                               sc_.deploy_areas[a].stack));
        }
        for (std::size_t i = 1; i < stack.size(); ++i) {
          // Without physics, each object rests on the one below.
          if (opt_.placement) break;
          const double top =
              ShapeZRange(Shape::Box(res[stack[i - 1]].size_m), res[stack[i - 1]].pose).second;
          const double bottom =
              ShapeZRange(Shape::Box(res[stack[i]].size_m), res[stack[i]].pose).first;
          if (std::abs(top - bottom) > 1e-9) {
            throw InvariantViolation(fmt::format("{} does not rest on {} in {}[{}]",
                                                 res[stack[i]].id, res[stack[i - 1]].id,
                                                 sc_.deploy_areas[a].id, k));
          }
        }
      }
    }
    for (const auto& p : kernel_.processes()) {
      const ProcCtx& c = Ctx(p.id);
      if (p.status == ProcessStatus::kTerminated && (c.deployed || c.grasp_back))
        throw InvariantViolation(p.name + " terminated with an object to grasp again");
      if (c.m.failed != p.failed)
        throw InvariantViolation(p.name + " failed flag differs between kernel and metrics");
      if (p.id != active_ && p.status != ProcessStatus::kTerminated && !c.unstable.empty())
        throw InvariantViolation(p.name + " has an unstable placement nobody acted on");
    }
    if (in_gripper > 1) throw InvariantViolation("more than one object in the gripper");
    int actives = 0;
    for (const auto& p : kernel_.processes()) actives += p.status == ProcessStatus::kActive ? 1 : 0;
    if (actives > 1) throw InvariantViolation("more than one active process");
    if (active_ != kNoProcess && mode_ == Mode::kRunning) {
      const Process& p = kernel_.process(active_);
      const auto& conds =
          kernel_.behavior_of(active_).transitions()[*p.current_transition].conditions;
      for (const auto& c : conds) {
        auto r = kernel_.Bound(active_, c.ref);
        if (!r || kernel_.owner(*r) != active_) {
          throw InvariantViolation(fmt::format("{} runs without holding {}", p.name, Describe(c)));
        }
      }
    }
  }

  void Finish() {
    // Lazily applied tool events were written with their own (earlier) times.
    std::stable_sort(result_.trace.begin(), result_.trace.end(),
                     [](const TraceEvent& a, const TraceEvent& b) { return a.time < b.time; });
    result_.end_time = now_;
    SimTime last = SimTime::Zero();
    bool all_done = true;
    for (const auto& proc : kernel_.processes()) {
      ProcCtx& c = Ctx(proc.id);
      if (proc.status != ProcessStatus::kTerminated) {
        all_done = false;
        SetStatus(proc.id, c.last_status);  // close the open interval
      } else {
        last = std::max(last, c.m.terminated);
      }
      if (c.m.first_active < SimTime::Zero()) c.m.first_active = c.m.finished ? c.m.ready : now_;
      if (!c.m.finished && !c.m.failed) c.m.terminated = now_;
      result_.processes.push_back(c.m);
    }
    result_.total = first_ready_ < SimTime::Zero() ? SimTime::Zero() : last - first_ready_;
    if (!all_done && result_.outcome == RunOutcome::kCompleted)
      result_.outcome = RunOutcome::kStuck;
    if (result_.outcome == RunOutcome::kStuck || result_.outcome == RunOutcome::kTimeLimit) {
      result_.report.push_back(
          result_.outcome == RunOutcome::kStuck
              ? fmt::format("stuck at {} s: no process can ever run again", FormatSeconds(now_))
              : fmt::format("time limit reached at {} s", FormatSeconds(now_)));
      for (const auto& proc : kernel_.processes()) {
        if (proc.status == ProcessStatus::kTerminated) continue;
        if (Buried(proc.id)) {
          result_.report.push_back(DescribeBuried(proc.id) + ": it cannot be regrasped first");
          continue;
        }
        for (auto& line : kernel_.DescribeWait(proc.id)) result_.report.push_back(line);
      }
      if (held_ && FreeSlot() == std::nullopt) {
        result_.report.push_back(
            fmt::format("the gripper holds {} for {} and no deploy slot is free",
                        kernel_.resources()[*held_].id, kernel_.process(held_by_).name));
      }
      for (const auto& line : result_.report) Trace(kNoProcess, "stuck", line);
    }
  }

  const Scenario& sc_;
  const SchedulingPolicy& policy_;
  const SimOptions& opt_;
  StraightLineMotionModel default_motion_;
  const MotionModel* motion_;
  Kernel kernel_;
  EventQueue<SimEvent> queue_;
  std::vector<ProcCtx> ctx_;
  std::vector<Place> place_ = {Place::kScene, Place::kScene};
  /// Per deploy area, per slot: the objects in it, bottom first (at most the area's stack).
  std::vector<std::vector<std::vector<ResourceIndex>>> slots_;
  RunResult result_;
  SimTime now_;
  SimTime first_ready_ = SimTime::Nanoseconds(-1);
  SimTime action_start_;
  Mode mode_ = Mode::kIdle;
  ProcessId active_ = kNoProcess;
  ProcessId last_dispatched_ = kNoProcess;
  std::optional<ResourceIndex> held_;
  ProcessId held_by_ = kNoProcess;
  Pose grasp_offset_;
  Pose tcp_;
  RobotPort& robot_;
  const bool trajectories_;  ///< The robot wants samples and gripper steps with commands.
  std::uint64_t next_command_ = 1;
  std::uint64_t robot_cmd_ = 0;     ///< The command running on the robot (0: none).
  std::size_t cmd_first_tool_ = 0;  ///< Running task command: its first path tool.
  /// Running switch command: what each gripper step means if it is not done.
  std::vector<std::pair<ResourceIndex, std::string>> switch_notes_;
  bool stopped_ = false;  ///< A fault stopped the run.
  std::uint64_t slice_gen_ = 0;
  std::uint64_t next_stamp_ = 0;
  bool slice_running_ = false;
  bool slice_expired_ = false;
  std::map<std::string, PhysicalProperties> physics_;  ///< Per object id.
  std::int64_t piece_from_ = 0;      ///< Path progress (ns) where the recorded task piece began.
  std::int64_t run_from_ = 0;        ///< Path progress (ns) when the running action (re)started.
  std::optional<SimTime> trace_at_;  ///< Time of the trace events being written, if not now.
  bool piece_open_ = false;
};

}  // namespace

RunResult Simulate(const Scenario& scenario, const SchedulingPolicy& policy,
                   const SimOptions& options) {
  SimulatedRobot robot;
  return RunEpisode(scenario, policy, robot, options);
}

RunResult RunEpisode(const Scenario& scenario, const SchedulingPolicy& policy, RobotPort& robot,
                     const SimOptions& options) {
  Engine engine(scenario, policy, robot, options);
  return engine.Run();
}

}  // namespace robosched
