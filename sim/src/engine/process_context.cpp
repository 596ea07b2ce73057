#include "robosched/sim/engine/process_context.hpp"

#include <algorithm>
#include <cmath>

#include "robosched/behaviors/frame.hpp"

namespace robosched::engine {
namespace {

/// A stretch of an action's actual timeline: a dwell at a rest, or a piece of motion (up to its
/// next rest or to a halt that was resumed from rest).
struct Interval {
  std::int64_t from = 0, to = 0;  ///< On the constant-speed timeline, ns.
  std::int64_t offset = 0;        ///< Actual time at `from`, ns.
  std::int64_t span = 0;          ///< Actual duration, ns.
  bool motion = false;
  double piece_s = 0.0;  ///< Constant-speed length of the whole piece its law covers, s.
  RestToRestLaw law;
};

std::vector<Interval> Intervals(const TimedPath::Law& law) {
  std::vector<Interval> out;
  const std::size_t n = law.arrive.size();
  const std::int64_t end_all = n == 0 ? 0 : law.depart.back();
  std::int64_t tau = 0, actual = 0;
  while (tau < end_all) {
    Interval iv;
    iv.from = tau;
    iv.offset = actual;
    std::size_t dwell = n;
    for (std::size_t k = 0; k < n && dwell == n; ++k) {
      if (law.rest[k] && law.arrive[k] == tau && law.depart[k] > tau) dwell = k;
    }
    if (dwell < n) {
      iv.to = law.depart[dwell];
      iv.span = iv.to - tau;
    } else {
      // The piece runs to the next rest (or the end) ...
      std::int64_t end = end_all;
      for (std::size_t k = 0; k < n; ++k) {
        if (law.rest[k] && law.arrive[k] > tau) end = std::min(end, law.arrive[k]);
      }
      double ramp = 0.0;
      for (std::size_t k = 1; k < n; ++k) {
        if (law.depart[k - 1] < end && law.arrive[k] > tau) ramp = std::max(ramp, law.ramp_s[k]);
      }
      iv.motion = true;
      iv.piece_s = static_cast<double>(end - tau) * 1e-9;
      iv.law =
          RestToRestLaw::Fastest(1.0 / iv.piece_s, ramp > 0.0 ? 1.0 / (iv.piece_s * ramp) : 0.0);
      iv.to = end;
      iv.span = static_cast<std::int64_t>(std::llround(iv.law.duration_s * 1e9));
      // ... unless the robot was halted on the way and resumed from rest.
      for (const auto& [at, nominal] : law.restarts) {
        if (nominal > tau && nominal < iv.to) {
          iv.to = nominal;
          iv.span = at - actual;
          break;
        }
      }
    }
    out.push_back(iv);
    tau = iv.to;
    actual += iv.span;
  }
  return out;
}

/// The actual time of constant-speed time `tau`.
std::int64_t ActualTime(const std::vector<Interval>& intervals, std::int64_t tau) {
  if (intervals.empty() || tau <= 0) return 0;
  auto it = std::lower_bound(intervals.begin(), intervals.end(), tau,
                             [](const Interval& iv, std::int64_t t) { return iv.to < t; });
  if (it == intervals.end()) --it;
  const Interval& iv = *it;
  if (tau >= iv.to) return iv.offset + iv.span;
  if (!iv.motion) return iv.offset + (tau - iv.from);
  const double u = static_cast<double>(tau - iv.from) * 1e-9 / iv.piece_s;
  return std::min<std::int64_t>(iv.offset + std::llround(iv.law.TimeAt(u) * 1e9),
                                iv.offset + iv.span);
}

/// Arrive, depart, tool and end times from the time law.
void Retime(TimedPath& path) {
  const TimedPath::Law& law = *path.law;
  const std::vector<Interval> intervals = Intervals(law);
  for (std::size_t k = 0; k < law.arrive.size(); ++k) {
    path.arrive[k] = ActualTime(intervals, law.arrive[k]);
    path.depart[k] = ActualTime(intervals, law.depart[k]);
  }
  for (std::size_t t = 0; t < path.tools.size(); ++t) {
    path.tools[t].at = ActualTime(intervals, law.tool_at[t]);
  }
  path.duration = intervals.empty() ? 0 : intervals.back().offset + intervals.back().span;
}

}  // namespace

const Pose* FramePoses::Find(std::string_view ref) const {
  const auto it = std::lower_bound(
      entries_.begin(), entries_.end(), ref,
      [](const auto& e, std::string_view r) { return std::string_view(e.first) < r; });
  return it != entries_.end() && it->first == ref ? &it->second : nullptr;
}

void FramePoses::Set(std::string_view ref, const Pose& pose) {
  const auto it = std::lower_bound(
      entries_.begin(), entries_.end(), ref,
      [](const auto& e, std::string_view r) { return std::string_view(e.first) < r; });
  if (it != entries_.end() && it->first == ref) {
    it->second = pose;
  } else {
    entries_.emplace(it, std::string(ref), pose);
  }
}

Pose TimedPath::PoseAt(std::int64_t t) const {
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

TimedPath BuildTimedPath(const Transition& transition,
                         const std::function<Pose(const std::string&)>& resolve,
                         const Bindings* refs, const MotionModel& motion,
                         const RobotLimits& limits) {
  TimedPath path;
  const Action& a = transition.action;
  if (a.IsAbstract()) {
    path.abstract = true;
    path.duration = SimTime::Seconds(*a.fixed_duration_s).ns();
    return path;
  }
  const auto& samples = a.segment.samples;
  path.poses = SegmentToWorld(a.frame, a.segment, resolve);
  std::int64_t t_ns = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (k > 0) {
      t_ns +=
          motion.StepDuration(path.poses[k - 1], path.poses[k], samples[k].t_s - samples[k - 1].t_s)
              .ns();
    }
    path.arrive.push_back(t_ns);
    for (const auto& tc : a.tools) {
      if (tc.sample != k) continue;
      t_ns +=
          SimTime::Seconds(tc.kind == ToolCommand::Kind::kClose ? limits.grasp_s : limits.release_s)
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
  if (limits.accelerated() && !path.poses.empty()) {
    TimedPath::Law law;
    law.arrive = path.arrive;
    law.depart = path.depart;
    for (const auto& tool : path.tools) law.tool_at.push_back(tool.at);
    law.rest.assign(path.poses.size(), false);
    for (const auto& tool : path.tools) law.rest[tool.sample] = true;
    law.ramp_s.assign(path.poses.size(), 0.0);
    for (std::size_t k = 1; k < path.poses.size(); ++k) {
      law.ramp_s[k] = RampSeconds(limits, path.poses[k - 1], path.poses[k],
                                  static_cast<double>(law.arrive[k] - law.depart[k - 1]) * 1e-9);
    }
    path.law = std::move(law);
    Retime(path);
  }
  return path;
}

void RestartFromRest(TimedPath& path, std::int64_t progress) {
  if (!path.law || progress <= 0 || progress >= path.duration) return;
  TimedPath::Law& law = *path.law;
  const std::vector<Interval> intervals = Intervals(law);
  const auto it = std::find_if(intervals.begin(), intervals.end(), [&](const Interval& iv) {
    return iv.motion && iv.offset < progress && progress < iv.offset + iv.span;
  });
  if (it == intervals.end()) return;  // at rest there already
  std::int64_t nominal =
      it->from +
      std::llround(it->piece_s * 1e9 *
                   it->law.FractionAt(static_cast<double>(progress - it->offset) * 1e-9));
  // The step the robot was halted in: the first sample it had not reached.
  const std::size_t k = static_cast<std::size_t>(
      std::upper_bound(path.arrive.begin(), path.arrive.end(), progress) - path.arrive.begin());
  if (k == 0 || k >= path.poses.size()) return;
  if (path.arrive[k - 1] == progress) {
    nominal = law.arrive[k - 1];  // halted at a sample
  } else {
    nominal = std::clamp(nominal, law.depart[k - 1] + 1, law.arrive[k] - 1);
    if (nominal <= law.depart[k - 1] || nominal >= law.arrive[k]) return;
    // A sample at the halted pose, so the times before it stay as they were.
    const auto at = static_cast<std::ptrdiff_t>(k);
    path.poses.insert(path.poses.begin() + at, path.PoseAt(progress));
    path.arrive.insert(path.arrive.begin() + at, progress);
    path.depart.insert(path.depart.begin() + at, progress);
    law.arrive.insert(law.arrive.begin() + at, nominal);
    law.depart.insert(law.depart.begin() + at, nominal);
    law.ramp_s.insert(law.ramp_s.begin() + at, law.ramp_s[k]);
    law.rest.insert(law.rest.begin() + at, false);
    for (auto& tool : path.tools) tool.sample += tool.sample >= k ? 1 : 0;
  }
  law.restarts.emplace_back(progress, nominal);
  std::sort(law.restarts.begin(), law.restarts.end());
  Retime(path);
}

void FillTaskCommand(RobotCommand& cmd, const TimedPath& path, std::int64_t from,
                     std::size_t next_tool, const Pose& tcp, std::optional<ResourceIndex> holding,
                     const std::vector<Resource>& resources) {
  if (path.abstract) {
    cmd.samples = {{0, tcp}, {cmd.duration_ns, tcp}};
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
  ResourceIndex held = holding ? *holding : kEmpty;
  for (std::size_t t = next_tool; t < path.tools.size(); ++t) {
    const auto& tool = path.tools[t];
    GripperStep step;
    step.t_ns = std::max<std::int64_t>(0, tool.at - from);
    step.after_sample = index[tool.sample] == kNone ? 0 : index[tool.sample];
    step.close = tool.kind == ToolCommand::Kind::kClose;
    if (step.close) {
      if (tool.object && held == kEmpty) held = *tool.object;
      if (tool.object) step.object = resources[*tool.object].id;
    } else if (held != kEmpty) {
      step.object = resources[held].id;
      held = kEmpty;
    }
    cmd.gripper.push_back(std::move(step));
  }
}

Pose RefPose(const Kernel& kernel, ProcessId p, ProcessContext& ctx, const std::string& ref) {
  if (const Pose* known = ctx.frame_poses.Find(ref)) return *known;
  if (auto r = kernel.Bound(p, ref)) {
    const Pose pose = kernel.resources()[*r].pose;
    if (!kernel.resources()[*r].preemptive) ctx.frame_poses.Set(ref, pose);
    return pose;
  }
  return Pose::Identity();
}

void AnchorArm(const Kernel& kernel, ProcessId p, ProcessContext& ctx, const Pose& tcp) {
  for (const auto& t : kernel.behavior_of(p).transitions()) {
    for (const auto& c : t.conditions) {
      if (c.type == "arm" && !c.ref.empty()) ctx.frame_poses.Set(c.ref, tcp);
    }
  }
  ctx.arm_anchored = true;
}

void NominalDurations(const Kernel& kernel, ProcessId p, ProcessContext& ctx,
                      const MotionModel& motion, const RobotLimits& limits, const Pose& home,
                      std::vector<std::int64_t>& out) {
  const Behavior& beh = kernel.behavior_of(p);
  out.clear();
  out.reserve(beh.transitions().size());
  for (const auto& t : beh.transitions()) {
    // The resolver captures one reference: std::function keeps it in place, not on the heap.
    const struct {
      const Kernel& kernel;
      ProcessId p;
      ProcessContext& ctx;
      const Pose& home;
      const Transition& t;
    } env{kernel, p, ctx, home, t};
    const std::function<Pose(const std::string&)> resolve = [&env](const std::string& ref) -> Pose {
      if (env.kernel.Bound(env.p, ref) || env.ctx.frame_poses.Contains(ref))
        return RefPose(env.kernel, env.p, env.ctx, ref);
      for (const auto& c : env.t.conditions) {
        if (c.ref != ref) continue;
        if (c.type == "arm") return env.home;
        for (const auto& r : env.kernel.resources()) {
          if (Match(c, r)) return r.pose;
        }
      }
      return Pose::Identity();
    };
    out.push_back(BuildTimedPath(t, resolve, nullptr, motion, limits).duration);
  }
}

std::int64_t RemainingNominal(const Kernel& kernel, ProcessId p, const ProcessContext& ctx,
                              std::int64_t running_ns) {
  const Process& proc = kernel.process(p);
  const Behavior& beh = kernel.behavior_of(p);
  std::int64_t rem = 0;
  std::size_t state = proc.state;
  if (proc.current_transition && ctx.path) {
    rem += ctx.path->duration - (ctx.progress + running_ns);
    state = beh.transitions()[*proc.current_transition].to;
  }
  for (std::size_t guard = 0; guard < beh.transitions().size() && !beh.IsFinal(state); ++guard) {
    const auto& out = kernel.Outgoing(proc.behavior, state);
    if (out.empty()) break;
    rem += ctx.nominal[out.front()];
    state = beh.transitions()[out.front()].to;
  }
  return rem;
}

}  // namespace robosched::engine
